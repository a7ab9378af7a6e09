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

from typing import Any

import numpy as np

from heliafc._jit import jit
from heliafc.control.controllers.dispatch import (
    controller_measure,
    controller_output,
    controller_update,
)
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.model.air import stage_wind
from heliafc.model.layout import N_STATE, X_QUAT
from heliafc.model.plant import plant_core_at, write_rhs
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.advance import (
    check_angles,
    check_state,
    finish_metrics,
    init_metrics,
    measure_accel,
    normalize_quat,
    record_at,
    record_step,
    rk4_held,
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

__all__ = ["run_kernel"]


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


@jit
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
    air: Any,
    wind: np.ndarray,
    noise: np.ndarray,
    ctrl: tuple[np.ndarray],
    xc0: np.ndarray,
    out: np.ndarray,
    metrics: np.ndarray,
) -> tuple[int, float, int]:
    """Simulate one sampled closed-loop run; returns (status, time of the end, rows
    recorded).

    Every ``opts[O_SPS]`` RK4 steps the controller measures the
    accelerations (plant right-hand side at the held inputs plus the sample's
    noise row), updates its state and sets new inputs, held until the next
    sample (:func:`heliafc.sim.advance.rk4_held` per step). A continuous run calls
    :func:`run_continuous` instead (chosen by the caller, so that a sampled-only controller
    never compiles the continuous loop).
    """
    saturate = opts[O_SATURATE] != 0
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
    acc_meas = np.zeros(6)
    init_metrics(metrics)
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    h = sps * dt
    n_rec = 0
    status = ST_OK
    t = 0.0
    # R and the Euler angles of X, computed once per step (by the envelope check after it)
    quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    for k in range(n_steps + 1):
        t = k * dt
        reference_at(ref0, ref_sines, t, ref)
        if k % sps == 0 and k < n_steps:
            nz = noise[(k // sps) % noise.shape[0]]
            measure_accel(P, opts, t, X, u, dist, nz, acc_meas, R, wp, air, wind, k)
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
        n_rec = record_at(
            k, t, X, u, acc_meas, ref, phi, theta, psi, record_every, out, metrics, n_rec
        )
        if k == n_steps:
            break
        rk4_held(P, plant_kind, rotor_kind, dt, t, X, u, dist, ks, Xs, wp, air, wind, k)
        status, phi, theta, psi = check_angles(X, R)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec
