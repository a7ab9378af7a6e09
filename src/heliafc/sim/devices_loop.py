"""The kernel's sampled loop with servos, first-order flapping and an IMU (any of them).

The same order as :func:`heliafc.sim.kernel.run_kernel`'s sampled loop
(measure, controller update, limits (75), RK4 steps with the command held),
on the extended state [plant, servos, flapping] of
:mod:`heliafc.sim.actuators` and with the IMU of :mod:`heliafc.sim.imu`.
:func:`heliafc.sim.kernel.run_kernel` branches here once per run when
``dev[D_ON]`` is set; without devices the kernel's own loop runs, unchanged.

Per step k (time t = k dt):

1. at a sample j: the true accelerations at t with the actuators' present
   outputs (the right-hand side before the new command), the IMU's sample
   (:func:`heliafc.sim.imu.imu_sample`) or the paper's ideal measurement,
   plus the scenario's noise row; the controller's update, fed back the
   applied inputs chosen by ``feedback``; the limits (75); the command stored
   in the ring of past commands;
2. the first RK4 stage at t; metrics and recording with the actuator
   outputs at t (the inputs the plant gets); the anti-alias filter's step;
3. the other RK4 stages, each with the delayed command of its own time.

Parts 2 and 3 are each compiled once, without reference counting, and shared by
every controller's loop (docs/architecture.md, "Compile time"): :func:`record_devices`
(the first stage, metrics, recording) and :func:`step_devices` (the filter's step and
:func:`extended_step`). :mod:`heliafc.sim.devices_advance` drives them around a
controller outside the kernel (a controller written in Python, a learning
agent), with part 1 as :func:`heliafc.sim.devices_advance.sample_measure`: the
same statements in the same order, which :func:`run_devices` writes out
(inlined there it made a devices run about 6 % slower, measured);
``tests/test_devices_advance.py`` holds the two loops equal bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from heliafc._jit import jit, jit_inline, jit_unmanaged
from heliafc.control.controllers.dispatch import controller_update
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.model.air import stage_wind
from heliafc.model.layout import N_STATE
from heliafc.model.rigid_body import euler_from_rot
from heliafc.sim.actuators import delayed_command, devices_rhs
from heliafc.sim.advance import (
    check_state,
    finish_metrics,
    init_metrics,
    normalize_quat,
    record_step,
    saturate_inputs,
)
from heliafc.sim.devices_layout import (
    D_FEEDBACK,
    D_IMU,
    D_IMU_DELAY,
    D_LPF_A,
    D_NBUF,
    FEEDBACK_MODELLED,
    N_EXT,
    X_FLAP,
    X_SERVO,
)
from heliafc.sim.imu import antialias_step, imu_sample, raw_specific_force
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

__all__ = [
    "extended_step",
    "initial_extended",
    "record_devices",
    "run_devices",
    "step_devices",
]


@jit
def initial_extended(x0: np.ndarray, u0: np.ndarray, X: np.ndarray) -> None:
    """The extended state at t = 0 into ``X``: the plant at ``x0``, servos and discs at rest
    on the initial inputs ``u0``."""
    X[0:N_STATE] = x0
    for i in range(4):
        X[X_SERVO + i] = u0[i]
    X[X_FLAP], X[X_FLAP + 1] = u0[0], u0[1]


@jit_inline
def extended_step(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dev: np.ndarray,
    buf: np.ndarray,
    u0: np.ndarray,
    last: int,
    dt: float,
    t: float,
    X: np.ndarray,
    dist: np.ndarray,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    ud: np.ndarray,
    ua: np.ndarray,
    air: Any,
    wind: np.ndarray,
    k: int,
) -> int:
    """One RK4 step of the extended state from ``t`` = ``k`` dt, its first stage already in
    ``ks[0]``; each later stage reads the delayed command and the wind (carrier ``air``,
    table ``wind``, :mod:`heliafc.model.air`) of its own time. The new state's exit code."""
    for s in range(1, 4):
        c = 1.0 if s == 3 else 0.5
        for i in range(N_EXT):
            Xs[i] = X[i] + c * dt * ks[s - 1, i]
        delayed_command(dev, buf, u0, last, t + c * dt, True, ud)
        wx, wy, wz = stage_wind(air, wind, k, c)
        ts = t + c * dt
        devices_rhs(
            ts, Xs, ud, dev, P, plant_kind, rotor_kind, dist, wp, R, ks[s], acc, ua, air, wx, wy, wz
        )
    for i in range(N_EXT):
        X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
    normalize_quat(X)
    return check_state(X, R)


@jit_unmanaged
def record_devices(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dev: np.ndarray,
    buf: np.ndarray,
    u0: np.ndarray,
    last: int,
    k: int,
    t: float,
    X: np.ndarray,
    dist: np.ndarray,
    wp: np.ndarray,
    R: np.ndarray,
    ks: np.ndarray,
    acc: np.ndarray,
    ud: np.ndarray,
    ua: np.ndarray,
    air: Any,
    wx: float,
    wy: float,
    wz: float,
    acc_meas: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    record_every: int,
    out: np.ndarray,
    metrics: np.ndarray,
    n_rec: int,
    ref: np.ndarray,
) -> int:
    """Step ``k``'s first RK4 stage into ``ks[0]`` with the command acting from ``t``; metrics
    and recording with the actuator outputs ``ua`` at ``t`` (the inputs the plant gets)."""
    delayed_command(dev, buf, u0, last, t, False, ud)
    devices_rhs(
        t, X, ud, dev, P, plant_kind, rotor_kind, dist, wp, R, ks[0], acc, ua, air, wx, wy, wz
    )
    return record_step(
        k, t, X, ua, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, R, ref
    )


@jit_unmanaged
def step_devices(
    P: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    dev: np.ndarray,
    buf: np.ndarray,
    u0: np.ndarray,
    last: int,
    dt: float,
    k: int,
    t: float,
    X: np.ndarray,
    dist: np.ndarray,
    ks: np.ndarray,
    Xs: np.ndarray,
    wp: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    ud: np.ndarray,
    ua: np.ndarray,
    air: Any,
    wind: np.ndarray,
    nrow: np.ndarray,
    f: np.ndarray,
    y: np.ndarray,
    filtered: bool,
) -> int:
    """After :func:`record_devices`: with ``filtered`` (an IMU with an anti-alias filter)
    the filter's step on the specific force at ``t``; then :func:`extended_step`. The new
    state's exit code."""
    if filtered:
        raw_specific_force(dev, P, t, X, R, acc, nrow, f)
        antialias_step(dev, f, y)
    return extended_step(
        P, plant_kind, rotor_kind, dev, buf, u0, last, dt, t, X, dist, ks, Xs, wp, R, acc, ud, ua,
        air, wind, k,
    )  # fmt: skip


@jit
def run_devices(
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
    dev: np.ndarray,
    dev_noise: np.ndarray,
) -> tuple[int, float, int]:
    """Simulate one sampled closed-loop run with devices; as ``run_kernel`` returns."""
    saturate = opts[O_SATURATE] != 0
    n_steps, sps = opts[O_STEPS], opts[O_SPS]
    plant_kind, rotor_kind, record_every = opts[O_PLANT], opts[O_ROTOR], opts[O_RECORD]
    X = np.zeros(N_EXT)
    initial_extended(x0, u0, X)
    x = X[0:N_STATE]
    xc = xc0.copy()
    ks = np.zeros((4, N_EXT))
    Xs = np.zeros(N_EXT)
    wp = np.zeros(9)
    R = np.zeros((3, 3))
    B = np.zeros((4, 4))
    work45 = np.zeros((4, 5))
    work = np.zeros(WORK_SIZE)
    u_cmd = np.zeros(4)
    u = u0.copy()  # the saturated command
    ud = np.zeros(4)  # the delayed command
    ua = np.zeros(4)  # the actuator outputs
    u_fb = np.zeros(4)  # the applied inputs fed back to the controller
    buf = np.zeros((int(dev[D_NBUF]), 4))
    last = -1
    ring = np.zeros((int(dev[D_IMU_DELAY]) + 2, 6))
    imu = dev[D_IMU] != 0.0
    lpf = dev[D_LPF_A] > 0.0
    filtered = imu and lpf
    f = np.zeros(3)  # the accelerometer's sensed specific force
    y = np.zeros(3)  # the anti-alias filter's state
    ref = np.zeros(18)
    acc = np.zeros(6)
    acc_meas = np.zeros(6)
    init_metrics(metrics)
    h = sps * dt
    n_rec = 0
    status = ST_OK
    t = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        j = k // sps
        nrow = dev_noise[j % dev_noise.shape[0]]
        wx, wy, wz = stage_wind(air, wind, k, 0.0)
        if k % sps == 0 and k < n_steps:
            # devices_advance.sample_measure written out (see the module docstring)
            delayed_command(dev, buf, u0, last, t, True, ud)
            devices_rhs(
                t,
                X,
                ud,
                dev,
                P,
                plant_kind,
                rotor_kind,
                dist,
                wp,
                R,
                ks[0],
                acc,
                ua,
                air,
                wx,
                wy,
                wz,
            )
            if imu:
                if k == 0 or not lpf:
                    raw_specific_force(dev, P, t, X, R, acc, nrow, f)
                if k == 0 and lpf:
                    for i in range(3):
                        y[i] = f[i]  # the filter starts in its steady state
                imu_sample(dev, P, j, X, R, acc, y if lpf else f, nrow, ring, acc_meas)
            else:
                for i in range(6):
                    acc_meas[i] = acc[i]
            nz = noise[j % noise.shape[0]]
            for i in range(6):
                acc_meas[i] += nz[i]
            if dev[D_FEEDBACK] == FEEDBACK_MODELLED:
                for i in range(4):
                    u_fb[i] = ua[i]
            else:
                for i in range(4):
                    u_fb[i] = u[i]
            phi, theta, psi = euler_from_rot(R)
            reference_at(ref0, ref_sines, t, ref)
            if not controller_update(
                ctrl,
                t,
                h,
                x,
                R,
                phi,
                theta,
                psi,
                acc_meas,
                ref,
                Pc,
                xc,
                u_fb,
                u_cmd,
                work,
                B,
                work45,
            ):
                status = ST_SINGULAR
                break
            saturate_inputs(P, saturate, u_cmd, u)
            last = j
            row = j % buf.shape[0]
            for i in range(4):
                buf[row, i] = u[i]
        n_rec = record_devices(
            P, plant_kind, rotor_kind, dev, buf, u0, last, k, t, X, dist, wp, R, ks, acc, ud, ua,
            air, wx, wy, wz, acc_meas, ref0, ref_sines, record_every, out, metrics, n_rec, ref,
        )  # fmt: skip
        if k == n_steps:
            break
        status = step_devices(
            P, plant_kind, rotor_kind, dev, buf, u0, last, dt, k, t, X, dist, ks, Xs, wp, R, acc,
            ud, ua, air, wind, nrow, f, y, filtered,
        )  # fmt: skip
        if status != ST_OK:
            t = (k + 1) * dt
            break
    finish_metrics(metrics)
    return status, t, n_rec
