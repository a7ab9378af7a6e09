"""The assembled control laws evaluated in the compiled loop.

``trim``: hover trim held open loop plus a PD attitude hold through Eq. (31)
(a placeholder to exercise the loop). ``hinf``: Eq. (19) with v = K x and the
inverse aerodynamics (31). ``afc_hinf``: the same with v = K x + v~ (Eq. 59),
v~ the output of the prefilter states (heliafc.control.afc).
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit
from heliafc.control.feedback_linearization import error_states, fl_terms, solve4, wrap_angle
from heliafc.control.inverse_aero import inverse_aero
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M, S_L1, S_M1, S_N2, S_TT1

__all__ = ["CTRL_AFC", "CTRL_HINF", "CTRL_TRIM", "control_output"]

CTRL_TRIM, CTRL_HINF, CTRL_AFC = 0, 1, 2

# Eq. (19) is treated as singular below this fraction of the hover thrust m g, or when
# |cos(pitch)| < cos(85 deg) (the B1 columns of the moments scale with T_M, B2 with sec(theta)).
_MIN_THRUST_FRACTION = 1e-3
_MIN_COS_PITCH = math.cos(math.radians(85.0))

# PD attitude hold of the trim placeholder: natural frequency (rad/s), damping.
_TRIM_WN, _TRIM_ZETA = 6.0, 0.8


@jit
def control_output(
    P: np.ndarray,
    ctrl_kind: int,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    TM: float,
    TMd: float,
    vt_pos: np.ndarray,
    vt_yaw: float,
    ref: np.ndarray,
    K1: np.ndarray,
    K2: np.ndarray,
    u_trim: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
    u: np.ndarray,
) -> tuple[bool, float]:
    """Commanded inputs ``u`` = (a1s, b1s, theta_M, theta_T) and T_M''.

    ``vt_pos`` (3), ``vt_yaw``: the AFC inputs v~1, v~2 (zero for ``hinf``).
    Returns (ok, T_M''); ok is False when B of Eq. (19) is singular.
    ``work`` needs 26 floats, ``B`` is a (4, 4) and ``work45`` a (4, 5) scratch.
    """
    w = x[10:13]
    if ctrl_kind == CTRL_TRIM:
        wn2, c = _TRIM_WN * _TRIM_WN, 2.0 * _TRIM_ZETA * _TRIM_WN
        L = -P[P_IXX] * (wn2 * phi + c * w[0])
        M = -P[P_IYY] * (wn2 * theta + c * w[1])
        N = -P[P_IZZ] * (wn2 * wrap_angle(psi - ref[3]) + c * w[2])
        u[0] = u_trim[0] + M / P[S_M1]
        u[1] = u_trim[1] + L / P[S_L1]
        u[2] = u_trim[2]
        u[3] = u_trim[3] + N / (P[S_N2] * P[S_TT1])
        return True, 0.0
    if not TM > _MIN_THRUST_FRACTION * P[P_M] * P[P_G] or abs(math.cos(theta)) < _MIN_COS_PITCH:
        return False, 0.0  # B of Eq. (19) is (near) singular: T_M ~ 0 or pitch ~ 90 deg
    ex = work[0:12]
    ey = work[12:14]
    A = work[14:18]
    rhs = work[18:22]
    sol = work[22:26]
    error_states(P, x, R, phi, theta, psi, TM, TMd, ref, ex, ey)
    fl_terms(P, R, phi, theta, w, TM, TMd, A, B)
    for i in range(3):
        v1 = vt_pos[i]
        for j in range(12):
            v1 += K1[i, j] * ex[j]  # v1 = K1 x + v~1, Eq. (66)
        rhs[i] = ref[15 + i] + v1 - A[i]  # Eq. (19)
    v2 = vt_yaw + K2[0, 0] * ey[0] + K2[0, 1] * ey[1]  # Eq. (67)
    rhs[3] = ref[11] + v2 - A[3]  # Eq. (19)
    if not solve4(B, rhs, sol, work45):
        return False, 0.0
    inverse_aero(P, TM, sol[1], sol[2], sol[3], u)  # Eq. (31)
    for i in range(4):
        if not math.isfinite(u[i]):
            return False, 0.0
    return True, sol[0]
