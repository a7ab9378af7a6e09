"""``indi``: incremental nonlinear dynamic inversion on the measured accelerations.

Outer loop: PD on the position and velocity errors plus the reference
acceleration gives the desired acceleration a_des (NED); the increment
a_des - a_f of the filtered measured acceleration is mapped to increments of
roll, pitch and main-rotor thrust by the thrust-vector effectiveness of the
design model (Eq. 12: specific force -(T_M / m) R e_z, T_M of Eq. 30 at the
applied inputs), added to the filtered roll, pitch and thrust. Attitude: a
second-order law on the Euler angles (roll and pitch towards the commanded
ones, yaw by PD plus the reference acceleration) asks for Euler accelerations,
mapped to body angular accelerations alpha_des through the kinematics (15).
Inner loop: Delta u = G^-1 ([T_c - T_f, alpha_des - alpha_f]), u = u_f + Delta u,
with G the control effectiveness of Eq. (30) scaled by the inertia.

Synchronisation: the measured accelerations, the applied inputs and the
roll and pitch pass through one and the same second-order Butterworth
low-pass (Tustin, prewarped at the cutoff), so the increments are taken
between signals with the same delay; the increment base is the input the
plant got (after the limits of Eq. 75).

Parameters ``cp``: [kp_h, kd_h, kp_v, kd_v, kp_y, kd_y, w_a^2, 2 zeta_a w_a,
max_tilt, b0, b1, b2, a1, a2]. State ``xc``: [primed, then two filter states
(direct form II transposed) for each of the 12 filtered signals: p'' (3), w'
(3), inputs (4), roll, pitch]; the filters are set to their steady state at
the first sample's values.

References
----------
docs/baselines.md, "indi: incremental nonlinear dynamic inversion";
:mod:`heliafc.control.controllers.indi_design` (gains, filter, effectiveness).
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.indi_design import IndiTuning, butterworth
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.feedback_linearization import solve4, wrap_angle
from heliafc.model.layout import (
    P_G,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_M,
    S_L1,
    S_L2,
    S_M1,
    S_M2,
    S_M3,
    S_N1,
    S_N2,
    S_QM1,
    S_QT1,
    S_TM1,
    S_TM2,
    S_TT1,
    X_OMEGA,
)

__all__ = [
    "design_report",
    "euler_to_body_accel",
    "increment_inputs",
    "indi_build",
    "indi_update",
    "sync_filter",
    "thrust_vector_jacobian",
]

# Offsets in ``cp``.
C_KP_H, C_KD_H, C_KP_V, C_KD_V, C_KP_Y, C_KD_Y, C_WA2, C_2ZWA, C_MAX_TILT = range(9)
C_B0, C_B1, C_B2, C_A1, C_A2 = range(9, 14)
N_CP = 14
# Filtered signals (channels): p'' (0-2), w' (3-5), inputs (6-9), roll, pitch (10, 11).
CH_ACC, CH_ALPHA, CH_U, CH_ATT, N_CH = 0, 3, 6, 10, 12
# ``xc``: the primed flag, then the filter states of channel c at 1 + 2 c.
X_PRIMED, X_FILT = 0, 1
N_XC = 1 + 2 * N_CH
# Scratch ``work``: filtered signals (12), desired Euler accelerations (3), increments (4),
# the solve of the outer increment (4).
_W_F, _W_ETA, _W_NU, _W_SOL = 0, 12, 15, 19

# Singular below this fraction of m g of thrust, or when |cos| of roll or pitch < cos(85 deg).
_MIN_THRUST_FRACTION = 1e-3
_MIN_COS = math.cos(math.radians(85.0))


@jit
def _signal(c: int, acc: np.ndarray, u_applied: np.ndarray, phi: float, theta: float) -> float:
    """The raw value of filtered channel ``c``."""
    if c < CH_U:
        return acc[c]
    if c < CH_ATT:
        return u_applied[c - CH_U]
    return phi if c == CH_ATT else theta


@jit
def sync_filter(
    cp: np.ndarray,
    xc: np.ndarray,
    acc: np.ndarray,
    u_applied: np.ndarray,
    phi: float,
    theta: float,
    out: np.ndarray,
) -> None:
    """One step of the one synchronisation filter on every channel, outputs into ``out``.

    Direct form II transposed: y = b0 v + s1, s1 <- b1 v - a1 y + s2,
    s2 <- b2 v - a2 y. At the first call the states are set to the steady
    state of each channel's value (y = v).
    """
    b0, b1, b2, a1, a2 = cp[C_B0], cp[C_B1], cp[C_B2], cp[C_A1], cp[C_A2]
    prime = xc[X_PRIMED] == 0.0
    for c in range(N_CH):
        v = _signal(c, acc, u_applied, phi, theta)
        k = X_FILT + 2 * c
        if prime:
            xc[k] = (1.0 - b0) * v
            xc[k + 1] = (b2 - a2) * v
        y = b0 * v + xc[k]
        xc[k] = b1 * v - a1 * y + xc[k + 1]
        xc[k + 1] = b2 * v - a2 * y
        out[c] = y
    xc[X_PRIMED] = 1.0


@jit
def thrust_vector_jacobian(
    phi: float, theta: float, psi: float, T: float, m: float, G: np.ndarray
) -> None:
    """d(-(T / m) R e_z) / d(phi, theta, T) into the top-left (3, 3) of ``G``, ZYX angles.

    The rest of the (4, 4) ``G`` is set to the identity row and column, so
    :func:`~heliafc.control.feedback_linearization.solve4` solves the 3 x 3 system.
    """
    sph, cph = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    sps, cps = math.sin(psi), math.cos(psi)
    k = -T / m
    # R e_z = [cph sth cps + sph sps, cph sth sps - sph cps, cph cth]
    G[0, 0] = k * (-sph * sth * cps + cph * sps)
    G[1, 0] = k * (-sph * sth * sps - cph * cps)
    G[2, 0] = k * (-sph * cth)
    G[0, 1] = k * cph * cth * cps
    G[1, 1] = k * cph * cth * sps
    G[2, 1] = -k * cph * sth
    G[0, 2] = -(cph * sth * cps + sph * sps) / m
    G[1, 2] = -(cph * sth * sps - sph * cps) / m
    G[2, 2] = -cph * cth / m
    for i in range(3):
        G[i, 3] = 0.0
        G[3, i] = 0.0
    G[3, 3] = 1.0


@jit
def euler_to_body_accel(
    phi: float, theta: float, w: np.ndarray, eta_dd: np.ndarray, alpha: np.ndarray
) -> None:
    """Body angular acceleration ``alpha`` giving the ZYX Euler accelerations ``eta_dd`` at
    the attitude (phi, theta) and body rates ``w``: eta'' = E alpha + E' w with
    eta' = E w (Eq. 15), solved as alpha = E^-1 (eta'' - E' w)."""
    p, q, r = w[0], w[1], w[2]
    sph, cph = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    u = q * sph + r * cph
    v = q * cph - r * sph
    phid = p + u * sth / cth
    thetad = v
    c0 = v * phid * sth / cth + u * thetad / (cth * cth)
    c1 = -u * phid
    c2 = v * phid / cth + u * sth * thetad / (cth * cth)
    d0, d1, d2 = eta_dd[0] - c0, eta_dd[1] - c1, eta_dd[2] - c2
    alpha[0] = d0 - sth * d2
    alpha[1] = cph * d1 + sph * cth * d2
    alpha[2] = -sph * d1 + cph * cth * d2


@jit
def increment_inputs(P: np.ndarray, nu: np.ndarray, du: np.ndarray) -> None:
    """Delta u = G^-1 nu, nu = [Delta T_M, Delta w'] (G of
    :func:`~heliafc.control.controllers.indi_design.control_effectiveness`), by the back
    substitution of Eq. (31) on the increments."""
    dthm = nu[0] / P[S_TM1]
    dqm = P[S_QM1] * dthm
    db1s = (P[P_IXX] * nu[1] - P[S_L2] * dqm) / P[S_L1]
    dtt = (P[P_IZZ] * nu[3] - P[S_N1] * dqm) / P[S_N2]
    dtht = dtt / P[S_TT1]
    da1s = (P[P_IYY] * nu[2] - P[S_M2] * nu[0] - P[S_M3] * P[S_QT1] * dtht) / P[S_M1]
    du[0] = da1s
    du[1] = db1s
    du[2] = dthm
    du[3] = dtht


@jit_inline
def indi_update(
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    acc: np.ndarray,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """One sample of ``indi``; False when the thrust-vector map or the Euler kinematics
    is singular (thrust ~ 0, roll or pitch ~ 90 deg) or the inputs are not finite."""
    m = Pc[P_M]
    T_applied = Pc[S_TM1] * u_applied[2] + Pc[S_TM2]  # Eq. (30) at the applied inputs
    if (
        not T_applied > _MIN_THRUST_FRACTION * m * Pc[P_G]
        or abs(math.cos(theta)) < _MIN_COS
        or abs(math.cos(phi)) < _MIN_COS
    ):
        return False
    f = work[_W_F : _W_F + N_CH]
    sync_filter(cp, xc, acc, u_applied, phi, theta, f)
    # Outer loop: desired acceleration, its increment on the thrust vector.
    rhs = work[_W_NU : _W_NU + 4]
    for i in range(3):
        kp = cp[C_KP_V] if i == 2 else cp[C_KP_H]
        kd = cp[C_KD_V] if i == 2 else cp[C_KD_H]
        a_des = ref[8 + i] + kd * (ref[4 + i] - x[3 + i]) + kp * (ref[i] - x[i])
        rhs[i] = a_des - f[CH_ACC + i]
    rhs[3] = 0.0
    thrust_vector_jacobian(phi, theta, psi, T_applied, m, B)
    sol = work[_W_SOL : _W_SOL + 4]
    if not solve4(B, rhs, sol, work45):
        return False
    tilt = cp[C_MAX_TILT]
    phi_c = min(max(f[CH_ATT] + sol[0], -tilt), tilt)
    theta_c = min(max(f[CH_ATT + 1] + sol[1], -tilt), tilt)
    # Attitude: Euler accelerations, then body angular accelerations.
    w = x[X_OMEGA : X_OMEGA + 3]
    sph, cph = math.sin(phi), math.cos(phi)
    phid = w[0] + (w[1] * sph + w[2] * cph) * math.tan(theta)
    thetad = w[1] * cph - w[2] * sph
    psid = (w[1] * sph + w[2] * cph) / math.cos(theta)  # Eq. (15)
    eta = work[_W_ETA : _W_ETA + 3]
    eta[0] = cp[C_WA2] * (phi_c - phi) - cp[C_2ZWA] * phid
    eta[1] = cp[C_WA2] * (theta_c - theta) - cp[C_2ZWA] * thetad
    eta[2] = ref[11] + cp[C_KD_Y] * (ref[7] - psid) - cp[C_KP_Y] * wrap_angle(psi - ref[3])
    nu = rhs  # reused: [Delta T_M, Delta w'] of the inner loop
    euler_to_body_accel(phi, theta, w, eta, nu[1:4])
    nu[0] = sol[2]  # T_c - T_f: the thrust increment, T_f of Eq. (30) at the filtered inputs
    for i in range(3):
        nu[1 + i] -= f[CH_ALPHA + i]
    increment_inputs(Pc, nu, u_cmd)
    for i in range(4):
        u_cmd[i] += f[CH_U + i]
        if not math.isfinite(u_cmd[i]):
            return False
    return True


def indi_build(setup: ControllerSetup) -> ControllerData:
    """Parameters and initial state of ``indi`` from its tuning file."""
    from heliafc.control.controllers.tuning import load_tuning, tuning_path

    period = setup.control_period
    if period is None:
        raise ValueError("controller 'indi' has no continuous form: give a control_rate")
    names = IndiTuning.field_names()
    data = load_tuning(setup.config, "indi", required=names)
    source = str(tuning_path(setup.config, "indi"))
    t = IndiTuning.from_mapping(data, source)
    if not t.filter_cutoff < math.pi / period:
        raise ValueError(
            f"{source}: field 'filter_cutoff' must be below the Nyquist rate pi / h = "
            f"{math.pi / period:.6g} rad/s of the control period, got {t.filter_cutoff}"
        )
    b, a = butterworth(t.filter_cutoff, period)
    cp = np.zeros(N_CP)
    cp[C_KP_H], cp[C_KD_H] = t.horizontal_kp, t.horizontal_kd
    cp[C_KP_V], cp[C_KD_V] = t.vertical_kp, t.vertical_kd
    cp[C_KP_Y], cp[C_KD_Y] = t.yaw_kp, t.yaw_kd
    cp[C_WA2], cp[C_2ZWA] = t.attitude_wn**2, 2.0 * t.attitude_zeta * t.attitude_wn
    cp[C_MAX_TILT] = t.max_tilt
    cp[C_B0], cp[C_B1], cp[C_B2] = b
    cp[C_A1], cp[C_A2] = a[1], a[2]
    return ControllerData(cp, np.zeros(N_XC), setup.hover_inputs.copy())


def design_report() -> str:
    """Markdown: the design numbers of ``indi`` (gains, nominal poles, filter, effectiveness)."""
    from heliafc.control.controllers.indi_report import design_report as report

    return report()
