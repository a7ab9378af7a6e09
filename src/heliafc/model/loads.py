"""Forces and moments of the plant as scalar functions: the physics of Eq. (3), (6)-(10),
(12), (30) and of the wind (docs/model.md, "Wind"), each taking numbers and returning a
tuple.

These are the components every loop is built from (the per-run kernel, the batched
kernel, the devices loop and the array functions of :mod:`heliafc.model.plant`). They
take no arrays but the parameter vector, so that, inlined into a loop, they leave no
reference counting behind and a loop over runs can be vectorized. The sines and cosines
of the flapping angles are an argument (:func:`flap_trig`): they depend only on the
inputs held over a step and are computed once per step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_inline
from heliafc.model.air import AERO_AIRSPEED
from heliafc.model.layout import (
    P_BEMT_MAIN,
    P_BEMT_TAIL,
    P_FUS,
    P_HM,
    P_HT,
    P_LM,
    P_LT,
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
from heliafc.model.rotor import bemt_lanes, rotor_thrust_torque
from heliafc.model.rotor_forward import forward_thrust_torque

__all__ = [
    "DESIGN",
    "FULL",
    "ROTOR_BEMT",
    "ROTOR_LINEAR",
    "ROTOR_PRINTED",
    "design_loads4",
    "flap_trig",
    "hub_climb_speeds",
    "rotor_loads4",
    "still_loads",
    "still_loads_lanes",
    "wind_loads",
    "wrench",
]

FULL, DESIGN = 0, 1
ROTOR_BEMT, ROTOR_PRINTED, ROTOR_LINEAR = 0, 1, 2

Wrench = tuple[float, float, float, float, float, float]


@jit
def flap_trig(a1s: float, b1s: float) -> tuple[float, float, float, float]:
    """(sin a1s, cos a1s, sin b1s, cos b1s) of the flapping inputs, for :func:`wrench`."""
    return _trig.sin(a1s), _trig.cos(a1s), _trig.sin(b1s), _trig.cos(b1s)


@jit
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


@jit_inline
def rotor_loads4(
    P: np.ndarray, rotor_kind: int, thM: float, thT: float, vc_main: float, vc_tail: float
) -> tuple[float, float, float, float]:
    """(T_M, Q_M, T_T, Q_T) at the collectives and hub climb velocities, Eq. (7)-(10), (30).

    The bemt rotor's closed form is inlined for both rotors side by side (the arithmetic of
    :func:`~heliafc.model.rotor.bemt_lanes`, which is that of the full function where it
    applies); a rotor it leaves NaN (its moments need their series) is computed by
    :func:`~heliafc.model.rotor.rotor_thrust_torque`, so every value is the full function's.
    """
    if rotor_kind == ROTOR_BEMT:
        TM, QM = _rotor_lanes(P, P_MAIN, P_BEMT_MAIN, thM, vc_main)  # Eq. (7), (8)
        TT, QT = _rotor_lanes(P, P_TAIL, P_BEMT_TAIL, thT, vc_tail)
        if math.isnan(TM) or math.isnan(QM):
            TM, QM = _rotor(P, P_MAIN, rotor_kind, thM, vc_main)
        if math.isnan(TT) or math.isnan(QT):
            TT, QT = _rotor(P, P_TAIL, rotor_kind, thT, vc_tail)
        return TM, QM, TT, QT
    if rotor_kind == ROTOR_LINEAR:
        TM = P[S_TM1] * thM + P[S_TM2]  # Eq. (30)
        QM = P[S_QM1] * thM + P[S_QM2]
        TT = P[S_TT1] * thT + P[S_TT2]
        QT = P[S_QT1] * thT + P[S_QT2]
        return TM, QM, TT, QT
    TM, QM = _rotor(P, P_MAIN, rotor_kind, thM, vc_main)  # Eq. (7), (8)
    TT, QT = _rotor(P, P_TAIL, rotor_kind, thT, vc_tail)
    return TM, QM, TT, QT


@jit
def hub_climb_speeds(
    P: np.ndarray, vby: float, vbz: float, p: float, q: float, r: float
) -> tuple[float, float]:
    """Axial climb velocity of the main and tail hubs along their thrust directions, m/s."""
    return -(vbz + p * P[P_YM] + q * P[P_LM]), -(vby + p * P[P_HT] - r * P[P_LT])


@jit
def wrench(
    P: np.ndarray,
    a1s: float,
    b1s: float,
    trig: tuple[float, float, float, float],
    TM: float,
    QM: float,
    TT: float,
    QT: float,
) -> Wrench:
    """Body force (X, Y, Z) and moment (L, M, N) of the rotors, Eq. (6) and (3); ``trig``:
    :func:`flap_trig` of (a1s, b1s)."""
    K = P[P_MAIN + R_KFLAP]
    sa, ca, sb, cb = trig
    XM = -TM * sa  # Eq. (6)
    YM = -TM * sb  # Eq. (6), lateral sign per docs/model.md
    ZM = -TM * ca * cb  # Eq. (6)
    LM = -K * b1s - QM * sa  # Eq. (6)
    MM = K * a1s - QM * sb  # Eq. (6)
    NM = -QM * ca * cb  # Eq. (6)
    YT = -TT  # Eq. (6)
    MT = -QT  # Eq. (6)
    return (
        XM,  # Eq. (3)
        YM + YT,
        ZM,
        LM + YM * P[P_HM] + ZM * P[P_YM] + YT * P[P_HT],
        MM + MT - XM * P[P_HM] + ZM * P[P_LM],
        NM - YM * P[P_LM] - YT * P[P_LT],
    )


@jit
def design_loads4(
    P: np.ndarray, a1s: float, b1s: float, thM: float, thT: float
) -> tuple[float, float, float, float]:
    """Simplified thrust and moments (T_M^s, L^s, M^s, N^s) of Eq. (30)."""
    TM = P[S_TM1] * thM + P[S_TM2]  # Eq. (30)
    TT = P[S_TT1] * thT + P[S_TT2]
    QM = P[S_QM1] * thM + P[S_QM2]
    QT = P[S_QT1] * thT + P[S_QT2]
    L = P[S_L1] * b1s + P[S_L2] * QM
    M = P[S_M1] * a1s + P[S_M2] * TM + P[S_M3] * QT
    N = P[S_N1] * QM + P[S_N2] * TT
    return TM, L, M, N


@jit
def still_loads(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    u: tuple[float, float, float, float],
    trig: tuple[float, float, float, float],
    vby: float,
    vbz: float,
    p: float,
    q: float,
    r: float,
) -> Wrench:
    """Body force and moment in still air: Eq. (12), (30) (``DESIGN``) or Eq. (3), (6)-(10)
    with the hub climb velocities of the body velocity (vby, vbz) and rates (p, q, r)."""
    if plant_kind == DESIGN:
        TMs, L, M, N = design_loads4(P, u[0], u[1], u[2], u[3])
        return 0.0, 0.0, -TMs, L, M, N  # Eq. (12): thrust along -z_body only
    vc_main, vc_tail = hub_climb_speeds(P, vby, vbz, p, q, r)
    TM, QM, TT, QT = rotor_loads4(P, rotor_kind, u[2], u[3], vc_main, vc_tail)
    return wrench(P, u[0], u[1], trig, TM, QM, TT, QT)


@jit_inline
def _rotor_lanes(
    P: np.ndarray, base: int, derived: int, theta: float, vc: float
) -> tuple[float, float]:
    """:func:`~heliafc.model.rotor.bemt_lanes` of the rotor whose parameters start at
    ``base`` and its constants at ``derived`` in ``P``."""
    k = (
        P[derived],
        P[derived + 1],
        P[derived + 2],
        P[derived + 3],
        P[derived + 4],
        P[derived + 5],
        P[derived + 6],
        P[derived + 7],
        P[derived + 8],
        P[derived + 9],
    )
    return bemt_lanes(theta, vc, k, P[base + R_R1], P[base + R_R0])


@jit_inline
def still_loads_lanes(
    P: Any,
    u: tuple[float, float, float, float],
    trig: tuple[float, float, float, float],
    vby: float,
    vbz: float,
    p: float,
    q: float,
    r: float,
) -> Wrench:
    """:func:`still_loads` of the truth plant with the bemt rotor as loops across runs take it
    (:func:`~heliafc.model.rotor.bemt_lanes`: NaN where the moments need their series)."""
    vc_main, vc_tail = hub_climb_speeds(P, vby, vbz, p, q, r)
    TM, QM = _rotor_lanes(P, P_MAIN, P_BEMT_MAIN, u[2], vc_main)  # Eq. (7), (8)
    TT, QT = _rotor_lanes(P, P_TAIL, P_BEMT_TAIL, u[3], vc_tail)
    return wrench(P, u[0], u[1], trig, TM, QM, TT, QT)


@jit
def _forward(P: np.ndarray, base: int, theta: float, vc: float, V: float) -> tuple[float, float]:
    return forward_thrust_torque(
        theta,
        vc,
        V,
        P[base + R_RHO],
        P[base + R_OMEGA],
        P[base + R_A],
        P[base + R_B],
        P[base + R_C],
        P[base + R_R1],
        P[base + R_R0],
        P[base + R_CD],
    )


@jit
def _fuselage_drag(P: np.ndarray, ax: float, ay: float, az: float) -> tuple[float, float, float]:
    """Body-frame drag of the equivalent flat plates at the c.g., -(rho/2) S_i |v_a| v_a,i,
    from the body air velocity (ax, ay, az), m/s."""
    k = -0.5 * P[P_MAIN + R_RHO] * math.sqrt(ax * ax + ay * ay + az * az)
    return k * P[P_FUS] * ax, k * P[P_FUS + 1] * ay, k * P[P_FUS + 2] * az


@jit
def _airspeed_loads(
    P: np.ndarray,
    u: tuple[float, float, float, float],
    trig: tuple[float, float, float, float],
    ax: float,
    ay: float,
    az: float,
    p: float,
    q: float,
    r: float,
) -> Wrench:
    """Rotor and fuselage wrench of the ``airspeed`` aerodynamics; (ax, ay, az): body-frame
    air-relative velocity of the c.g., m/s (docs/model.md, "Air-relative velocity and
    advance ratio", "Fuselage drag")."""
    hM, yM, lM, hT, lT = P[P_HM], P[P_YM], P[P_LM], P[P_HT], P[P_LT]
    # hub velocities relative to the air, va + w x r_hub; main hub (-l_M, y_M, -h_M)
    mx, my, mz = ax - q * hM - r * yM, ay - r * lM + p * hM, az + p * yM + q * lM
    # tail hub (-l_T, 0, -h_T)
    tx, ty, tz = ax - q * hT, ay - r * lT + p * hT, az + q * lT
    TM, QM = _forward(P, P_MAIN, u[2], -mz, math.sqrt(mx * mx + my * my))
    TT, QT = _forward(P, P_TAIL, u[3], -ty, math.sqrt(tx * tx + tz * tz))
    X, Y, Z, L, M, N = wrench(P, u[0], u[1], trig, TM, QM, TT, QT)
    fx, fy, fz = _fuselage_drag(P, ax, ay, az)
    return X + fx, Y + fy, Z + fz, L, M, N


@jit
def wind_loads(
    aero: int,
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    u: tuple[float, float, float, float],
    trig: tuple[float, float, float, float],
    vbx: float,
    vby: float,
    vbz: float,
    p: float,
    q: float,
    r: float,
) -> Wrench:
    """Body force and moment with the body-frame air-relative velocity (vbx, vby, vbz), m/s,
    and the aerodynamics ``aero`` (docs/model.md, "Wind")."""
    if plant_kind == DESIGN:
        TMs, L, M, N = design_loads4(P, u[0], u[1], u[2], u[3])
        X, Y, Z = 0.0, 0.0, -TMs  # Eq. (12)
    elif aero == AERO_AIRSPEED and rotor_kind == ROTOR_BEMT:
        return _airspeed_loads(P, u, trig, vbx, vby, vbz, p, q, r)
    else:
        vc_main, vc_tail = hub_climb_speeds(P, vby, vbz, p, q, r)
        TM, QM, TT, QT = rotor_loads4(P, rotor_kind, u[2], u[3], vc_main, vc_tail)
        X, Y, Z, L, M, N = wrench(P, u[0], u[1], trig, TM, QM, TT, QT)
    if aero == AERO_AIRSPEED:  # the design model, the printed / linear rotors: the drag only
        fx, fy, fz = _fuselage_drag(P, vbx, vby, vbz)
        X, Y, Z = X + fx, Y + fy, Z + fz
    return X, Y, Z, L, M, N
