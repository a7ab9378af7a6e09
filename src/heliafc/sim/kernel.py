"""The compiled closed loop: one call of :func:`run_kernel` (sampled) or
:func:`run_continuous` simulates one run.

Its inputs are grouped flat arrays with named layouts
(:mod:`heliafc.sim.kernel_layout`, built by :func:`heliafc.sim.simulate.simulate`):

- ``P``, ``Pc``: parameter vectors of the plant (truth) and of the model the
  controller believes (:mod:`heliafc.model.layout`);
- ``opts`` (int64): plant and rotor model, controller code, saturation,
  continuous mode (the caller then calls :func:`run_continuous`), step counts,
  recording stride (``O_*``);
- the reference (``ref0``: the set-point, or with waypoints a table that also
  holds their trajectory, :mod:`heliafc.sim.waypoints`; ``ref_sines``), disturbance ``dist`` and
  measurement noise ``noise`` tables;
- the air: its carrier ``air`` (:mod:`heliafc.model.air`), whose type selects
  the wind and aerodynamics code at compile time (``StillAir``: the paper's
  plant), and the wind table ``wind`` (NED, m/s, one row per step);
- the controller component: its parameters in their carrier ``ctrl`` (whose
  type selects the controller at compile time, :mod:`heliafc.control.controllers.codes`)
  and its initial state ``xc0``
  (:mod:`heliafc.control.controllers`);
- outputs: ``out`` (rows x ``N_COLS``, columns ``C_*``) and ``metrics``
  (``N_METRICS``, entries ``M_*``).

The plant side (RK4 step, metrics, recording, checks) is
:mod:`heliafc.sim.advance`. Everything runs compiled (numba) or as plain
Python (``NUMBA_DISABLE_JIT=1``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc._jit import jit_unmanaged
from heliafc.control.controllers.dispatch import (
    controller_measure,
    controller_output,
    controller_update,
)
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.model.air import stage_wind
from heliafc.model.layout import N_STATE, X_QUAT
from heliafc.model.loads import flap_trig
from heliafc.model.plant import disturbance_tuple, plant_core_at, write_rhs
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.advance import (
    check_angles,
    check_state,
    finish_metrics,
    init_metrics,
    measure_accel_given,
    normalize_quat,
    record_at,
    record_step,
    rk4_held_given,
    saturate_inputs,
)
from heliafc.sim.kernel_layout import (
    O_PLANT,
    O_RECORD,
    O_ROTOR,
    O_SATURATE,
    O_SPS,
    O_STEPS,
    ST_OK,
    ST_SINGULAR,
)
from heliafc.sim.reference import reference_at
from heliafc.sim.rk4_step import state_rotation

__all__ = ["continuous_scratch", "kernel_scratch", "run_continuous", "run_kernel"]


@jit_unmanaged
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
    ctrl: tuple[np.ndarray],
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
    air: Any,
    wx: float,
    wy: float,
    wz: float,
) -> bool:
    """Continuous mode: derivative of [plant (13), controller state]; False if singular.
    ``air``: the air carrier, (wx, wy, wz): the wind at ``t`` (NED, m/s)."""
    x = X[0:N_STATE]
    xc = X[N_STATE:]
    dxc = dX[N_STATE:]
    state_rotation(x, R)
    phi, theta, psi = euler_from_rot(R)
    reference_at(ref0, ref_sines, t, ref)
    if not controller_output(
        ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45
    ):
        return False
    saturate_inputs(P, opts[O_SATURATE] != 0, u_cmd, u)
    Rt, a, qd = plant_core_at(P, opts[O_PLANT], opts[O_ROTOR], air, X, u, dist, t, wp, wx, wy, wz)
    write_rhs(X, Rt, a, qd, R, dX, acc)
    for i in range(6):
        acc[i] += noise_row[i]
    controller_measure(ctrl, t, x, R, phi, theta, acc, Pc, xc, u, dxc, work)
    return True


def _loop_scratch(n: int) -> tuple[np.ndarray, ...]:
    """The scratch both loops share, for a state of ``n``: RK4 stage derivatives, stage state,
    disturbance sums, R, the controller's B, work45 and work, the commanded inputs."""
    return (
        np.zeros((4, n)),
        np.zeros(n),
        np.zeros(9),
        np.zeros((3, 3)),
        np.zeros((4, 4)),
        np.zeros((4, 5)),
        np.zeros(WORK_SIZE),
        np.zeros(4),
    )


def continuous_scratch(x0: np.ndarray, xc0: np.ndarray, u0: np.ndarray) -> tuple[np.ndarray, ...]:
    """The working arrays of :func:`run_continuous`: [plant state, controller state] and the
    inputs (from the initial ones), :func:`_loop_scratch`, then the inputs at the inner RK4
    stages, the reference, the accelerations and the measured accelerations."""
    X = np.concatenate([x0, xc0])
    tail = (np.zeros(4), np.zeros(18), np.zeros(6), np.zeros(6))
    return (X, u0.copy(), *_loop_scratch(X.shape[0]), *tail)


@jit_unmanaged
def run_continuous(
    P: np.ndarray,
    Pc: np.ndarray,
    opts: np.ndarray,
    dt: float,
    x0: np.ndarray,
    u0: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    air: Any,
    wind: np.ndarray,
    noise: np.ndarray,
    ctrl: tuple[np.ndarray],
    xc0: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    scratch: tuple[np.ndarray, ...],
) -> tuple[int, float, int]:
    """Continuous mode: the controller at every RK4 stage, its state integrated with the
    plant's; ``noise[k]`` held over the stages of step k. ``scratch``:
    :func:`continuous_scratch` of the run (compiled without reference counting)."""
    n_steps, record_every = opts[O_STEPS], opts[O_RECORD]
    nX = N_STATE + xc0.shape[0]
    X, u, ks, Xs, wp, R, B, work45, work, u_cmd, u_stage, ref, acc, acc_meas = scratch
    init_metrics(metrics)
    n_rec = 0
    status = ST_OK
    t = 0.0
    row = 0  # k % rows, without the integer division
    for k in range(n_steps + 1):
        t = k * dt
        nz = noise[row]
        row = row + 1 if row + 1 < noise.shape[0] else 0
        wx, wy, wz = stage_wind(air, wind, k, 0.0)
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
            ctrl,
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
            air,
            wx,
            wy,
            wz,
        ):
            status = ST_SINGULAR
            break
        for i in range(6):
            acc_meas[i] = acc[i]
        n_rec = record_step(
            k, t, X, u, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, R, ref
        )
        if k == n_steps:
            break
        ok = True
        for j in range(1, 4):
            c = 1.0 if j == 3 else 0.5
            for i in range(nX):
                Xs[i] = X[i] + c * dt * ks[j - 1, i]
            if j != 2:
                wx, wy, wz = stage_wind(air, wind, k, c)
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
                ctrl,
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
                air,
                wx,
                wy,
                wz,
            ):
                ok = False
        if not ok:
            status = ST_SINGULAR
            break
        for i in range(nX):
            X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
        normalize_quat(X)
        status = check_state(X, R)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec


def kernel_scratch(x0: np.ndarray, xc0: np.ndarray, u0: np.ndarray) -> tuple[np.ndarray, ...]:
    """The working arrays of :func:`run_kernel`: the state, controller state and inputs
    (copies of the initial ones), :func:`_loop_scratch`, then the reference and the measured
    accelerations."""
    return (x0.copy(), xc0.copy(), u0.copy(), *_loop_scratch(N_STATE), np.zeros(18), np.zeros(6))


@jit_unmanaged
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
    air: Any,
    wind: np.ndarray,
    noise: np.ndarray,
    ctrl: tuple[np.ndarray],
    xc0: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
    scratch: tuple[np.ndarray, ...],
) -> tuple[int, float, int]:
    """Simulate one sampled closed-loop run; returns (status, time of the end, rows
    recorded). ``scratch``: :func:`kernel_scratch` of the run's ``x0``, ``xc0`` and ``u0``
    (compiled without reference counting, the loop allocates nothing).

    Every ``opts[O_SPS]`` RK4 steps the controller measures the
    accelerations (plant right-hand side at the held inputs plus the sample's
    noise row), updates its state and sets new inputs, held until the next
    sample (:func:`heliafc.sim.rk4_step.rk4_held_given` per step). A continuous run calls
    :func:`run_continuous` instead (chosen by the caller, so that a sampled-only controller
    never compiles the continuous loop).
    """
    saturate = opts[O_SATURATE] != 0
    n_steps, sps = opts[O_STEPS], opts[O_SPS]
    X, xc, u, ks, Xs, wp, R, B, work45, work, u_cmd, ref, acc_meas = scratch
    init_metrics(metrics)
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    h = sps * dt
    n_rec = 0
    status = ST_OK
    t = 0.0
    # R and the Euler angles of X, computed once per step (by the envelope check after it)
    quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    # the held inputs and their flapping sines and cosines, computed once per sample
    uu = (u[0], u[1], u[2], u[3])
    trig = flap_trig(u[0], u[1])
    # the next sample's step and its noise row ((k // sps) % rows, kept without an integer
    # division per step)
    k_sample, row = 0, 0
    # the disturbance sums at t_d (the last RK4 stage's), the next step's where its time
    # rounds to the same value
    t_d, d_next = math.nan, disturbance_tuple(dist, 0.0, wp)
    for k in range(n_steps + 1):
        t = k * dt
        reference_at(ref0, ref_sines, t, ref)
        # the disturbances at t, for the measurement and the step from t alike
        d0 = d_next if t == t_d else disturbance_tuple(dist, t, wp)
        sample = k == k_sample and k < n_steps
        if sample:
            nz = noise[row]
            k_sample += sps
            row = row + 1 if row + 1 < noise.shape[0] else 0
            measure_accel_given(P, opts, t, X, uu, trig, d0, nz, acc_meas, R, air, wind, k)
            if not controller_update(
                ctrl,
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
                xc,
                u,
                u_cmd,
                work,
                B,
                work45,
            ):
                status = ST_SINGULAR
                break
            saturate_inputs(P, saturate, u_cmd, u)
            uu = (u[0], u[1], u[2], u[3])
            trig = flap_trig(u[0], u[1])
        n_rec = record_at(
            k, t, X, u, acc_meas, ref, phi, theta, psi, record_every, out, metrics, n_rec
        )
        if k == n_steps:
            break
        d_next = rk4_held_given(
            P, plant_kind, rotor_kind, dt, t, X, uu, trig, d0, dist, ks, Xs, wp, air, wind, k
        )
        t_d = t + dt  # the last stage's time, t + 1.0 dt
        status, phi, theta, psi = check_angles(X, R)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec
