"""The batched kernel: up to :data:`~heliafc.sim.batch_lanes.LANES` runs of one configuration
in lockstep, the plant vectorized across them.

The runs of a batch share the configuration (steps, rates, plant and rotor model, reference,
disturbances, controller and its parameters) and differ in the plant's parameters, the
initial state, the controller's state and the measurement noise: a campaign's runs, each
with its parameter draw and seed. Per step:

- the plant's right-hand side runs across the runs in vector registers
  (:mod:`heliafc.sim.batch_lanes`): the measurement at each sample and the four RK4 stages;
  a run whose bemt moments need their series is recomputed with the scalar rotor;
- the RK4 combinations and the quaternion normalization run as flat loops over the buffer;
- the flapping sines and cosines and the Euler angles of the state run across the runs
  too, with the inlined twins of the per-run kernel's functions (vectorized where the
  trigonometry is polynomial, the fast mode; one run after the other with the math
  library's);
- the controller (:func:`controller_update`), the metrics, the recording and the envelope
  checks run one run at a time, with the per-run kernel's functions.

The operations on each run are those of :func:`heliafc.sim.kernel.run_kernel`'s sampled
loop in the same order, so its results equal the per-run kernel's bit for bit (tested for
every controller). A run that ends (diverges, singular) drops out; the others go on.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc._jit import inline_twin, jit_inline, jit_unmanaged
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.model.layout import N_PARAM, N_STATE, X_QUAT
from heliafc.model.loads import DESIGN, ROTOR_LINEAR, flap_trig
from heliafc.model.plant import disturbance_tuple
from heliafc.model.rigid_body import euler_angles, rot_entries
from heliafc.sim.advance import (
    finish_metrics,
    init_metrics,
    record_at,
)
from heliafc.sim.batch_control import control_sample, lane_constants
from heliafc.sim.batch_lanes import (
    B_EUL,
    B_K,
    B_OUT,
    B_P,
    B_TRIG,
    B_U,
    B_X,
    B_XS,
    LANES,
    N_ROWS,
    lanes_design,
    lanes_full_bemt,
    lanes_full_linear,
    redo_series_lanes,
)
from heliafc.sim.kernel_layout import (
    O_PLANT,
    O_RECORD,
    O_ROTOR,
    O_SATURATE,
    O_SPS,
    O_STEPS,
    ST_OK,
)
from heliafc.sim.reference import reference_at
from heliafc.sim.rk4_step import attitude_status, envelope_status

__all__ = ["batch_scratch", "run_batch_kernel"]

# Result columns: exit code, time of the end, rows recorded.
R_STATUS, R_T_END, R_N_REC = 0, 1, 2

_flap_trig = inline_twin(flap_trig)
_rot_entries = inline_twin(rot_entries)
_euler_angles = inline_twin(euler_angles)


@jit_inline
def _set_inputs(S: np.ndarray, U: np.ndarray, n: int) -> None:
    """The inputs of each run and their flapping sines / cosines into the buffer (the spare
    lanes those of the first run, so that their outputs are finite as long as its are)."""
    for b in range(LANES):
        src = b if b < n else 0
        for i in range(4):
            S[(B_U + i) * LANES + b] = U[src, i]
    for b in range(LANES):
        sa, ca, sb, cb = _flap_trig(S[B_U * LANES + b], S[(B_U + 1) * LANES + b])
        S[B_TRIG * LANES + b] = sa
        S[(B_TRIG + 1) * LANES + b] = ca
        S[(B_TRIG + 2) * LANES + b] = sb
        S[(B_TRIG + 3) * LANES + b] = cb


@jit_inline
def _attitude_lanes(S: np.ndarray) -> None:
    """The ZYX Euler angles of every run's state (:func:`~heliafc.sim.rk4_step.check_angles`'
    rotation and angles) into the rows ``B_EUL``."""
    for b in range(LANES):
        q = (B_X + X_QUAT) * LANES + b
        Rt = _rot_entries(S[q], S[q + LANES], S[q + 2 * LANES], S[q + 3 * LANES])
        phi, theta, psi = _euler_angles(Rt[0], Rt[3], Rt[6], Rt[7], Rt[8])
        S[B_EUL * LANES + b] = phi
        S[(B_EUL + 1) * LANES + b] = theta
        S[(B_EUL + 2) * LANES + b] = psi


@jit_inline
def _rhs(
    S: np.ndarray,
    PL: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    air: Any,
    d: Any,
    active: np.ndarray,
    n: int,
) -> None:
    """The right-hand side of every run at the stage state (vectorized), then the scalar
    bemt rotor for the active runs the vector one left NaN."""
    if plant_kind == DESIGN:
        lanes_design(S, air, d)
    elif rotor_kind == ROTOR_LINEAR:
        lanes_full_linear(S, air, d)
    else:
        lanes_full_bemt(S, air, d)
        redo_series_lanes(S, PL, air, d, active, n)


@jit_inline
def _store_stage(S: np.ndarray, j: int) -> None:
    """Stage derivative j (the layout of the state) from the stage state and the outputs."""
    k = (B_K + j * N_STATE) * LANES
    for b in range(LANES):
        for i in range(3):
            S[k + i * LANES + b] = S[(B_XS + 3 + i) * LANES + b]
            S[k + (3 + i) * LANES + b] = S[(B_OUT + i) * LANES + b]
            S[k + (10 + i) * LANES + b] = S[(B_OUT + 3 + i) * LANES + b]
        for i in range(4):
            S[k + (6 + i) * LANES + b] = S[(B_OUT + 6 + i) * LANES + b]


@jit_unmanaged
def _measure_lanes(
    S: np.ndarray,
    PL: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    air: Any,
    dist: np.ndarray,
    t: float,
    wp: np.ndarray,
    active: np.ndarray,
    n: int,
) -> None:
    """The right-hand side of every run at its state and held inputs (the measurement at a
    sample): the outputs rows of the buffer."""
    for i in range(N_STATE * LANES):
        S[B_XS * LANES + i] = S[B_X * LANES + i]
    _rhs(S, PL, plant_kind, rotor_kind, air, disturbance_tuple(dist, t, wp), active, n)


@jit_unmanaged
def _rk4_lanes(
    S: np.ndarray,
    PL: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    air: Any,
    dist: np.ndarray,
    dt: float,
    t: float,
    wp: np.ndarray,
    active: np.ndarray,
    n: int,
) -> None:
    """One RK4 step of every run from ``t`` with its inputs held
    (:func:`heliafc.sim.advance.rk4_held`), and the quaternions normalized."""
    for j in range(4):
        if j == 0:
            ts, c = t, 0.0
            for i in range(N_STATE * LANES):
                S[B_XS * LANES + i] = S[B_X * LANES + i]
        else:
            c = 1.0 if j == 3 else 0.5
            kp = (B_K + (j - 1) * N_STATE) * LANES
            for i in range(N_STATE * LANES):
                S[B_XS * LANES + i] = S[B_X * LANES + i] + c * dt * S[kp + i]
            ts = t + c * dt
        if j != 2:  # stages 1 and 2 share their time
            d = disturbance_tuple(dist, ts, wp)
        _rhs(S, PL, plant_kind, rotor_kind, air, d, active, n)
        _store_stage(S, j)
    k0, k1 = B_K * LANES, (B_K + N_STATE) * LANES
    k2, k3 = (B_K + 2 * N_STATE) * LANES, (B_K + 3 * N_STATE) * LANES
    for i in range(N_STATE * LANES):
        S[B_X * LANES + i] += dt / 6.0 * (S[k0 + i] + 2.0 * S[k1 + i] + 2.0 * S[k2 + i] + S[k3 + i])
    for b in range(LANES):  # heliafc.sim.advance.normalize_quat
        q = (B_X + X_QUAT) * LANES + b
        nq = math.sqrt(
            S[q] ** 2 + S[q + LANES] ** 2 + S[q + 2 * LANES] ** 2 + S[q + 3 * LANES] ** 2
        )
        if nq > 0.0:
            for i in range(4):
                S[q + i * LANES] /= nq


@jit_inline
def _gather(S: np.ndarray, b: int, x: np.ndarray) -> None:
    """The state of run ``b`` into ``x``."""
    for i in range(N_STATE):
        x[i] = S[(B_X + i) * LANES + b]


@jit_unmanaged
def _record_lanes(
    k: int,
    t: float,
    x: np.ndarray,
    U: np.ndarray,
    acc_meas: np.ndarray,
    ref: np.ndarray,
    angles: np.ndarray,
    record_every: int,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: np.ndarray,
    active: np.ndarray,
    n: int,
) -> None:
    """The metrics and the recording of step ``k`` of every active run."""
    for b in range(n):
        if active[b]:
            n_rec[b] = record_at(
                k, t, x[b], U[b], acc_meas[b], ref, angles[b, 0], angles[b, 1], angles[b, 2],
                record_every, out[b], metrics[b], n_rec[b],
            )  # fmt: skip


@jit_unmanaged
def _check_lanes(
    S: np.ndarray,
    t_next: float,
    x: np.ndarray,
    angles: np.ndarray,
    active: np.ndarray,
    result: np.ndarray,
    n: int,
) -> int:
    """The envelope checks of every active run after a step
    (:func:`~heliafc.sim.rk4_step.check_angles`: its state gathered from the buffer, its
    Euler angles from :func:`_attitude_lanes`); the runs that end there drop out. Returns
    how many."""
    _attitude_lanes(S)
    ended = 0
    for b in range(n):
        if not active[b]:
            continue
        _gather(S, b, x[b])
        status = envelope_status(x[b])
        phi, theta, psi = 0.0, 0.0, 0.0
        if status == ST_OK:
            phi, theta = S[B_EUL * LANES + b], S[(B_EUL + 1) * LANES + b]
            psi = S[(B_EUL + 2) * LANES + b]
            status = attitude_status(phi, theta)
        angles[b, 0], angles[b, 1], angles[b, 2] = phi, theta, psi
        if status != ST_OK:
            active[b] = False
            ended += 1
            result[b, R_STATUS] = status
            result[b, R_T_END] = t_next
    return ended


def batch_scratch(n: int) -> tuple[np.ndarray, ...]:
    """The working arrays of :func:`run_batch_kernel` for ``n`` runs (it allocates none)."""
    return (
        np.zeros(N_ROWS * LANES),  # the buffer of the runs' rows
        np.zeros(LANES, dtype=np.bool_),  # which runs are still going
        np.zeros((n, 4)),  # the inputs held
        np.zeros((n, N_STATE)),
        np.zeros((n, 3, 3)),
        np.zeros((n, 3)),  # Euler angles
        np.zeros((n, 6)),  # measured accelerations
        np.zeros((n, WORK_SIZE)),
        np.zeros((n, 4, 4)),
        np.zeros((n, 4, 5)),
        np.zeros(4),  # commanded inputs
        np.zeros(18),  # reference
        np.zeros(9),  # disturbance sums
        np.zeros(n, dtype=np.int64),  # rows recorded
    )


@jit_unmanaged
def run_batch_kernel(
    PL: np.ndarray,
    Pc: np.ndarray,
    opts: np.ndarray,
    dt: float,
    X0: np.ndarray,
    U0: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    air: Any,
    noise: np.ndarray,
    ctrl: tuple[np.ndarray],
    XC: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    result: np.ndarray,
    scratch: tuple[np.ndarray, ...],
) -> None:
    """Simulate ``n = PL.shape[0] <= LANES`` runs (sampled mode, still air) in lockstep.

    Per run ``b``: the truth parameters ``PL[b]``, initial state ``X0[b]``, inputs
    ``U0[b]``, controller state ``XC[b]`` (advanced in place), noise table ``noise[b]``,
    recording ``out[b]``, metrics ``metrics[b]``; ``result[b]`` = (exit code, time of the
    end, rows recorded). Shared: the design model ``Pc``, ``opts``, ``dt``, the reference,
    the disturbances ``dist``, the air carrier ``air`` (``StillAir``) and the controller
    carrier ``ctrl``; ``scratch``: :func:`batch_scratch` of ``n``, fresh (compiled without
    reference counting, the kernel allocates nothing). Each run's outputs equal
    :func:`heliafc.sim.kernel.run_kernel`'s.
    """
    n = PL.shape[0]
    saturate = opts[O_SATURATE] != 0
    n_steps, sps = opts[O_STEPS], opts[O_SPS]
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    h = sps * dt
    S, active, U, x, R, angles, acc_meas, work, B, work45, u_cmd, ref, wp, n_rec = scratch
    for b in range(LANES):
        src = b if b < n else 0  # spare lanes fly a copy of the first run, unread
        for i in range(N_PARAM):
            S[(B_P + i) * LANES + b] = PL[src, i]
        for i in range(N_STATE):
            S[(B_X + i) * LANES + b] = X0[src, i]
    _attitude_lanes(S)
    for b in range(n):
        active[b] = True
        n_rec[b] = 0
        for i in range(U0.shape[1]):
            U[b, i] = U0[b, i]
        init_metrics(metrics[b])
        _gather(S, b, x[b])
        for i in range(3):
            angles[b, i] = S[(B_EUL + i) * LANES + b]
        result[b, R_STATUS] = ST_OK
    n_left = n
    consts = lane_constants(ctrl, Pc)
    # the buffer holds the inputs of each run (and their flapping sines / cosines) from the
    # last sample on: written when they change, read by every right-hand side until the next
    _set_inputs(S, U, n)
    k_sample, kn = 0, 0
    for k in range(n_steps + 1):
        t = k * dt
        reference_at(ref0, ref_sines, t, ref)
        if k == k_sample and k < n_steps:  # k_sample, kn: as in heliafc.sim.kernel.run_kernel
            _measure_lanes(S, PL, plant_kind, rotor_kind, air, dist, t, wp, active, n)
            k_sample += sps
            n_left -= control_sample(
                ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts
            )
            _set_inputs(S, U, n)
            kn = kn + 1 if kn + 1 < noise.shape[1] else 0
        _record_lanes(
            k, t, x, U, acc_meas, ref, angles, record_every, out, metrics, n_rec, active, n
        )
        if k == n_steps or n_left == 0:
            break
        _rk4_lanes(S, PL, plant_kind, rotor_kind, air, dist, dt, t, wp, active, n)
        n_left -= _check_lanes(S, (k + 1) * dt, x, angles, active, result, n)
    for b in range(n):
        if active[b]:
            result[b, R_T_END] = n_steps * dt
        result[b, R_N_REC] = n_rec[b]
        finish_metrics(metrics[b])
