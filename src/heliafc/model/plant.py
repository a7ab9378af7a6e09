"""Plant right-hand sides: the truth model (Eq. 1-10) and the design model (Eq. 12, 30).

All functions are compiled with numba and work on the flat layouts of
:mod:`heliafc.model.layout`; with ``NUMBA_DISABLE_JIT=1`` they run as plain Python.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from heliafc.model.disturbance import disturbance_at
from heliafc.model.layout import (
    P_G,
    P_HM,
    P_HT,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_LM,
    P_LT,
    P_M,
    P_MAIN,
    P_TAIL,
    P_YM,
    R_A,
    R_B,
    R_C,
    R_CD,
    R_KFLAP,
    R_OMEGA,
    R_R0,
    R_R1,
    R_RHO,
    S_L1,
    S_L2,
    S_M1,
    S_M2,
    S_M3,
    S_N1,
    S_N2,
    S_QM1,
    S_QM2,
    S_QT1,
    S_QT2,
    S_TM1,
    S_TM2,
    S_TT1,
    S_TT2,
)
from heliafc.model.rigid_body import quat_derivative, quat_to_rot
from heliafc.model.rotor import rotor_thrust_torque

__all__ = [
    "DESIGN",
    "FULL",
    "ROTOR_BEMT",
    "ROTOR_LINEAR",
    "ROTOR_PRINTED",
    "design_loads",
    "plant_rhs",
    "rotor_loads",
    "truth_wrench",
]

FULL, DESIGN = 0, 1
ROTOR_BEMT, ROTOR_PRINTED, ROTOR_LINEAR = 0, 1, 2


@njit(cache=True)
def _rotor(P: np.ndarray, base: int, kind: int, theta: float, vc: float) -> tuple[float, float]:
    return rotor_thrust_torque(
        kind,
        theta,
        vc,
        P[base + R_RHO],
        P[base + R_OMEGA],
        P[base + R_A],
        P[base + R_B],
        P[base + R_C],
        P[base + R_R1],
        P[base + R_R0],
        P[base + R_CD],
    )


@njit(cache=True)
def rotor_loads(
    P: np.ndarray, rotor_kind: int, u: np.ndarray, vb: np.ndarray, w: np.ndarray
) -> tuple[float, float, float, float]:
    """Thrust and torque (T_M, Q_M, T_T, Q_T) of both rotors, Eq. (7)-(10) or (30).

    ``vb``: body-frame velocity of the c.g., m/s; ``w``: body rates, rad/s. The
    axial climb velocity of each hub along its thrust direction includes the
    rotation: main hub at (-l_M, y_M, -h_M) thrusting along -z, tail hub at
    (-l_T, 0, -h_T) thrusting along -y (Fig. 2).
    """
    if rotor_kind == ROTOR_LINEAR:
        TM = P[S_TM1] * u[2] + P[S_TM2]  # Eq. (30)
        QM = P[S_QM1] * u[2] + P[S_QM2]
        TT = P[S_TT1] * u[3] + P[S_TT2]
        QT = P[S_QT1] * u[3] + P[S_QT2]
        return TM, QM, TT, QT
    vc_main = -(vb[2] + w[0] * P[P_YM] + w[1] * P[P_LM])
    vc_tail = -(vb[1] + w[0] * P[P_HT] - w[2] * P[P_LT])
    TM, QM = _rotor(P, P_MAIN, rotor_kind, u[2], vc_main)  # Eq. (7), (8)
    TT, QT = _rotor(P, P_TAIL, rotor_kind, u[3], vc_tail)
    return TM, QM, TT, QT


@njit(cache=True)
def truth_wrench(
    P: np.ndarray, u: np.ndarray, TM: float, QM: float, TT: float, QT: float, out: np.ndarray
) -> None:
    """Body force (X, Y, Z) and moment (L, M, N) of the rotors, Eq. (6) and (3).

    Sign convention (docs/model.md, NOTES item 5): a positive a1s tilts the
    disc back, a positive b1s tilts it to the left, so Y_M = -T_M sin b1s.
    """
    a1s, b1s = u[0], u[1]
    K = P[P_MAIN + R_KFLAP]
    sa, ca, sb, cb = math.sin(a1s), math.cos(a1s), math.sin(b1s), math.cos(b1s)
    XM = -TM * sa  # Eq. (6)
    YM = -TM * sb  # Eq. (6), lateral sign per docs/model.md
    ZM = -TM * ca * cb  # Eq. (6)
    LM = -K * b1s - QM * sa  # Eq. (6)
    MM = K * a1s - QM * sb  # Eq. (6)
    NM = -QM * ca * cb  # Eq. (6)
    YT = -TT  # Eq. (6)
    MT = -QT  # Eq. (6)
    out[0] = XM  # Eq. (3)
    out[1] = YM + YT
    out[2] = ZM
    out[3] = LM + YM * P[P_HM] + ZM * P[P_YM] + YT * P[P_HT]
    out[4] = MM + MT - XM * P[P_HM] + ZM * P[P_LM]
    out[5] = NM - YM * P[P_LM] - YT * P[P_LT]


@njit(cache=True)
def design_loads(P: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    """Simplified thrust and moments (T_M^s, L^s, M^s, N^s) of Eq. (30)."""
    TM = P[S_TM1] * u[2] + P[S_TM2]  # Eq. (30)
    TT = P[S_TT1] * u[3] + P[S_TT2]
    QM = P[S_QM1] * u[2] + P[S_QM2]
    QT = P[S_QT1] * u[3] + P[S_QT2]
    out[0] = TM
    out[1] = P[S_L1] * u[1] + P[S_L2] * QM
    out[2] = P[S_M1] * u[0] + P[S_M2] * TM + P[S_M3] * QT
    out[3] = P[S_N1] * QM + P[S_N2] * TT


@njit(cache=True)
def plant_rhs(
    t: float,
    x: np.ndarray,
    u: np.ndarray,
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dist: np.ndarray,
    work: np.ndarray,
    R: np.ndarray,
    xdot: np.ndarray,
    acc: np.ndarray,
) -> None:
    """State derivative ``xdot`` and accelerations ``acc`` = [p'' (NED), w'] at time ``t``.

    Truth model (``FULL``): Eq. (1) with the rotor forces and moments of
    Eq. (3), (6)-(10). Design model (``DESIGN``): Eq. (12) with the simplified
    aerodynamics (30) and no delta_F. Disturbances (Eq. 4-5, 70-74) are added
    to both. ``work`` is scratch space of at least 16 floats.
    """
    quat_to_rot(x[6:10], R)
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    w = x[10:13]
    p, q, r = w[0], w[1], w[2]
    wrench = work[0:6]
    if plant_kind == DESIGN:
        design_loads(P, u, work[9:13])
        wrench[0] = 0.0
        wrench[1] = 0.0
        wrench[2] = -work[9]  # Eq. (12): thrust along -z_body only
        wrench[3] = work[10]
        wrench[4] = work[11]
        wrench[5] = work[12]
    else:
        vb = work[6:9]
        for i in range(3):  # body velocity R^T v
            vb[i] = R[0, i] * x[3] + R[1, i] * x[4] + R[2, i] * x[5]
        TM, QM, TT, QT = rotor_loads(P, rotor_kind, u, vb, w)
        truth_wrench(P, u, TM, QM, TT, QT, wrench)
    d = work[13:22]
    disturbance_at(dist, t, d)
    # Eq. (1), (4): p'' = g e_z + R F / m + inertial disturbance / m
    fx, fy, fz = wrench[0] + d[3], wrench[1] + d[4], wrench[2] + d[5]
    for i in range(3):
        acc[i] = (R[i, 0] * fx + R[i, 1] * fy + R[i, 2] * fz + d[i]) / m
    acc[2] += P[P_G]
    # Eq. (1): w' = I^-1 (M - w x I w), diagonal inertia
    acc[3] = (wrench[3] + d[6] - (Izz - Iyy) * q * r) / Ixx
    acc[4] = (wrench[4] + d[7] - (Ixx - Izz) * r * p) / Iyy
    acc[5] = (wrench[5] + d[8] - (Iyy - Ixx) * p * q) / Izz
    for i in range(3):
        xdot[i] = x[3 + i]
        xdot[3 + i] = acc[i]
        xdot[10 + i] = acc[3 + i]
    quat_derivative(x[6:10], w, xdot[6:10])
