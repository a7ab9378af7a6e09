"""One RK4 step of the plant with the inputs held, the envelope checks after it, and the
measured accelerations at a sample: the per-step plant side of every compiled loop."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc._jit import jit, jit_inline, jit_unmanaged
from heliafc.model.air import stage_wind
from heliafc.model.layout import N_STATE, X_QUAT
from heliafc.model.loads import flap_trig
from heliafc.model.plant import disturbance_tuple, plant_core, state_tuple
from heliafc.model.rigid_body import euler_from_rot, rot_from_quat
from heliafc.sim.kernel_layout import (
    ATTITUDE_LIMIT,
    O_PLANT,
    O_ROTOR,
    POSITION_LIMIT,
    ST_ATTITUDE,
    ST_NONFINITE,
    ST_OK,
    ST_POSITION,
)

F4 = tuple[float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]

__all__ = [
    "attitude_status",
    "check_angles",
    "check_state",
    "envelope_status",
    "measure",
    "measure_accel",
    "measure_accel_given",
    "normalize_quat",
    "plant_step",
    "rk4_held",
    "rk4_held_given",
    "state_rotation",
]


@jit_inline
def state_rotation(x: np.ndarray, R: np.ndarray) -> None:
    """``R`` of the attitude quaternion of the state ``x`` (read entry by entry: a slice of
    ``x`` would be a new array view, with its reference counting, at every step)."""
    rot_from_quat(x[X_QUAT], x[X_QUAT + 1], x[X_QUAT + 2], x[X_QUAT + 3], R)


@jit_inline
def envelope_status(x: np.ndarray) -> int:
    """The exit code of the state ``x`` before its attitude: not finite, or out of the
    position envelope, or ``ST_OK``."""
    for i in range(N_STATE):
        if not math.isfinite(x[i]):
            return ST_NONFINITE
    if abs(x[0]) > POSITION_LIMIT or abs(x[1]) > POSITION_LIMIT or abs(x[2]) > POSITION_LIMIT:
        return ST_POSITION
    return ST_OK


@jit_inline
def attitude_status(phi: float, theta: float) -> int:
    """The exit code of the Euler angles ``phi``, ``theta``: out of the attitude envelope,
    or ``ST_OK``."""
    if abs(phi) >= ATTITUDE_LIMIT or abs(theta) >= ATTITUDE_LIMIT:
        return ST_ATTITUDE
    return ST_OK


@jit_inline
def check_angles(x: np.ndarray, R: np.ndarray) -> tuple[int, float, float, float]:
    """(exit code, phi, theta, psi) of the state ``x``: the envelope checks, and ``R`` and
    the ZYX Euler angles of its attitude (zeros when it is not finite or out of range)."""
    status = envelope_status(x)
    if status != ST_OK:
        return status, 0.0, 0.0, 0.0
    state_rotation(x, R)
    phi, theta, psi = euler_from_rot(R)
    return attitude_status(phi, theta), phi, theta, psi


@jit
def check_state(x: np.ndarray, R: np.ndarray) -> int:
    """The exit code of the state ``x`` (:func:`check_angles`)."""
    return check_angles(x, R)[0]


@jit
def normalize_quat(x: np.ndarray) -> None:
    n = math.sqrt(x[6] ** 2 + x[7] ** 2 + x[8] ** 2 + x[9] ** 2)
    if n > 0.0:
        for i in range(6, 10):
            x[i] /= n


@jit_unmanaged
def rk4_held(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dt: float,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    dist: np.ndarray,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> None:
    """One RK4 step of the plant from ``t`` = ``k`` dt with ``u`` held, into ``X``
    (:func:`rk4_held_given` with the flapping sines and cosines of ``u`` and the
    disturbances at ``t`` computed here)."""
    d0 = disturbance_tuple(dist, t, wp)
    uu = (u[0], u[1], u[2], u[3])
    rk4_held_given(
        P, plant_kind, rotor_kind, dt, t, X, uu, flap_trig(u[0], u[1]), d0, dist, ks, Xs, wp,
        air, wind, k,
    )  # fmt: skip


@jit_unmanaged
def rk4_held_given(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dt: float,
    t: float,
    X: np.ndarray,
    uu: F4,
    trig: F4,
    d0: F9,
    dist: np.ndarray,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> F9:
    """One RK4 step of the plant from ``t`` = ``k`` dt with the inputs ``uu`` held, into
    ``X``; ``trig``: :func:`~heliafc.model.loads.flap_trig` of them, ``d0``: the disturbance
    sums at ``t`` (:func:`~heliafc.model.plant.disturbance_tuple`), both from the caller, who
    may have them already (the measurement at a sample, the step before). Returns the
    disturbance sums of the last stage, at ``t + dt`` (the next step's ``d0`` wherever
    ``(k + 1) dt`` rounds to the same time).

    Stage j at t + c_j dt from X + c_j dt k_{j-1}; the air carrier ``air`` and the wind
    table ``wind`` (:mod:`heliafc.model.air`), interpolated linearly to the stage time.
    The inputs, and so the flapping sines and cosines, are the same at every stage.
    """
    d = d0
    for j in range(4):
        if j == 0:
            ts, c = t, 0.0
            xs = state_tuple(X)
        else:
            c = 1.0 if j == 3 else 0.5
            for i in range(N_STATE):
                Xs[i] = X[i] + c * dt * ks[j - 1, i]
            ts = t + c * dt
            xs = state_tuple(Xs)
        if j != 2:  # stages 1 and 2 share their time, so their wind and disturbances
            wx, wy, wz = stage_wind(air, wind, k, c)
            if j != 0:
                d = disturbance_tuple(dist, ts, wp)
        _, a, qd = plant_core(P, plant_kind, rotor_kind, air, xs, uu, trig, d, wx, wy, wz)
        for i in range(3):
            ks[j, i] = xs[3 + i]
            ks[j, 3 + i] = a[i]
            ks[j, 10 + i] = a[3 + i]
        for i in range(4):
            ks[j, 6 + i] = qd[i]
    for i in range(N_STATE):
        X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
    normalize_quat(X)
    return d


@jit_inline
def plant_step(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dt: float,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    dist: np.ndarray,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> int:
    """One RK4 step of the plant from ``t`` = ``k`` dt with ``u`` held (:func:`rk4_held`);
    the exit code of the new state (``acc``: unused scratch, kept for callers)."""
    rk4_held(P, plant_kind, rotor_kind, dt, t, X, u, dist, ks, Xs, wp, air, wind, k)
    return check_state(X, R)


@jit_unmanaged
def measure_accel(
    P: np.ndarray,
    opts: np.ndarray,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    dist: np.ndarray,
    noise_row: np.ndarray,
    acc_meas: np.ndarray,
    R: np.ndarray,
    wp: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> None:
    """Measured accelerations at ``t`` = ``k`` dt with the inputs ``u`` and the wind of
    step ``k`` (plant right-hand side plus the noise row) into ``acc_meas``; ``R`` of the
    state (:func:`measure_accel_given`)."""
    uu = (u[0], u[1], u[2], u[3])
    d = disturbance_tuple(dist, t, wp)
    measure_accel_given(
        P, opts, t, X, uu, flap_trig(u[0], u[1]), d, noise_row, acc_meas, R, air, wind, k
    )


@jit_unmanaged
def measure_accel_given(
    P: np.ndarray,
    opts: np.ndarray,
    t: float,
    X: np.ndarray,
    uu: F4,
    trig: F4,
    d: F9,
    noise_row: np.ndarray,
    acc_meas: np.ndarray,
    R: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> None:
    """:func:`measure_accel` at the inputs ``uu`` with their flapping sines and cosines
    ``trig`` and the disturbance sums ``d`` at ``t`` from the caller (who shares them with
    the RK4 step from ``t``, :func:`rk4_held_given`)."""
    wx, wy, wz = stage_wind(air, wind, k, 0.0)
    Rt, a, _ = plant_core(
        P, opts[O_PLANT], opts[O_ROTOR], air, state_tuple(X), uu, trig, d, wx, wy, wz
    )
    for i in range(3):
        for j in range(3):
            R[i, j] = Rt[3 * i + j]
    for i in range(6):
        acc_meas[i] = a[i] + noise_row[i]


@jit_inline
def measure(
    P: np.ndarray,
    opts: np.ndarray,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    dist: np.ndarray,
    noise_row: np.ndarray,
    acc_meas: np.ndarray,
    R: np.ndarray,
    xdot: np.ndarray,
    wp: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> tuple[float, float, float]:
    """:func:`measure_accel`, and the ZYX Euler angles of the state (``xdot``: unused
    scratch, kept for callers)."""
    measure_accel(P, opts, t, X, u, dist, noise_row, acc_meas, R, wp, air, wind, k)
    return euler_from_rot(R)
