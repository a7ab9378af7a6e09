"""The plant side of the compiled loop: one RK4 step with the inputs held, metrics (72),
recording, the envelope checks, the measured accelerations.

:func:`advance_held` (the plant over a stretch of steps with the inputs held)
is the one compiled plant advance: the kernel's sampled loop uses the same
step, and controllers written in Python and the gymnasium environment call
it between their samples.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.model.air import stage_wind
from heliafc.model.layout import N_STATE, P_LIM_HI, P_LIM_LO, X_QUAT
from heliafc.model.loads import flap_trig
from heliafc.model.plant import disturbance_tuple, plant_core, plant_core_at, state_tuple
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.kernel_layout import (
    ATTITUDE_LIMIT,
    C_ACC,
    C_REF,
    C_T,
    C_U,
    C_X,
    M_COUNT,
    M_E_POS,
    M_E_YAW,
    M_FINAL_POS,
    M_FINAL_YAW,
    M_HEADING_LOST_T,
    M_MAX_HEADING,
    M_MAX_PITCH,
    M_MAX_ROLL,
    M_UMAX,
    M_UMIN,
    M_YAW_PREV,
    M_YAW_UNWRAPPED,
    O_PLANT,
    O_RECORD,
    O_ROTOR,
    POSITION_LIMIT,
    ST_ATTITUDE,
    ST_NONFINITE,
    ST_OK,
    ST_POSITION,
)
from heliafc.sim.reference import reference_at

__all__ = [
    "advance_held",
    "check_angles",
    "check_state",
    "finish_metrics",
    "init_metrics",
    "measure",
    "measure_accel",
    "normalize_quat",
    "plant_step",
    "record_at",
    "record_final",
    "record_step",
    "rk4_held",
    "saturate_inputs",
]


@jit
def saturate_inputs(P: np.ndarray, saturate: bool, u_cmd: np.ndarray, u: np.ndarray) -> None:
    for i in range(4):
        v = u_cmd[i]
        if saturate:
            v = min(max(v, P[P_LIM_LO + i]), P[P_LIM_HI + i])  # Eq. (75)
        u[i] = v


@jit
def init_metrics(metrics: np.ndarray) -> None:
    """Reset ``metrics`` before the first step."""
    metrics[:] = 0.0
    for i in range(4):
        metrics[M_UMIN + i] = math.inf
        metrics[M_UMAX + i] = -math.inf
    metrics[M_HEADING_LOST_T] = -1.0


@jit_inline
def _update_metrics(
    t: float,
    x: np.ndarray,
    ref: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    u: np.ndarray,
    metrics: np.ndarray,
) -> None:
    """Add step ``t`` to the metrics; (phi, theta, psi): the ZYX Euler angles of ``x``."""
    ep = math.sqrt((x[0] - ref[0]) ** 2 + (x[1] - ref[1]) ** 2 + (x[2] - ref[2]) ** 2)
    e_yaw = wrap_angle(psi - ref[3])
    ey = abs(e_yaw)
    if metrics[M_COUNT] == 0.0:
        unwrapped = e_yaw
    else:
        unwrapped = metrics[M_YAW_UNWRAPPED] + wrap_angle(e_yaw - metrics[M_YAW_PREV])
    metrics[M_YAW_UNWRAPPED] = unwrapped
    metrics[M_YAW_PREV] = e_yaw
    metrics[M_MAX_HEADING] = max(metrics[M_MAX_HEADING], abs(unwrapped))
    if abs(unwrapped) > math.pi and metrics[M_HEADING_LOST_T] < 0.0:
        metrics[M_HEADING_LOST_T] = t
    metrics[M_E_POS] += ep  # Eq. (72), summed; divided by the count at the end
    metrics[M_E_YAW] += ey
    metrics[M_COUNT] += 1.0
    metrics[M_MAX_ROLL] = max(metrics[M_MAX_ROLL], abs(phi))
    metrics[M_MAX_PITCH] = max(metrics[M_MAX_PITCH], abs(theta))
    for i in range(4):
        metrics[M_UMIN + i] = min(metrics[M_UMIN + i], u[i])
        metrics[M_UMAX + i] = max(metrics[M_UMAX + i], u[i])
    metrics[M_FINAL_POS] = ep
    metrics[M_FINAL_YAW] = ey


@jit
def finish_metrics(metrics: np.ndarray) -> None:
    """Turn the sums of Eq. (72) into means."""
    if metrics[M_COUNT] > 0:
        metrics[M_E_POS] /= metrics[M_COUNT]
        metrics[M_E_YAW] /= metrics[M_COUNT]


@jit_inline
def record_at(
    k: int,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    acc_meas: np.ndarray,
    ref: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    record_every: int,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
) -> int:
    """Metrics at step ``k`` and, every ``record_every`` steps, one row of ``out``; ``ref``:
    the reference at ``t``, (phi, theta, psi): the Euler angles of ``X``."""
    _update_metrics(t, X, ref, phi, theta, psi, u, metrics)
    if record_every > 0 and k % record_every == 0:
        out[n_rec, C_T] = t
        for i in range(N_STATE):
            out[n_rec, C_X + i] = X[i]
        for i in range(4):
            out[n_rec, C_U + i] = u[i]
        for i in range(6):
            out[n_rec, C_ACC + i] = acc_meas[i]
        for i in range(3):
            out[n_rec, C_REF + i] = ref[i]
        out[n_rec, C_REF + 3] = wrap_angle(ref[3])
        n_rec += 1
    return n_rec


@jit_inline
def record_step(
    k: int,
    t: float,
    X: np.ndarray,
    u: np.ndarray,
    acc_meas: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    record_every: int,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
    R: np.ndarray,
    ref: np.ndarray,
) -> int:
    """:func:`record_at` with the reference and the angles computed here (``R``, ``ref``:
    scratch)."""
    quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
    reference_at(ref0, ref_sines, t, ref)
    phi, theta, psi = euler_from_rot(R)
    return record_at(k, t, X, u, acc_meas, ref, phi, theta, psi, record_every, out, metrics, n_rec)


@jit_inline
def check_angles(x: np.ndarray, R: np.ndarray) -> tuple[int, float, float, float]:
    """(exit code, phi, theta, psi) of the state ``x``: the envelope checks, and ``R`` and
    the ZYX Euler angles of its attitude (zeros when it is not finite or out of range)."""
    for i in range(N_STATE):
        if not math.isfinite(x[i]):
            return ST_NONFINITE, 0.0, 0.0, 0.0
    if abs(x[0]) > POSITION_LIMIT or abs(x[1]) > POSITION_LIMIT or abs(x[2]) > POSITION_LIMIT:
        return ST_POSITION, 0.0, 0.0, 0.0
    quat_to_rot(x[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    if abs(phi) >= ATTITUDE_LIMIT or abs(theta) >= ATTITUDE_LIMIT:
        return ST_ATTITUDE, phi, theta, psi
    return ST_OK, phi, theta, psi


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


@jit_inline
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
    """One RK4 step of the plant from ``t`` = ``k`` dt with ``u`` held, into ``X``.

    Stage j at t + c_j dt from X + c_j dt k_{j-1}; the air carrier ``air`` and the wind
    table ``wind`` (:mod:`heliafc.model.air`), interpolated linearly to the stage time.
    The inputs, and so the flapping sines and cosines, are the same at every stage.
    """
    uu = (u[0], u[1], u[2], u[3])
    trig = flap_trig(u[0], u[1])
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
        if j != 2:
            wx, wy, wz = stage_wind(air, wind, k, c)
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


@jit_inline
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
    state."""
    wx, wy, wz = stage_wind(air, wind, k, 0.0)
    Rt, a, _ = plant_core_at(P, opts[O_PLANT], opts[O_ROTOR], air, X, u, dist, t, wp, wx, wy, wz)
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


@jit
def advance_held(
    P: np.ndarray,
    opts: np.ndarray,
    dt: float,
    k0: int,
    k1: int,
    X: np.ndarray,
    u: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    air: Any,
    wind: np.ndarray,
    acc_meas: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
) -> tuple[int, int, float]:
    """The plant over steps ``k0`` .. ``k1 - 1`` with the inputs ``u`` held: metrics and
    recording at each step's start, then one RK4 step (:func:`rk4_held`, as in the
    kernel's sampled loop). The entry point for controllers outside the kernel (Python
    controllers, the gymnasium environment). ``air``, ``wind``: the run's air carrier and
    wind table (:mod:`heliafc.model.air`). Returns (status, rows recorded, time reached).
    """
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    ks, Xs, wp = np.zeros((4, N_STATE)), np.zeros(N_STATE), np.zeros(9)
    R, ref = np.zeros((3, 3)), np.zeros(18)
    quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    for k in range(k0, k1):
        t = k * dt
        reference_at(ref0, ref_sines, t, ref)
        n_rec = record_at(
            k, t, X, u, acc_meas, ref, phi, theta, psi, record_every, out, metrics, n_rec
        )
        rk4_held(P, plant_kind, rotor_kind, dt, t, X, u, dist, ks, Xs, wp, air, wind, k)
        status, phi, theta, psi = check_angles(X, R)
        if status != ST_OK:
            return status, n_rec, (k + 1) * dt
    return ST_OK, n_rec, k1 * dt


@jit
def record_final(
    k: int,
    dt: float,
    X: np.ndarray,
    u: np.ndarray,
    acc_meas: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    record_every: int,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
) -> int:
    """Metrics and recording at the last step ``k`` of a completed run; the means of (72)."""
    n_rec = record_step(
        k,
        k * dt,
        X,
        u,
        acc_meas,
        ref0,
        ref_sines,
        record_every,
        out,
        metrics,
        n_rec,
        np.zeros((3, 3)),
        np.zeros(18),
    )
    finish_metrics(metrics)
    return n_rec
