"""The compiled closed loop: RK4 plant, sampled or continuous controller, metrics.

One call of :func:`run_kernel` simulates one run. Its inputs are grouped
flat arrays with named layouts (built by :func:`heliafc.sim.simulate.simulate`):

- ``P``, ``Pc``: parameter vectors of the plant (truth) and of the model the
  controller believes (:mod:`heliafc.model.layout`);
- ``opts`` (int64, :data:`N_OPTS`): plant and rotor model, controller code,
  saturation, continuous mode, step counts, recording stride (``O_*``);
- the reference (``ref0``, ``ref_sines``), disturbances ``dist`` and
  measurement noise ``noise`` tables;
- the controller component: its parameters ``cp`` and initial state ``xc0``
  (:mod:`heliafc.control.controllers`);
- outputs: ``out`` (rows x :data:`N_COLS`, columns ``C_*``) and ``metrics``
  (:data:`N_METRICS`, entries ``M_*``).

:func:`advance_held` (the plant over a stretch of steps with the inputs held)
is the one compiled plant advance: the built-in sampled loop, controllers
written in Python and the gymnasium environment all use it. Everything runs
compiled (numba) or as plain Python (``NUMBA_DISABLE_JIT=1``).
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.dispatch import (
    controller_measure,
    controller_output,
    controller_update,
)
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.model.layout import N_STATE, P_LIM_HI, P_LIM_LO, X_QUAT
from heliafc.model.plant import plant_rhs
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.reference import reference_at
from heliafc.sim.status import ExitReason

__all__ = [
    "N_COLS",
    "N_METRICS",
    "N_OPTS",
    "advance_held",
    "finish_metrics",
    "init_metrics",
    "measure",
    "record_final",
    "run_kernel",
]

# Exit codes, from the one table in heliafc.sim.status.
ST_OK = int(ExitReason.COMPLETED)
ST_NONFINITE = int(ExitReason.NONFINITE)
ST_POSITION = int(ExitReason.POSITION_ENVELOPE)
ST_ATTITUDE = int(ExitReason.ATTITUDE_ENVELOPE)
ST_SINGULAR = int(ExitReason.SINGULAR_CONTROL)
POSITION_LIMIT = 1000.0  # m
ATTITUDE_LIMIT = math.radians(85.0)  # rad, |roll| and |pitch|

# Layout of ``opts``.
O_PLANT, O_ROTOR, O_CTRL, O_SATURATE, O_CONTINUOUS, O_STEPS, O_SPS, O_RECORD = range(8)
N_OPTS = 8

# Columns of the recording ``out``: time, plant state (13), applied inputs (4),
# measured accelerations (6), reference [x_d, y_d, z_d, psi_d (wrapped)].
C_T, C_X, C_U, C_ACC, C_REF = 0, 1, 1 + N_STATE, 5 + N_STATE, 11 + N_STATE
N_COLS = 15 + N_STATE

# Layout of the metrics vector.
M_E_POS, M_E_YAW, M_COUNT, M_MAX_ROLL, M_MAX_PITCH = 0, 1, 2, 3, 4
M_UMIN, M_UMAX, M_FINAL_POS, M_FINAL_YAW = 5, 9, 13, 14
# Unwrapped heading error (rad), its last wrapped value, its largest magnitude, and the
# first time it exceeded pi (-1: never).
M_YAW_UNWRAPPED, M_YAW_PREV, M_MAX_HEADING, M_HEADING_LOST_T = 15, 16, 17, 18
N_METRICS = 19


@jit
def _saturate(P: np.ndarray, saturate: bool, u_cmd: np.ndarray, u: np.ndarray) -> None:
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


@jit
def _update_metrics(
    t: float, x: np.ndarray, ref: np.ndarray, R: np.ndarray, u: np.ndarray, metrics: np.ndarray
) -> None:
    phi, theta, psi = euler_from_rot(R)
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
def _record_step(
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
    """Metrics at step ``k`` and, every ``record_every`` steps, one row of ``out``."""
    quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
    reference_at(ref0, ref_sines, t, ref)
    _update_metrics(t, X, ref, R, u, metrics)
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


@jit
def _check(x: np.ndarray, R: np.ndarray) -> int:
    for i in range(N_STATE):
        if not math.isfinite(x[i]):
            return ST_NONFINITE
    if abs(x[0]) > POSITION_LIMIT or abs(x[1]) > POSITION_LIMIT or abs(x[2]) > POSITION_LIMIT:
        return ST_POSITION
    quat_to_rot(x[X_QUAT : X_QUAT + 4], R)
    phi, theta, _ = euler_from_rot(R)
    if abs(phi) >= ATTITUDE_LIMIT or abs(theta) >= ATTITUDE_LIMIT:
        return ST_ATTITUDE
    return ST_OK


@jit
def _normalize_quat(x: np.ndarray) -> None:
    n = math.sqrt(x[6] ** 2 + x[7] ** 2 + x[8] ** 2 + x[9] ** 2)
    if n > 0.0:
        for i in range(6, 10):
            x[i] /= n


@jit_inline
def _plant_step(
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
) -> int:
    """One RK4 step of the plant from ``t`` with ``u`` held; the exit code of the new state.

    Stage j at t + c_j dt from X + c_j dt k_{j-1}.
    """
    plant_rhs(t, X, u, P, plant_kind, rotor_kind, dist, wp, R, ks[0], acc)
    for j in range(1, 4):
        c = 1.0 if j == 3 else 0.5
        for i in range(N_STATE):
            Xs[i] = X[i] + c * dt * ks[j - 1, i]
        plant_rhs(t + c * dt, Xs, u, P, plant_kind, rotor_kind, dist, wp, R, ks[j], acc)
    for i in range(N_STATE):
        X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
    _normalize_quat(X)
    return _check(X, R)


@jit
def _advance(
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
    acc_meas: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    ref: np.ndarray,
) -> tuple[int, int, float]:
    """Steps ``k0`` .. ``k1 - 1`` of the plant with ``u`` held: metrics and recording at
    each step's start, then one RK4 step. Returns (status, rows recorded, time reached)."""
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    for k in range(k0, k1):
        t = k * dt
        n_rec = _record_step(
            k, t, X, u, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, R, ref
        )
        status = _plant_step(P, plant_kind, rotor_kind, dt, t, X, u, dist, ks, Xs, wp, R, acc)
        if status != ST_OK:
            return status, n_rec, (k + 1) * dt
    return ST_OK, n_rec, k1 * dt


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
) -> tuple[float, float, float]:
    """Measured accelerations at ``t`` with the inputs ``u`` (plant right-hand side plus
    the noise row) into ``acc_meas``; ``R`` and the returned ZYX Euler angles of the state."""
    plant_rhs(t, X, u, P, opts[O_PLANT], opts[O_ROTOR], dist, wp, R, xdot, acc_meas)
    for i in range(6):
        acc_meas[i] += noise_row[i]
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
    acc_meas: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
) -> tuple[int, int, float]:
    """The plant over steps ``k0`` .. ``k1 - 1`` with the inputs ``u`` held (entry point
    for controllers outside the kernel: Python controllers, the gymnasium environment)."""
    ks = np.zeros((4, N_STATE))
    return _advance(
        P,
        opts,
        dt,
        k0,
        k1,
        X,
        u,
        ref0,
        ref_sines,
        dist,
        acc_meas,
        out,
        metrics,
        n_rec,
        ks,
        np.zeros(N_STATE),
        np.zeros(9),
        np.zeros((3, 3)),
        np.zeros(6),
        np.zeros(18),
    )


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
    n_rec = _record_step(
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


@jit
def _closed_loop_rhs(
    t: float,
    X: np.ndarray,
    noise_row: np.ndarray,
    P: np.ndarray,
    Pc: np.ndarray,
    opts: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    cp: np.ndarray,
    u_cmd: np.ndarray,
    u: np.ndarray,
    dX: np.ndarray,
    acc: np.ndarray,
    ref: np.ndarray,
    R: np.ndarray,
    wp: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """Continuous mode: derivative of [plant (13), controller state]; False if singular."""
    code = opts[O_CTRL]
    x = X[0:N_STATE]
    xc = X[N_STATE:]
    dxc = dX[N_STATE:]
    quat_to_rot(x[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    reference_at(ref0, ref_sines, t, ref)
    if not controller_output(
        code, t, x, R, phi, theta, psi, ref, Pc, cp, xc, u_cmd, dxc, work, B, work45
    ):
        return False
    _saturate(P, opts[O_SATURATE] != 0, u_cmd, u)
    plant_rhs(t, X, u, P, opts[O_PLANT], opts[O_ROTOR], dist, wp, R, dX, acc)
    for i in range(6):
        acc[i] += noise_row[i]
    controller_measure(code, t, x, R, phi, theta, acc, Pc, cp, xc, u, dxc, work)
    return True


@jit
def _run_continuous(
    P: np.ndarray,
    Pc: np.ndarray,
    opts: np.ndarray,
    dt: float,
    x0: np.ndarray,
    u0: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    noise: np.ndarray,
    cp: np.ndarray,
    xc0: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
) -> tuple[int, float, int]:
    """Continuous mode: the controller at every RK4 stage, its state integrated with the
    plant's; ``noise[k]`` held over the stages of step k."""
    n_steps, record_every = opts[O_STEPS], opts[O_RECORD]
    nX = N_STATE + xc0.shape[0]
    X = np.zeros(nX)
    X[0:N_STATE] = x0
    X[N_STATE:] = xc0
    ks = np.zeros((4, nX))
    Xs = np.zeros(nX)
    wp = np.zeros(9)
    R = np.zeros((3, 3))
    B = np.zeros((4, 4))
    work45 = np.zeros((4, 5))
    work = np.zeros(WORK_SIZE)
    u_cmd = np.zeros(4)
    u = u0.copy()
    u_stage = np.zeros(4)  # inputs at the inner RK4 stages
    ref = np.zeros(18)
    acc = np.zeros(6)
    acc_meas = np.zeros(6)
    init_metrics(metrics)
    n_rec = 0
    status = ST_OK
    t = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        nz = noise[k % noise.shape[0]]
        if not _closed_loop_rhs(
            t,
            X,
            nz,
            P,
            Pc,
            opts,
            ref0,
            ref_sines,
            dist,
            cp,
            u_cmd,
            u,
            ks[0],
            acc,
            ref,
            R,
            wp,
            work,
            B,
            work45,
        ):
            status = ST_SINGULAR
            break
        for i in range(6):
            acc_meas[i] = acc[i]
        n_rec = _record_step(
            k, t, X, u, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, R, ref
        )
        if k == n_steps:
            break
        ok = True
        for j in range(1, 4):
            c = 1.0 if j == 3 else 0.5
            for i in range(nX):
                Xs[i] = X[i] + c * dt * ks[j - 1, i]
            if not _closed_loop_rhs(
                t + c * dt,
                Xs,
                nz,
                P,
                Pc,
                opts,
                ref0,
                ref_sines,
                dist,
                cp,
                u_cmd,
                u_stage,
                ks[j],
                acc,
                ref,
                R,
                wp,
                work,
                B,
                work45,
            ):
                ok = False
        if not ok:
            status = ST_SINGULAR
            break
        for i in range(nX):
            X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
        _normalize_quat(X)
        status = _check(X, R)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec


@jit
def run_kernel(
    P: np.ndarray,
    Pc: np.ndarray,
    opts: np.ndarray,
    dt: float,
    x0: np.ndarray,
    u0: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    noise: np.ndarray,
    cp: np.ndarray,
    xc0: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
) -> tuple[int, float, int]:
    """Simulate one closed-loop run; returns (status, time of the end, rows recorded).

    Sampled mode: every ``opts[O_SPS]`` RK4 steps the controller measures the
    accelerations (plant right-hand side at the held inputs plus the sample's
    noise row), updates its state and sets new inputs, held until the next
    sample (:func:`_advance`). Continuous mode: :func:`_run_continuous`.
    """
    if opts[O_CONTINUOUS] != 0:
        return _run_continuous(
            P, Pc, opts, dt, x0, u0, ref0, ref_sines, dist, noise, cp, xc0, out, metrics
        )
    code, saturate = opts[O_CTRL], opts[O_SATURATE] != 0
    n_steps, sps = opts[O_STEPS], opts[O_SPS]
    X = x0.copy()
    xc = xc0.copy()
    ks = np.zeros((4, N_STATE))
    Xs = np.zeros(N_STATE)
    wp = np.zeros(9)
    R = np.zeros((3, 3))
    B = np.zeros((4, 4))
    work45 = np.zeros((4, 5))
    work = np.zeros(WORK_SIZE)
    u_cmd = np.zeros(4)
    u = u0.copy()
    ref = np.zeros(18)
    acc = np.zeros(6)
    acc_meas = np.zeros(6)
    init_metrics(metrics)
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    h = sps * dt
    n_rec = 0
    status = ST_OK
    t = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        if k % sps == 0 and k < n_steps:
            phi, theta, psi = measure(
                P, opts, t, X, u, dist, noise[(k // sps) % noise.shape[0]], acc_meas, R, ks[0], wp
            )
            reference_at(ref0, ref_sines, t, ref)
            if not controller_update(
                code,
                t,
                h,
                X,
                R,
                phi,
                theta,
                psi,
                acc_meas,
                ref,
                Pc,
                cp,
                xc,
                u,
                u_cmd,
                work,
                B,
                work45,
            ):
                status = ST_SINGULAR
                break
            _saturate(P, saturate, u_cmd, u)
        n_rec = _record_step(
            k, t, X, u, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, R, ref
        )
        if k == n_steps:
            break
        status = _plant_step(P, plant_kind, rotor_kind, dt, t, X, u, dist, ks, Xs, wp, R, acc)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec
