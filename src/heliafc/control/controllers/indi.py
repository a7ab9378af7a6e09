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

from heliafc import _trig
from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.indi_design import IndiTuning, butterworth
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.control.solve4 import solve4_s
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
# Scratch ``work``: the filtered signals (12).

# Singular below this fraction of m g of thrust, or when |cos| of roll or pitch < cos(85 deg).
_MIN_THRUST_FRACTION = 1e-3
_MIN_COS = math.cos(math.radians(85.0))


@jit_inline
def _signal(c: int, acc: np.ndarray, u_applied: np.ndarray, phi: float, theta: float) -> float:
    """The raw value of filtered channel ``c``."""
    if c < CH_U:
        return acc[c]
    if c < CH_ATT:
        return u_applied[c - CH_U]
    return phi if c == CH_ATT else theta


@jit_inline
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
def _thrust_vector_jacobian_s(
    sph: float, cph: float, sth: float, cth: float, sps: float, cps: float, T: float, m: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The (3, 3) of :func:`thrust_vector_jacobian`, row-major, from the sines and cosines
    of the ZYX angles."""
    k = -T / m
    # R e_z = [cph sth cps + sph sps, cph sth sps - sph cps, cph cth]
    return (
        k * (-sph * sth * cps + cph * sps),
        k * cph * cth * cps,
        -(cph * sth * cps + sph * sps) / m,
        k * (-sph * sth * sps - cph * cps),
        k * cph * cth * sps,
        -(cph * sth * sps - sph * cps) / m,
        k * (-sph * cth),
        -k * cph * sth,
        -cph * cth / m,
    )


@jit
def thrust_vector_jacobian(
    phi: float, theta: float, psi: float, T: float, m: float, G: np.ndarray
) -> None:
    """d(-(T / m) R e_z) / d(phi, theta, T) into the top-left (3, 3) of ``G``, ZYX angles.

    The rest of the (4, 4) ``G`` is set to the identity row and column, so
    :func:`~heliafc.control.feedback_linearization.solve4` solves the 3 x 3 system.
    """
    g = _thrust_vector_jacobian_s(
        _trig.sin(phi),
        _trig.cos(phi),
        _trig.sin(theta),
        _trig.cos(theta),
        _trig.sin(psi),
        _trig.cos(psi),
        T,
        m,
    )
    for i in range(3):
        for j in range(3):
            G[i, j] = g[3 * i + j]
        G[i, 3] = 0.0
        G[3, i] = 0.0
    G[3, 3] = 1.0


@jit
def _euler_to_body_accel_s(
    sph: float,
    cph: float,
    sth: float,
    cth: float,
    p: float,
    q: float,
    r: float,
    e0: float,
    e1: float,
    e2: float,
) -> tuple[float, float, float]:
    """:func:`euler_to_body_accel` from the sines and cosines of roll and pitch."""
    u = q * sph + r * cph
    v = q * cph - r * sph
    phid = p + u * sth / cth
    thetad = v
    c0 = v * phid * sth / cth + u * thetad / (cth * cth)
    c1 = -u * phid
    c2 = v * phid / cth + u * sth * thetad / (cth * cth)
    d0, d1, d2 = e0 - c0, e1 - c1, e2 - c2
    return d0 - sth * d2, cph * d1 + sph * cth * d2, -sph * d1 + cph * cth * d2


@jit
def euler_to_body_accel(
    phi: float, theta: float, w: np.ndarray, eta_dd: np.ndarray, alpha: np.ndarray
) -> None:
    """Body angular acceleration ``alpha`` giving the ZYX Euler accelerations ``eta_dd`` at
    the attitude (phi, theta) and body rates ``w``: eta'' = E alpha + E' w with
    eta' = E w (Eq. 15), solved as alpha = E^-1 (eta'' - E' w)."""
    alpha[0], alpha[1], alpha[2] = _euler_to_body_accel_s(
        _trig.sin(phi),
        _trig.cos(phi),
        _trig.sin(theta),
        _trig.cos(theta),
        w[0],
        w[1],
        w[2],
        eta_dd[0],
        eta_dd[1],
        eta_dd[2],
    )


@jit_inline
def _increment_inputs_s(
    P: np.ndarray, nu0: float, nu1: float, nu2: float, nu3: float
) -> tuple[float, float, float, float]:
    """:func:`increment_inputs` of nu = (nu0, nu1, nu2, nu3)."""
    dthm = nu0 / P[S_TM1]
    dqm = P[S_QM1] * dthm
    db1s = (P[P_IXX] * nu1 - P[S_L2] * dqm) / P[S_L1]
    dtt = (P[P_IZZ] * nu3 - P[S_N1] * dqm) / P[S_N2]
    dtht = dtt / P[S_TT1]
    da1s = (P[P_IYY] * nu2 - P[S_M2] * nu0 - P[S_M3] * P[S_QT1] * dtht) / P[S_M1]
    return da1s, db1s, dthm, dtht


@jit
def increment_inputs(P: np.ndarray, nu: np.ndarray, du: np.ndarray) -> None:
    """Delta u = G^-1 nu, nu = [Delta T_M, Delta w'] (G of
    :func:`~heliafc.control.controllers.indi_design.control_effectiveness`), by the back
    substitution of Eq. (31) on the increments."""
    du[0], du[1], du[2], du[3] = _increment_inputs_s(P, nu[0], nu[1], nu[2], nu[3])


@jit_inline
def _acceleration_increment(
    cp: np.ndarray, x: np.ndarray, ref: np.ndarray, f: np.ndarray, i: int
) -> float:
    """Desired acceleration (PD plus the reference) minus the filtered one in ``f``, axis
    ``i``."""
    kp = cp[C_KP_V] if i == 2 else cp[C_KP_H]
    kd = cp[C_KD_V] if i == 2 else cp[C_KD_H]
    a_des = ref[8 + i] + kd * (ref[4 + i] - x[3 + i]) + kp * (ref[i] - x[i])
    return a_des - f[CH_ACC + i]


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
    sph, cph = _trig.sin(phi), _trig.cos(phi)
    sth, cth = _trig.sin(theta), _trig.cos(theta)
    if (
        not T_applied > _MIN_THRUST_FRACTION * m * Pc[P_G]
        or abs(cth) < _MIN_COS
        or abs(cph) < _MIN_COS
    ):
        return False
    f = work  # the filtered signals: work[0:12]
    sync_filter(cp, xc, acc, u_applied, phi, theta, f)
    # Outer loop: desired acceleration, its increment on the thrust vector.
    r0 = _acceleration_increment(cp, x, ref, f, 0)
    r1 = _acceleration_increment(cp, x, ref, f, 1)
    r2 = _acceleration_increment(cp, x, ref, f, 2)
    g = _thrust_vector_jacobian_s(sph, cph, sth, cth, _trig.sin(psi), _trig.cos(psi), T_applied, m)
    ok, sol0, sol1, sol2, _ = solve4_s(
        g[0], g[1], g[2], 0.0,
        g[3], g[4], g[5], 0.0,
        g[6], g[7], g[8], 0.0,
        0.0, 0.0, 0.0, 1.0,
        r0, r1, r2, 0.0,
    )  # fmt: skip
    if not ok:
        return False
    tilt = cp[C_MAX_TILT]
    phi_c = min(max(f[CH_ATT] + sol0, -tilt), tilt)
    theta_c = min(max(f[CH_ATT + 1] + sol1, -tilt), tilt)
    # Attitude: Euler accelerations, then body angular accelerations.
    p, q, r = x[X_OMEGA], x[X_OMEGA + 1], x[X_OMEGA + 2]
    phid = p + (q * sph + r * cph) * _trig.tan(theta)
    thetad = q * cph - r * sph
    psid = (q * sph + r * cph) / cth  # Eq. (15)
    eta0 = cp[C_WA2] * (phi_c - phi) - cp[C_2ZWA] * phid
    eta1 = cp[C_WA2] * (theta_c - theta) - cp[C_2ZWA] * thetad
    eta2 = ref[11] + cp[C_KD_Y] * (ref[7] - psid) - cp[C_KP_Y] * wrap_angle(psi - ref[3])
    al0, al1, al2 = _euler_to_body_accel_s(sph, cph, sth, cth, p, q, r, eta0, eta1, eta2)
    # the inner loop's [Delta T_M, Delta w']: T_c - T_f, the thrust increment (T_f of
    # Eq. 30 at the filtered inputs), and the angular-acceleration increments
    du = _increment_inputs_s(
        Pc, sol2, al0 - f[CH_ALPHA], al1 - f[CH_ALPHA + 1], al2 - f[CH_ALPHA + 2]
    )
    u_cmd[0], u_cmd[1], u_cmd[2], u_cmd[3] = du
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
