"""Plant right-hand sides: the truth model (Eq. 1-10) and the design model (Eq. 12, 30).

:func:`plant_core` is the right-hand side as a function of numbers (the state, the
inputs, the sines and cosines of the flapping inputs, the disturbance sums and the wind),
built from the scalar loads of :mod:`heliafc.model.loads`; the compiled loops call it.
:func:`plant_rhs` and the other functions here are its array forms. Everything runs
compiled with numba, or as plain Python with ``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.model.air import air_code, still_air
from heliafc.model.disturbance import disturbance_at
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M
from heliafc.model.loads import (
    DESIGN,
    FULL,
    ROTOR_BEMT,
    ROTOR_LINEAR,
    ROTOR_PRINTED,
    design_loads4,
    flap_trig,
    hub_climb_speeds,
    rotor_loads4,
    still_loads,
    still_loads_lanes,
    wind_loads,
    wrench,
)
from heliafc.model.rigid_body import rot_entries

__all__ = [
    "DESIGN",
    "FULL",
    "ROTOR_BEMT",
    "ROTOR_LINEAR",
    "ROTOR_PRINTED",
    "design_loads",
    "plant_core",
    "plant_core_at",
    "plant_core_lanes",
    "plant_rhs",
    "rotor_loads",
    "state_tuple",
    "truth_wrench",
]

F4 = tuple[float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]


@jit_inline
def state_tuple(x: np.ndarray) -> tuple[float, ...]:
    """The 13 plant entries of ``x`` as a tuple (the argument of :func:`plant_core`)."""
    return (
        x[0],
        x[1],
        x[2],
        x[3],
        x[4],
        x[5],
        x[6],
        x[7],
        x[8],
        x[9],
        x[10],
        x[11],
        x[12],
    )


@jit
def _body_vyz(Rt: F9, vx: float, vy: float, vz: float) -> tuple[float, float]:
    """The y and z body components R^T v of the NED velocity (vx, vy, vz)."""
    return Rt[1] * vx + Rt[4] * vy + Rt[7] * vz, Rt[2] * vx + Rt[5] * vy + Rt[8] * vz


@jit_inline
def _dynamics(
    P: Any, Rt: F9, w: tuple[float, float, float, float, float, float], d: F9, x: Any
) -> tuple[tuple[float, float, float, float, float, float], F4]:
    """The accelerations [p'' (NED), w'] under the body wrench ``w`` and the disturbance sums
    ``d``, and q', Eq. (1), (4)."""
    X, Y, Z, L, M, N = w
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    p, q, r = x[10], x[11], x[12]
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    # Eq. (1), (4): p'' = g e_z + R F / m + inertial disturbance / m
    fx, fy, fz = X + d[3], Y + d[4], Z + d[5]
    a0 = (Rt[0] * fx + Rt[1] * fy + Rt[2] * fz + d[0]) / m
    a1 = (Rt[3] * fx + Rt[4] * fy + Rt[5] * fz + d[1]) / m
    a2 = (Rt[6] * fx + Rt[7] * fy + Rt[8] * fz + d[2]) / m + P[P_G]
    # Eq. (1): w' = I^-1 (M - w x I w), diagonal inertia
    a3 = (L + d[6] - (Izz - Iyy) * q * r) / Ixx
    a4 = (M + d[7] - (Ixx - Izz) * r * p) / Iyy
    a5 = (N + d[8] - (Iyy - Ixx) * p * q) / Izz
    # Eq. (1): R' = R w^, as q' = q (x) [0, w] / 2
    qd = (
        0.5 * (-q1 * p - q2 * q - q3 * r),
        0.5 * (q0 * p + q2 * r - q3 * q),
        0.5 * (q0 * q + q3 * p - q1 * r),
        0.5 * (q0 * r + q1 * q - q2 * p),
    )
    return (a0, a1, a2, a3, a4, a5), qd


@jit_inline
def plant_core(
    P: Any,
    plant_kind: int,
    rotor_kind: int,
    air: Any,
    x: Any,
    u: F4,
    trig: F4,
    d: F9,
    wx: float,
    wy: float,
    wz: float,
) -> tuple[F9, tuple[float, float, float, float, float, float], F4]:
    """The plant's right-hand side from numbers: (R, acc, q').

    ``x``: the 13 state entries; ``u``: the inputs (a1s, b1s, theta_M, theta_T);
    ``trig``: :func:`~heliafc.model.loads.flap_trig` of (a1s, b1s); ``d``: the
    disturbance sums of :func:`~heliafc.model.disturbance.disturbance_at`;
    (wx, wy, wz): the wind (NED, m/s). Returns the rotation body -> NED
    row by row (9), the accelerations [p'' (NED), w'] (6) and the quaternion
    derivative (4); the rest of x' is the velocity. ``P``: the parameter vector
    (an array, or a tuple in loops across runs).
    """
    Rt = rot_entries(x[6], x[7], x[8], x[9])
    p, q, r = x[10], x[11], x[12]
    if still_air(air):  # a compile-time constant: the wind code is not compiled in still air
        vby, vbz = _body_vyz(Rt, x[3], x[4], x[5])
        w = still_loads(P, plant_kind, rotor_kind, u, trig, vby, vbz, p, q, r)
    else:
        vx, vy, vz = x[3] - wx, x[4] - wy, x[5] - wz  # air-relative velocity, NED
        vbx = Rt[0] * vx + Rt[3] * vy + Rt[6] * vz  # in body axes, R^T (v - w)
        vby, vbz = _body_vyz(Rt, vx, vy, vz)
        w = wind_loads(air_code(air), P, plant_kind, rotor_kind, u, trig, vbx, vby, vbz, p, q, r)
    a, qd = _dynamics(P, Rt, w, d, x)
    return Rt, a, qd


@jit_inline
def plant_core_lanes(
    P: Any, x: Any, u: F4, trig: F4, d: F9
) -> tuple[F9, tuple[float, float, float, float, float, float], F4]:
    """:func:`plant_core` of the truth plant in still air with the bemt rotor as loops across
    runs take it (:func:`~heliafc.model.loads.still_loads_lanes`: NaN where the rotor's
    moments need their series)."""
    Rt = rot_entries(x[6], x[7], x[8], x[9])
    vby, vbz = _body_vyz(Rt, x[3], x[4], x[5])
    w = still_loads_lanes(P, u, trig, vby, vbz, x[10], x[11], x[12])
    a, qd = _dynamics(P, Rt, w, d, x)
    return Rt, a, qd


@jit_inline
def disturbance_tuple(dist: np.ndarray, t: float, work: np.ndarray) -> F9:
    """The disturbance sums at ``t`` (:func:`~heliafc.model.disturbance.disturbance_at`,
    through ``work``) as the tuple :func:`plant_core` takes."""
    disturbance_at(dist, t, work)
    return (work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7], work[8])


@jit_inline
def plant_core_at(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    air: Any,
    x: np.ndarray,
    u: np.ndarray,
    dist: np.ndarray,
    t: float,
    work: np.ndarray,
    wx: float,
    wy: float,
    wz: float,
) -> tuple[F9, tuple[float, float, float, float, float, float], F4]:
    """:func:`plant_core` at the state ``x`` and inputs ``u`` (arrays), with the disturbances
    of the table ``dist`` at ``t`` (``work``: 9 floats of scratch)."""
    return plant_core(
        P,
        plant_kind,
        rotor_kind,
        air,
        state_tuple(x),
        (u[0], u[1], u[2], u[3]),
        flap_trig(u[0], u[1]),
        disturbance_tuple(dist, t, work),
        wx,
        wy,
        wz,
    )


@jit_inline
def write_rhs(
    x: np.ndarray,
    Rt: F9,
    a: tuple[float, float, float, float, float, float],
    qd: F4,
    R: np.ndarray,
    xdot: np.ndarray,
    acc: np.ndarray,
) -> None:
    """The results of :func:`plant_core` into the arrays ``R``, ``xdot``, ``acc``."""
    for i in range(3):
        for j in range(3):
            R[i, j] = Rt[3 * i + j]
    for i in range(6):
        acc[i] = a[i]
    for i in range(3):
        xdot[i] = x[3 + i]
        xdot[3 + i] = a[i]
        xdot[10 + i] = a[3 + i]
    for i in range(4):
        xdot[6 + i] = qd[i]


@jit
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
    air: Any,
    wx: float,
    wy: float,
    wz: float,
) -> None:
    """State derivative ``xdot`` and accelerations ``acc`` = [p'' (NED), w'] at time ``t``.

    Truth model (``FULL``): Eq. (1) with the rotor forces and moments of
    Eq. (3), (6)-(10). Design model (``DESIGN``): Eq. (12) with the simplified
    aerodynamics (30) and no delta_F. Disturbances (Eq. 4-5, 70-74) are added
    to both. ``work`` is scratch space of at least 9 floats. ``x`` and ``xdot``
    may be longer than 13 (only the plant's entries are read and written).
    ``air``: the carrier of :mod:`heliafc.model.air` (``STILL`` for the paper's
    plant), (wx, wy, wz): the wind (NED, m/s) at ``t``. With ``AERO_PAPER`` the
    rotors see the air-relative climb velocity; with ``AERO_AIRSPEED`` the full
    air-relative velocity (bemt rotor) and the fuselage drag acts (on the design
    model and the printed / linear rotors the drag only), docs/model.md "Wind".
    The array form of :func:`plant_core`.
    """
    Rt, a, qd = plant_core_at(P, plant_kind, rotor_kind, air, x, u, dist, t, work, wx, wy, wz)
    write_rhs(x, Rt, a, qd, R, xdot, acc)


@jit
def rotor_loads(
    P: np.ndarray, rotor_kind: int, u: np.ndarray, vb: np.ndarray, w: np.ndarray
) -> tuple[float, float, float, float]:
    """Thrust and torque (T_M, Q_M, T_T, Q_T) of both rotors, Eq. (7)-(10) or (30).

    ``vb``: body-frame velocity of the c.g., m/s; ``w``: body rates, rad/s. The
    axial climb velocity of each hub along its thrust direction includes the
    rotation: main hub at (-l_M, y_M, -h_M) thrusting along -z, tail hub at
    (-l_T, 0, -h_T) thrusting along -y (Fig. 2).
    """
    vc_main, vc_tail = hub_climb_speeds(P, vb[1], vb[2], w[0], w[1], w[2])
    return rotor_loads4(P, rotor_kind, u[2], u[3], vc_main, vc_tail)


@jit
def truth_wrench(
    P: np.ndarray, u: np.ndarray, TM: float, QM: float, TT: float, QT: float, out: np.ndarray
) -> None:
    """Body force (X, Y, Z) and moment (L, M, N) of the rotors, Eq. (6) and (3).

    Sign convention (docs/model.md, "Lateral flapping sign"): a positive a1s tilts the
    disc back, a positive b1s tilts it to the left, so Y_M = -T_M sin b1s.
    """
    X, Y, Z, L, M, N = wrench(P, u[0], u[1], flap_trig(u[0], u[1]), TM, QM, TT, QT)
    out[0] = X
    out[1] = Y
    out[2] = Z
    out[3] = L
    out[4] = M
    out[5] = N


@jit
def design_loads(P: np.ndarray, u: np.ndarray, out: np.ndarray) -> None:
    """Simplified thrust and moments (T_M^s, L^s, M^s, N^s) of Eq. (30), into ``out``."""
    TM, L, M, N = design_loads4(P, u[0], u[1], u[2], u[3])
    out[0] = TM
    out[1] = L
    out[2] = M
    out[3] = N
