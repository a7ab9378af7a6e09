"""The plant side of the compiled loop: metrics (72), recording, saturation, and the
plant advanced over a stretch of steps (the step itself, the envelope checks and the
measured accelerations are :mod:`heliafc.sim.rk4_step`, re-exported here).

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
from heliafc.model.layout import N_STATE, P_LIM_HI, P_LIM_LO, X_QUAT
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.kernel_layout import (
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
    ST_OK,
)
from heliafc.sim.reference import reference_at
from heliafc.sim.rk4_step import (
    check_angles,
    check_state,
    measure,
    measure_accel,
    measure_accel_given,
    normalize_quat,
    plant_step,
    rk4_held,
    rk4_held_given,
    state_rotation,
)

__all__ = [
    "advance_held",
    "check_angles",
    "check_state",
    "finish_metrics",
    "init_metrics",
    "measure",
    "measure_accel",
    "measure_accel_given",
    "normalize_quat",
    "plant_step",
    "record_at",
    "record_final",
    "record_step",
    "rk4_held",
    "rk4_held_given",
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
    state_rotation(X, R)
    reference_at(ref0, ref_sines, t, ref)
    phi, theta, psi = euler_from_rot(R)
    return record_at(k, t, X, u, acc_meas, ref, phi, theta, psi, record_every, out, metrics, n_rec)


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
