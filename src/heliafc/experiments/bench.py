"""Speed benchmarks of the compiled closed loop, side by side with the alternatives.

``heliafc bench`` (and ``benchmarks/run.py``) measures, warm and in one process
so that the ratios hold on a noisy machine:

- the full closed loop (truth model ``bemt``, ``afc_hinf``, RK4 at 1 ms, 1 kHz
  controller, the 100 s sine-force paper scenario, exp3) on one core:
  simulated seconds per wall second and RK4 steps per second;
- a 100 s run of each controller (``trim``, ``hinf``, ``afc_hinf``) and one
  simulated second of the ``trim`` placeholder;
- a batch of 64 such runs, sequentially and in a 2-process pool;
- the first-call compile time in a fresh process with an empty
  ``NUMBA_CACHE_DIR``, and a second fresh process reusing that cache;
- the *same* continuous-time closed loop (same plant equations, same
  controller, no noise, the Eq. (71) sine force switched on at t = 0) written
  as (1) python-control ``NonlinearIOSystem`` s joined with ``interconnect``
  and simulated with ``input_output_response``, (2) ``scipy.integrate.solve_ivp``
  with a Python right-hand side, (3) this project's kernel run as plain Python
  (``NUMBA_DISABLE_JIT=1``, in a subprocess). Each alternative prints its
  final-state difference from a tight reference (DOP853, rtol = atol = 1e-12)
  next to that of heliafc's RK4 at 1 ms;
- (stage ``sampled``) the *sampled* closed loop, heliafc's default and the
  paper's setting (controller at 1 kHz, zero-order hold, exact ZOH prefilter
  update; no noise, sine force from t = 0), done with ``solve_ivp`` restarted
  at every sample (:func:`sampled_solve_ivp_response`; RK45 at the continuous
  equal-accuracy tolerance and at the loosest tolerance matching heliafc's
  error on this loop), with python-control, one ``input_output_response`` of
  the plant per sample (:func:`sampled_python_control_response`; python-control
  cannot interconnect a continuous plant with a discrete-time controller), and
  with heliafc's ``simulate``; compiled and plain-Python building blocks; errors
  against ``solve_ivp`` DOP853 rtol = atol = 1e-12 restarted at every sample.

"Equal accuracy": for each ``solve_ivp`` method the loosest tolerance
(rtol = atol, half decades from 1e-3) whose final-state error over the accuracy
horizon is at most that of heliafc's continuous-mode RK4 at 1 ms; python-control
is run with the same method and tolerance (its own error is printed too).

The alternatives call the project's compiled (numba) building blocks
(:func:`~heliafc.model.plant.plant_rhs`, :func:`~heliafc.control.law.control_output`,
:func:`~heliafc.control.estimate.estimate_disturbance`) from Python, which
favours them: with their plain-Python versions they would be slower still.

Nothing here asserts a timing.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import functools
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.control.estimate import estimate_disturbance
from heliafc.model.inverse_aero import inverse_aero
from heliafc.control.law import CTRL_AFC, control_output
from heliafc.model.disturbance import DisturbanceSpec, pack_disturbances
from heliafc.model.layout import N_STATE, P_G, P_LIM_HI, P_LIM_LO, P_M, pack_params
from heliafc.model.plant import DESIGN, FULL, plant_rhs
from heliafc.model.rigid_body import euler_from_rot, euler_to_quat, quat_to_rot
from heliafc.model.trim import hover_trim, rotor_code
from heliafc.params import Helicopter, load_helicopter
from heliafc.sim.config import CONTROLLERS, SimConfig
from heliafc.sim.simulate import controller_arrays, simulate

__all__ = [
    "STAGES",
    "ClosedLoop",
    "SampledLoop",
    "add_bench_arguments",
    "comparison_config",
    "headline_config",
    "main_bench",
    "markdown_report",
    "python_control_plant",
    "python_control_response",
    "python_control_system",
    "run_benchmarks",
    "sampled_config",
    "sampled_python_control_response",
    "sampled_solve_ivp_response",
    "solve_ivp_response",
]

STAGES = ("headline", "controllers", "batch", "compile", "alternatives", "plain", "sampled")

#: Eq. (71): 10 sin(0.2 t) N on each inertial axis, from t = 20 s (exp3).
PAPER_SINE = DisturbanceSpec("force_sine", 20.0, (10.0, 10.0, 10.0), omega=0.2)
#: The same sine switched on at t = 0 (continuous there), for the short comparison runs.
SINE_FROM_ZERO = dataclasses.replace(PAPER_SINE, start=0.0)
REFERENCE_TOL = 1e-12
TOLERANCES = tuple(float(f"{10.0 ** (-k / 2):.0e}") for k in range(6, 24))  # 1e-3, 3e-4, ...
PROBE_ENV = "NUMBA_DISABLE_JIT"


# ---------------------------------------------------------------------------
# Configurations


def headline_config(
    duration: float = 100.0, controller: str = "afc_hinf", seed: int = 0
) -> SimConfig:
    """The paper scenario exp3 (sine force, Eq. 71): bemt truth model, 1 ms, 1 kHz.

    Parameters
    ----------
    duration : float
        Simulated time, s.
    controller : str
        One of :data:`heliafc.sim.config.CONTROLLERS`.
    seed : int
        Noise seed.

    Returns
    -------
    SimConfig
        Metrics only (``record_every=0``), with the paper's acceleration noise.
    """
    return SimConfig(
        controller=controller,
        plant="full",
        rotor="bemt",
        duration=duration,
        dt=1e-3,
        control_rate=1000.0,
        disturbances=(PAPER_SINE,),
        seed=seed,
        record_every=0,
    )


def comparison_config(duration: float, controller: str = "afc_hinf") -> SimConfig:
    """The continuous closed loop compared with the alternatives.

    Continuous controller (evaluated at every RK4 stage), no noise, the Eq. (71)
    sine force from t = 0, RK4 at 1 ms, the final row recorded.

    Parameters
    ----------
    duration : float
        Simulated time, s (a whole number of milliseconds).
    controller : str
        One of :data:`heliafc.sim.config.CONTROLLERS`.

    Returns
    -------
    SimConfig
    """
    n = round(duration / 1e-3)
    return SimConfig(
        controller=controller,
        plant="full",
        rotor="bemt",
        duration=duration,
        dt=1e-3,
        control_rate=None,
        disturbances=(SINE_FROM_ZERO,),
        accel_noise_variance=0.0,
        record_every=n,
    )


# ---------------------------------------------------------------------------
# The continuous closed loop, for solve_ivp and python-control


class ClosedLoop:
    """The continuous-mode closed loop of the kernel, as Python callables.

    State X = [plant (13), T_M, T_M', z_pos, z_yaw], the same layout, initial
    state and equations as ``simulate`` in continuous mode (without noise).

    Parameters
    ----------
    helicopter : Helicopter
        Parameters.
    config : SimConfig
        Controller, plant, rotor, initial condition, reference, disturbances,
        saturation, gains (``dt``, ``control_rate`` and noise are ignored).
    """

    def __init__(self, helicopter: Helicopter, config: SimConfig) -> None:
        if config.controller not in CONTROLLERS:
            raise ValueError(f"unknown controller {config.controller!r}")
        self.P = pack_params(helicopter)
        self.plant_kind = DESIGN if config.plant == "design" else FULL
        self.rotor_kind = rotor_code(config.rotor)
        self.ctrl_kind = CONTROLLERS.index(config.controller)
        self.saturate = bool(config.saturate)
        self.dist = pack_disturbances(config.disturbances)
        ca = controller_arrays(config.controller, config.gains, None)
        self.K1, self.K2 = ca.K1, ca.K2
        self.Azp, self.Bzp, self.Czp = ca.pos[0], ca.pos[1], ca.pos[2]
        self.Azy, self.Bzy, self.Czy = ca.yaw[0], ca.yaw[1], ca.yaw[2]
        self.nzp, self.nzy = self.Azp.shape[0], self.Azy.shape[0]
        mg = self.P[P_M] * self.P[P_G]
        u0 = np.zeros(4)
        inverse_aero(self.P, mg, 0.0, 0.0, 0.0, u0)
        if config.controller == "trim":
            self.u_trim = np.array(hover_trim(helicopter, config.plant, config.rotor).inputs)
        else:
            self.u_trim = u0
        self.ref = np.zeros(18)
        self.ref[0:3] = config.reference_position
        self.ref[3] = config.reference_yaw
        self.n = N_STATE + 2 + self.nzp + self.nzy
        self.X0 = np.zeros(self.n)
        self.X0[0:3] = config.initial_position
        euler_to_quat(0.0, 0.0, config.initial_yaw, self.X0[6:10])
        self.X0[N_STATE] = mg
        # Scratch space, reused across calls (one ClosedLoop per thread).
        self._R = np.zeros((3, 3))
        self._w26 = np.zeros(26)
        self._wp = np.zeros(26)
        self._w4 = np.zeros(4)
        self._B44 = np.zeros((4, 4))
        self._W45 = np.zeros((4, 5))
        self._ucmd = np.zeros(4)
        self._acc = np.zeros(6)
        self._delta = np.zeros(7)
        self._xdot = np.zeros(N_STATE)
        self.n_rhs = 0

    # -- pieces shared by both formulations --------------------------------
    def law(self, x: np.ndarray, TM: float, TMd: float, vt: np.ndarray) -> tuple[np.ndarray, float]:
        """Applied inputs (saturated per Eq. 75 when configured) and T_M'' of Eq. (19), (31).

        Parameters
        ----------
        x : ndarray (13,)
            Plant state.
        TM, TMd : float
            Dynamic-extension states T_M, T_M'.
        vt : ndarray (4,)
            AFC inputs [v~1 (3), v~2].

        Returns
        -------
        u : ndarray (4,)
        TMdd : float
        """
        R = self._R
        quat_to_rot(x[6:10], R)
        phi, theta, psi = euler_from_rot(R)
        ok, TMdd = control_output(
            self.P, self.ctrl_kind, x, R, phi, theta, psi, TM, TMd, vt[0:3], float(vt[3]),
            self.ref, self.K1, self.K2, self.u_trim, self._w26, self._B44, self._W45, self._ucmd,
        )  # fmt: skip
        if not ok:
            raise FloatingPointError("feedback linearization singular")
        u = self._ucmd.copy()
        if self.saturate:
            np.clip(u, self.P[P_LIM_LO : P_LIM_LO + 4], self.P[P_LIM_HI : P_LIM_HI + 4], out=u)
        return u, float(TMdd)

    def plant(self, t: float, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Plant derivative (13,) and accelerations [p'', w'] (6,), Eq. (1)-(10)."""
        xdot = np.empty(N_STATE)
        acc = np.empty(6)
        plant_rhs(t, x, u, self.P, self.plant_kind, self.rotor_kind, self.dist, self._wp,
                  self._R, xdot, acc)  # fmt: skip
        return xdot, acc

    def afc_output(self, z: np.ndarray) -> np.ndarray:
        """AFC inputs v~ = [Cz_pos z_pos, Cz_yaw z_yaw] (4,)."""
        vt = np.zeros(4)
        if self.ctrl_kind == CTRL_AFC:
            vt[0:3] = self.Czp @ z[: self.nzp]
            vt[3] = (self.Czy @ z[self.nzp :])[0]
        return vt

    def disturbance(self, x: np.ndarray, acc: np.ndarray, u: np.ndarray, TM: float) -> np.ndarray:
        """Delta (7,) estimated from the accelerations at inputs ``u``, Eq. (62)."""
        R = self._R
        quat_to_rot(x[6:10], R)
        phi, theta, _ = euler_from_rot(R)
        d = self._delta
        estimate_disturbance(self.P, acc, R, phi, theta, x[10:13], TM, u, self._w4, d)
        return d

    def afc_derivative(
        self, x: np.ndarray, acc: np.ndarray, u: np.ndarray, TM: float, z: np.ndarray
    ) -> np.ndarray:
        """z' = Az z + Bz Delta, with Delta estimated from the accelerations, Eq. (62)."""
        dz = np.zeros(self.nzp + self.nzy)
        if self.ctrl_kind != CTRL_AFC:
            return dz
        d = self.disturbance(x, acc, u, TM)
        dz[: self.nzp] = self.Azp @ z[: self.nzp] + self.Bzp @ d[0:6]
        dz[self.nzp :] = self.Azy @ z[self.nzp :] + self.Bzy @ d[6:7]
        return dz

    # -- (2) one right-hand side for solve_ivp -----------------------------
    def rhs(self, t: float, X: np.ndarray) -> np.ndarray:
        """dX/dt of the whole closed loop (what ``_closed_loop_rhs`` computes).

        Parameters
        ----------
        t : float
            Time, s.
        X : ndarray (n,)
            Closed-loop state.

        Returns
        -------
        ndarray (n,)
        """
        self.n_rhs += 1
        X = np.ascontiguousarray(X, dtype=float)
        x = X[0:N_STATE]
        z = X[N_STATE + 2 :]
        u, TMdd = self.law(x, X[N_STATE], X[N_STATE + 1], self.afc_output(z))
        xdot, acc = self.plant(t, x, u)
        dX = np.empty(self.n)
        dX[0:N_STATE] = xdot
        dX[N_STATE] = X[N_STATE + 1]
        dX[N_STATE + 1] = TMdd
        dX[N_STATE + 2 :] = self.afc_derivative(x, acc, u, X[N_STATE], z)
        return dX


def solve_ivp_response(
    loop: ClosedLoop,
    duration: float,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float | None = None,
    t_eval: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Integrate the closed loop with ``scipy.integrate.solve_ivp``.

    Parameters
    ----------
    loop : ClosedLoop
    duration : float
        Simulated time, s.
    method : str
        ``solve_ivp`` method (``RK45``, ``DOP853``, ...).
    rtol, atol : float
        Tolerances (``atol`` defaults to ``rtol``).

    t_eval : ndarray, optional
        Output times (default: the end only).

    Returns
    -------
    t : ndarray (N,)
    X : ndarray (n, N)
        States at ``t``.
    nfev : int
        Right-hand-side evaluations.
    """
    from scipy.integrate import solve_ivp

    if t_eval is None:
        t_eval = np.array([duration])
    sol = solve_ivp(loop.rhs, (0.0, duration), loop.X0, method=method, rtol=rtol,
                    atol=rtol if atol is None else atol, t_eval=t_eval)  # fmt: skip
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol.t, sol.y, int(sol.nfev)


# -- (1) python-control -------------------------------------------------------


def python_control_system(loop: ClosedLoop) -> Any:
    """The closed loop as three python-control ``NonlinearIOSystem`` s, interconnected.

    ``plant`` (states: the 13 plant states; inputs: u; outputs: the state and
    the accelerations), ``law`` (states T_M, T_M'; inputs: the state and v~;
    outputs: u and T_M; Eq. 19, 31, 59) and ``afc`` (states z; inputs: state,
    accelerations, u, T_M; outputs v~; Eq. 62, 68), connected by signal name.
    Three systems (as in the paper's block diagram, Fig. 3) rather than two:
    the plant's output (accelerations) has feedthrough from u, and
    python-control resolves such feedthrough by at most n + 1 sweeps over n
    systems.

    Parameters
    ----------
    loop : ClosedLoop

    Returns
    -------
    control.InterconnectedSystem
        States ordered [plant, law, afc], the same layout as ``loop.X0``.
    """
    import control as ct

    xs = [f"x{i}" for i in range(N_STATE)]
    accs = [f"acc{i}" for i in range(6)]
    us = [f"u{i}" for i in range(4)]
    vts = [f"vt{i}" for i in range(4)]
    nx = N_STATE

    def plant_upd(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        loop.n_rhs += 1
        return loop.plant(t, x, u)[0]

    def plant_out(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        return np.concatenate([x, loop.plant(t, x, u)[1]])

    def law_upd(t: float, s: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        _, TMdd = loop.law(np.ascontiguousarray(y[:nx]), s[0], s[1], y[nx:])
        return np.array([s[1], TMdd])

    def law_out(t: float, s: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        u, _ = loop.law(np.ascontiguousarray(y[:nx]), s[0], s[1], y[nx:])
        return np.append(u, s[0])

    def afc_upd(t: float, z: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        x = np.ascontiguousarray(y[:nx])
        acc = np.ascontiguousarray(y[nx : nx + 6])
        u = np.ascontiguousarray(y[nx + 6 : nx + 10])
        return loop.afc_derivative(x, acc, u, float(y[nx + 10]), z)

    def afc_out(t: float, z: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        return loop.afc_output(z)

    nz = loop.nzp + loop.nzy
    plant = ct.nlsys(plant_upd, plant_out, name="plant", states=nx, inputs=us,
                     outputs=xs + accs)  # fmt: skip
    law = ct.nlsys(law_upd, law_out, name="law", states=2, inputs=xs + vts, outputs=us + ["TM"])
    afc = ct.nlsys(afc_upd, afc_out, name="afc", states=nz, inputs=xs + accs + us + ["TM"],
                   outputs=vts)  # fmt: skip
    return ct.interconnect([plant, law, afc], inplist=[], outlist=xs, name="closed_loop")


def python_control_response(
    loop: ClosedLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
    timepts: np.ndarray | None = None,
    system: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Simulate :func:`python_control_system` with ``input_output_response``.

    Parameters
    ----------
    loop : ClosedLoop
    duration : float
        Simulated time, s.
    method : str
        ``solve_ivp_method`` (python-control's default is RK45).
    rtol, atol : float
        Tolerances passed to ``solve_ivp`` (``atol`` defaults to ``rtol``).
    timepts : ndarray, optional
        Output times (default: the start and the end).
    system : control.InterconnectedSystem, optional
        A system from :func:`python_control_system` (built when omitted).

    Returns
    -------
    t : ndarray (N,)
    X : ndarray (n, N)
        States at ``t``.
    """
    import control as ct

    sys_ = python_control_system(loop) if system is None else system
    if timepts is None:
        timepts = np.array([0.0, duration])
    resp = ct.input_output_response(
        sys_, timepts, 0.0, loop.X0, solve_ivp_method=method,
        solve_ivp_kwargs={"rtol": rtol, "atol": rtol if atol is None else atol},
    )  # fmt: skip
    return np.asarray(resp.time), np.asarray(resp.states)


# ---------------------------------------------------------------------------
# The sampled closed loop (1 kHz, zero-order hold), for solve_ivp and python-control


def sampled_config(
    duration: float, controller: str = "afc_hinf", dt: float = 1e-3, control_rate: float = 1000.0
) -> SimConfig:
    """The sampled closed loop compared with the alternatives (heliafc's default mode).

    Controller sampled at ``control_rate`` with zero-order hold, no noise, the
    Eq. (71) sine force from t = 0, RK4 at ``dt``, the final row recorded.

    Parameters
    ----------
    duration : float
        Simulated time, s (a whole number of samples).
    controller : str
        One of :data:`heliafc.sim.config.CONTROLLERS`.
    dt : float
        RK4 step, s (divides the sample period).
    control_rate : float
        Controller rate, Hz.

    Returns
    -------
    SimConfig
    """
    return dataclasses.replace(
        comparison_config(duration, controller),
        dt=dt,
        control_rate=control_rate,
        record_every=round(duration / dt),
    )


class SampledLoop(ClosedLoop):
    """The sampled-mode closed loop of the kernel, as Python callables.

    At each sample t_k = k h the controller measures the accelerations (plant
    right-hand side at the inputs held since the last sample), updates the AFC
    prefilter with the exact zero-order-hold (Phi, Gamma) of
    :func:`~heliafc.sim.simulate.controller_arrays`, updates T_M, T_M' with
    T_M'' held over the sample, and sets new inputs held until t_{k+1}; in
    between, only the plant is integrated (what ``simulate`` computes with
    ``control_rate`` set, without noise).

    Parameters
    ----------
    helicopter : Helicopter
        Parameters.
    config : SimConfig
        As for :class:`ClosedLoop`; ``control_rate`` gives the sample period
        (``dt`` and noise are ignored).
    """

    def __init__(self, helicopter: Helicopter, config: SimConfig) -> None:
        if config.control_rate is None:
            raise ValueError("SampledLoop needs a control_rate")
        super().__init__(helicopter, config)
        self.h = 1.0 / config.control_rate
        ca = controller_arrays(config.controller, config.gains, self.h)
        self.Phip, self.Gamp = ca.pos[3], ca.pos[4]
        self.Phiy, self.Gamy = ca.yaw[3], ca.yaw[4]
        self.x0 = self.X0[:N_STATE].copy()
        self.c0 = self.X0[N_STATE:].copy()  # controller state [T_M, T_M', z_pos, z_yaw]
        self.u0 = self.u_trim.copy()  # inputs held before the first sample

    def plant_derivative(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Plant derivative (13,) at held inputs ``u`` (a ``solve_ivp`` right-hand side)."""
        self.n_rhs += 1
        return self.plant(t, np.ascontiguousarray(x, dtype=float), u)[0]

    def sample(
        self,
        t: float,
        x: np.ndarray,
        u_held: np.ndarray,
        c: np.ndarray,
        acc: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The controller at one sample: new held inputs and controller state.

        Parameters
        ----------
        t : float
            Sample time, s.
        x : ndarray (13,)
            Plant state.
        u_held : ndarray (4,)
            Inputs held over the last sample period.
        c : ndarray
            Controller state [T_M, T_M', z_pos, z_yaw].
        acc : ndarray (6,), optional
            Measured accelerations [p'', w'] (default: the plant's at ``u_held``).

        Returns
        -------
        u : ndarray (4,)
            Inputs to hold until the next sample.
        c_next : ndarray
            Controller state at the next sample.
        """
        x = np.ascontiguousarray(x, dtype=float)
        if acc is None:
            acc = self.plant(t, x, u_held)[1]
        TM, TMd = float(c[0]), float(c[1])
        z = c[2:]
        vt = self.afc_output(z)  # v~ from the prefilter state before its update
        c_next = np.array(c, dtype=float)
        if self.ctrl_kind == CTRL_AFC:
            d = self.disturbance(x, np.ascontiguousarray(acc, dtype=float), u_held, TM)
            c_next[2 : 2 + self.nzp] = self.Phip @ z[: self.nzp] + self.Gamp @ d[0:6]
            c_next[2 + self.nzp :] = self.Phiy @ z[self.nzp :] + self.Gamy @ d[6:7]
        u, TMdd = self.law(x, TM, TMd, vt)
        h = self.h
        c_next[0] = TM + TMd * h + 0.5 * TMdd * h * h
        c_next[1] = TMd + TMdd * h
        return u, c_next

    def n_samples(self, duration: float) -> int:
        """Number of sample periods in ``duration`` (must be whole)."""
        n = round(duration / self.h)
        if abs(n * self.h - duration) > 1e-9 * max(duration, self.h):
            raise ValueError(f"duration {duration} is not a whole number of samples {self.h}")
        return n


def sampled_solve_ivp_response(
    loop: SampledLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The sampled closed loop with ``solve_ivp`` restarted at every sample.

    Parameters
    ----------
    loop : SampledLoop
    duration : float
        Simulated time, s (a whole number of samples).
    method : str
        ``solve_ivp`` method.
    rtol, atol : float
        Tolerances (``atol`` defaults to ``rtol``).

    Returns
    -------
    t : ndarray (N + 1,)
        Sample times.
    X : ndarray (13, N + 1)
        Plant states at the samples.
    nfev : int
        Right-hand-side evaluations (all intervals).
    """
    from scipy.integrate import solve_ivp

    n = loop.n_samples(duration)
    h = loop.h
    tol_a = rtol if atol is None else atol
    X = np.empty((N_STATE, n + 1))
    X[:, 0] = x = loop.x0.copy()
    u, c = loop.u0.copy(), loop.c0.copy()
    nfev = 0
    for k in range(n):
        t = k * h
        u, c = loop.sample(t, x, u, c)
        sol = solve_ivp(loop.plant_derivative, (t, (k + 1) * h), x, method=method, rtol=rtol,
                        atol=tol_a, args=(u,))  # fmt: skip
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
        nfev += int(sol.nfev)
        X[:, k + 1] = x = sol.y[:, -1]
    return np.arange(n + 1) * h, X, nfev


def python_control_plant(loop: ClosedLoop) -> Any:
    """The plant alone as a python-control ``NonlinearIOSystem``.

    States: the 13 plant states; inputs: u; outputs: the state and the
    accelerations [p'', w'] (what the sampled controller measures).

    Parameters
    ----------
    loop : ClosedLoop

    Returns
    -------
    control.NonlinearIOSystem
    """
    import control as ct

    def plant_upd(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        loop.n_rhs += 1
        return loop.plant(t, np.ascontiguousarray(x), np.ascontiguousarray(u))[0]

    def plant_out(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        return np.concatenate([x, loop.plant(t, np.ascontiguousarray(x),
                                             np.ascontiguousarray(u))[1]])  # fmt: skip

    return ct.nlsys(plant_upd, plant_out, name="plant", states=N_STATE,
                    inputs=[f"u{i}" for i in range(4)],
                    outputs=[f"x{i}" for i in range(N_STATE)] + [f"acc{i}" for i in range(6)])  # fmt: skip


def sampled_python_control_response(
    loop: SampledLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
    plant: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The sampled closed loop with python-control, one ``input_output_response`` per sample.

    python-control 0.10 cannot ``interconnect`` a continuous-time plant with a
    discrete-time (``dt = h``) controller ("Systems have incompatible
    timebases"), so this does what a user has to: at each sample read the
    accelerations from the plant system's output function
    (``plant.output``), run the controller (:meth:`SampledLoop.sample`), and
    simulate the plant over the sample period with the inputs held.

    Parameters
    ----------
    loop : SampledLoop
    duration : float
        Simulated time, s (a whole number of samples).
    method : str
        ``solve_ivp_method`` (python-control's default is RK45).
    rtol, atol : float
        Tolerances passed to ``solve_ivp`` (``atol`` defaults to ``rtol``).
    plant : control.NonlinearIOSystem, optional
        A system from :func:`python_control_plant` (built when omitted).

    Returns
    -------
    t : ndarray (N + 1,)
        Sample times.
    X : ndarray (13, N + 1)
        Plant states at the samples.
    """
    import control as ct

    sys_ = python_control_plant(loop) if plant is None else plant
    n = loop.n_samples(duration)
    h = loop.h
    kwargs = {"rtol": rtol, "atol": rtol if atol is None else atol}
    X = np.empty((N_STATE, n + 1))
    X[:, 0] = x = loop.x0.copy()
    u, c = loop.u0.copy(), loop.c0.copy()
    for k in range(n):
        t = k * h
        acc = np.asarray(sys_.output(t, x, u))[N_STATE:]
        u, c = loop.sample(t, x, u, c, acc)
        resp = ct.input_output_response(sys_, np.array([t, (k + 1) * h]), np.column_stack([u, u]),
                                        x, solve_ivp_method=method, solve_ivp_kwargs=kwargs)  # fmt: skip
        X[:, k + 1] = x = np.asarray(resp.states)[:, -1]
    return np.arange(n + 1) * h, X


# ---------------------------------------------------------------------------
# Measurements


def _timed(fn: Callable[[], Any], repeat: int) -> tuple[list[float], Any]:
    walls, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return walls, out


def _stats(walls: Sequence[float]) -> dict[str, float]:
    return {"best_s": min(walls), "median_s": statistics.median(walls), "repeats": len(walls)}


def _state_error(a: np.ndarray, b: np.ndarray) -> float:
    """Max abs difference over the 13 plant states (m, m/s, quaternion, rad/s)."""
    return float(np.max(np.abs(np.asarray(a)[:N_STATE] - np.asarray(b)[:N_STATE])))


def _heliafc_final(helicopter: Helicopter, config: SimConfig) -> np.ndarray:
    r = simulate(helicopter, config)
    if r.status.value != "ok":
        raise RuntimeError(f"heliafc run diverged: {r.exit}")
    return np.asarray(r.state[-1])


def _measure_headline(h: Helicopter, duration: float, repeat: int) -> dict[str, Any]:
    cfg = headline_config(duration)
    simulate(h, dataclasses.replace(cfg, duration=0.01))  # warm (compile or load the cache)
    walls, res = _timed(lambda: simulate(h, cfg), repeat)
    best = min(walls)
    n_steps = round(duration / cfg.dt)
    return {
        "scenario": "exp3 (Eq. 71 sine force), afc_hinf, bemt, dt 1 ms, 1 kHz, noise on",
        "duration_s": duration,
        **_stats(walls),
        "wall_per_100_sim_s": best * 100.0 / duration,
        "sim_s_per_wall_s": duration / best,
        "steps_per_s": n_steps / best,
        "status": res.status.value,
        "E_position_m": res.metrics["E_position_m"],
    }


def _measure_controllers(h: Helicopter, duration: float, repeat: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for c in CONTROLLERS:
        cfg = headline_config(duration, controller=c)
        simulate(h, dataclasses.replace(cfg, duration=0.01))
        walls, res = _timed(functools.partial(simulate, h, cfg), repeat)
        out[c] = {"duration_s": duration, **_stats(walls), "status": res.status.value,
                  "wall_per_100_sim_s": min(walls) * 100.0 / duration}  # fmt: skip
    cfg1 = headline_config(1.0, controller="trim")
    walls, _ = _timed(lambda: simulate(h, cfg1), max(repeat, 5))
    out["trim_1_sim_s"] = _stats(walls)
    return out


def _batch_runs(seeds: Sequence[int], duration: float) -> list[tuple[int, str, float]]:
    """Worker: run the headline scenario once per seed; (seed, status, wall)."""
    h = load_helicopter("paper")
    out = []
    for s in seeds:
        t0 = time.perf_counter()
        r = simulate(h, headline_config(duration, seed=int(s)))
        out.append((int(s), r.status.value, time.perf_counter() - t0))
    return out


def _warm_worker() -> None:
    _batch_runs([0], 0.01)


def _measure_batch(n_runs: int, duration: float, workers: int) -> dict[str, Any]:
    import multiprocessing as mp

    seeds = list(range(n_runs))
    _warm_worker()
    t0 = time.perf_counter()
    seq = _batch_runs(seeds, duration)
    wall_seq = time.perf_counter() - t0
    ctx = mp.get_context("spawn")
    t_pool0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_warm_worker) as ex:
        list(ex.map(_warm_worker_task, range(workers)))  # start and warm every worker
        t_start = time.perf_counter() - t_pool0
        chunks = [seeds[i::workers] for i in range(workers)]
        t0 = time.perf_counter()
        par = [r for chunk in ex.map(_batch_runs, chunks, [duration] * workers) for r in chunk]
        wall_par = time.perf_counter() - t0
    sim_total = n_runs * duration
    return {
        "runs": n_runs,
        "duration_s": duration,
        "sequential": {
            "wall_s": wall_seq,
            "sim_s_per_wall_s": sim_total / wall_seq,
            "diverged": sum(r[1] != "ok" for r in seq),
        },  # fmt: skip
        "pool": {
            "workers": workers,
            "wall_s": wall_par,
            "pool_start_s": t_start,
            "sim_s_per_wall_s": sim_total / wall_par,
            "diverged": sum(r[1] != "ok" for r in par),
        },  # fmt: skip
        "speedup": wall_seq / wall_par,
    }


def _warm_worker_task(_: int) -> int:
    time.sleep(0.2)  # keep one worker busy so that the next task starts another
    return os.getpid()


_COMPILE_PROBE = """
import json, time
t0 = time.perf_counter()
from heliafc.params import load_helicopter
from heliafc.sim.config import SimConfig
from heliafc.sim.simulate import simulate
from heliafc.model.disturbance import DisturbanceSpec
t1 = time.perf_counter()
h = load_helicopter("paper")
cfg = SimConfig(duration=0.1, record_every=0,
                disturbances=(DisturbanceSpec("force_sine", 20.0, (10.0, 10.0, 10.0), omega=0.2),))
simulate(h, cfg)
t2 = time.perf_counter()
simulate(h, cfg)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "second_call_s": t3 - t2}))
"""


def _run_probe(code: str, env_extra: dict[str, str], timeout: float = 600.0) -> dict[str, Any]:
    env = dict(os.environ, **env_extra)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)  # fmt: skip
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"probe failed ({proc.returncode}): {proc.stderr.strip()[-2000:]}")
    data: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    data["process_wall_s"] = wall
    return data


def _measure_compile() -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="heliafc-numba-") as cache:
        env = {"NUMBA_CACHE_DIR": cache, PROBE_ENV: "0"}
        cold = _run_probe(_COMPILE_PROBE, env)
        warm = _run_probe(_COMPILE_PROBE, env)
    for d in (cold, warm):
        d["compile_or_load_s"] = d["first_call_s"] - d["second_call_s"]
    return {"clean_cache": cold, "cached": warm}


def _plain_probe(spec: str) -> None:
    """Subprocess entry point (run with ``NUMBA_DISABLE_JIT=1``): print timings as JSON.

    ``spec`` is JSON: ``{"kernel_s": float, "alt_s": float, "alts": [[way, method, rtol]]}``.
    """
    opts = json.loads(spec)
    h = load_helicopter("paper")
    out: dict[str, Any] = {"jit_disabled": os.environ.get(PROBE_ENV) == "1"}
    dur = float(opts["kernel_s"])
    for name, cfg in (("sampled", headline_config(dur)), ("continuous", comparison_config(dur))):
        t0 = time.perf_counter()
        r = simulate(h, dataclasses.replace(cfg, record_every=round(dur / cfg.dt)))
        out[name] = {"wall_s": time.perf_counter() - t0, "final": r.state[-1].tolist()}
    T = float(opts["alt_s"])
    for way, method, tol in opts["alts"]:
        loop = ClosedLoop(h, comparison_config(T))
        t0 = time.perf_counter()
        if way == "solve_ivp":
            X = solve_ivp_response(loop, T, method, tol)[1]
        else:
            X = python_control_response(loop, T, method, tol)[1]
        out[f"{way}/{method}"] = {"wall_s": time.perf_counter() - t0, "rtol": tol,
                                  "final": X[:, -1].tolist()}  # fmt: skip
    print(json.dumps(out))


def _measure_plain(h: Helicopter, duration: float, alt_s: float, chosen: dict[str, float],
                   hel_sampled_per_s: float, hel_cont_per_s: float) -> dict[str, Any]:  # fmt: skip
    alts = [[w, m, chosen.get(m, 1e-9)] for w in ("solve_ivp", "python_control")
            for m in ("RK45", "DOP853")]  # fmt: skip
    spec = json.dumps({"kernel_s": duration, "alt_s": alt_s, "alts": alts})
    code = f"from heliafc.experiments.bench import _plain_probe; _plain_probe({spec!r})"
    data = _run_probe(code, {PROBE_ENV: "1"})
    out: dict[str, Any] = {"duration_s": duration, "alt_duration_s": alt_s,
                           "jit_disabled": data["jit_disabled"]}  # fmt: skip
    for name, cfg, hel in (
        ("sampled", headline_config(duration), hel_sampled_per_s),
        ("continuous", comparison_config(duration), hel_cont_per_s),
    ):
        compiled = _heliafc_final(
            h, dataclasses.replace(cfg, record_every=round(duration / cfg.dt))
        )
        per_s = data[name]["wall_s"] / duration
        out[name] = {
            "wall_s": data[name]["wall_s"],
            "wall_per_sim_s": per_s,
            "ratio_vs_heliafc": per_s / hel,
            "final_state_diff_vs_compiled": _state_error(np.array(data[name]["final"]), compiled),
        }
    ref_loop = ClosedLoop(h, comparison_config(alt_s))
    ref = solve_ivp_response(ref_loop, alt_s, "DOP853", REFERENCE_TOL)[1][:, -1]
    out["heliafc_error"] = _state_error(_heliafc_final(h, comparison_config(alt_s)), ref)
    for way, method, tol in alts:
        d = data[f"{way}/{method}"]
        per_s = d["wall_s"] / alt_s
        out[f"{way}/{method}"] = {"rtol": tol, "wall_s": d["wall_s"], "wall_per_sim_s": per_s,
                                  "error": _state_error(np.array(d["final"]), ref),
                                  "ratio_vs_heliafc": per_s / hel_cont_per_s}  # fmt: skip
    return out


def _sweep(
    run: Callable[[float], tuple[np.ndarray, int]],
    horizon: float,
    ref: np.ndarray,
    target: float,
    progress: Callable[[str], None],
    label: str,
) -> list[dict[str, Any]]:
    """Tolerances from :data:`TOLERANCES`, loosest first, until the error is <= ``target``.

    ``run(tol)`` returns (final state, rhs evaluations) at ``horizon``.
    """
    sweep = []
    for tol in TOLERANCES:
        progress(f"{label} rtol {tol:.0e}")
        t0 = time.perf_counter()
        final, nfev = run(tol)
        wall = time.perf_counter() - t0
        err = _state_error(final, ref)
        sweep.append({"rtol": tol, "error": err, "nfev": nfev, "wall_s": wall,
                      "wall_per_sim_s": wall / horizon})  # fmt: skip
        if err <= target:
            break
    return sweep


def _continuous_sweep(loop: ClosedLoop, horizon: float, method: str, ref: np.ndarray,
                      target: float, progress: Callable[[str], None]) -> list[dict[str, Any]]:  # fmt: skip
    """The equal-accuracy sweep of ``solve_ivp`` on the continuous closed loop."""

    def run(tol: float) -> tuple[np.ndarray, int]:
        _, X, nfev = solve_ivp_response(loop, horizon, method, tol)
        return X[:, -1], nfev

    return _sweep(run, horizon, ref, target, progress, f"solve_ivp {method}")


def _measure_alternatives(h: Helicopter, acc_horizon: float, pc_horizon: float,
                          heliafc_cont_per_s: float, progress: Callable[[str], None]) -> dict[str, Any]:  # fmt: skip
    cfg = comparison_config(acc_horizon)
    loop = ClosedLoop(h, cfg)
    progress("reference (DOP853, rtol 1e-12)")
    _, Xref, nref = solve_ivp_response(loop, acc_horizon, "DOP853", REFERENCE_TOL)
    ref = Xref[:, -1]
    hel_final = _heliafc_final(h, cfg)
    e_hel = _state_error(hel_final, ref)
    out: dict[str, Any] = {
        "horizon_s": acc_horizon,
        "closed_loop": "afc_hinf, bemt truth model, continuous controller, no noise, "
        "Eq. (71) sine force from t = 0",
        "error_metric": "max abs final-state difference over the 13 plant states vs "
        "solve_ivp DOP853 rtol = atol = 1e-12",
        "reference_nfev": nref,
        "heliafc": {
            "method": "RK4, dt 1 ms (continuous mode)",
            "error": e_hel,
            "wall_per_sim_s": heliafc_cont_per_s,
        },  # fmt: skip
        "solve_ivp": {},
    }
    chosen: dict[str, float] = {}
    for method in ("RK45", "DOP853"):
        sweep = _continuous_sweep(loop, acc_horizon, method, ref, e_hel, progress)
        match = sweep[-1]
        if match["error"] <= e_hel:
            chosen[method] = match["rtol"]
        out["solve_ivp"][method] = {
            "sweep": sweep,
            "equal_accuracy": {**match, "meets": match["error"] <= e_hel,
                               "ratio_vs_heliafc": match["wall_per_sim_s"] / heliafc_cont_per_s},
        }  # fmt: skip
    pc: dict[str, Any] = {"horizon_s": pc_horizon, "connection": "plant + law + afc, interconnect"}
    sys_ = python_control_system(loop)
    pc_ref = solve_ivp_response(loop, pc_horizon, "DOP853", REFERENCE_TOL)[1][:, -1]
    hel_pc = _heliafc_final(h, comparison_config(pc_horizon))
    pc["heliafc_error"] = _state_error(hel_pc, pc_ref)
    for method in ("RK45", "DOP853"):
        tol = chosen.get(method, TOLERANCES[-1])
        progress(f"python-control {method} rtol {tol:.0e}")
        loop.n_rhs = 0
        t0 = time.perf_counter()
        _, X = python_control_response(loop, pc_horizon, method, tol, system=sys_)
        wall = time.perf_counter() - t0
        pc[method] = {
            "rtol": tol,
            "error": _state_error(X[:, -1], pc_ref),
            "plant_updates": loop.n_rhs,
            "wall_s": wall,
            "wall_per_sim_s": wall / pc_horizon,
            "ratio_vs_heliafc": wall / pc_horizon / heliafc_cont_per_s,
        }
    out["python_control"] = pc
    out["chosen"] = chosen
    return out


def _sampled_plain_probe(spec: str) -> None:
    """Subprocess entry point (run with ``NUMBA_DISABLE_JIT=1``) for the sampled stage.

    ``spec`` is JSON: ``{"T": float, "rows": [[way, method, rtol]]}``; prints the
    wall times and final states as JSON.
    """
    opts = json.loads(spec)
    h = load_helicopter("paper")
    T = float(opts["T"])
    out: dict[str, Any] = {"jit_disabled": os.environ.get(PROBE_ENV) == "1"}
    warm = 0.002  # two samples of each way first: imports and first-call costs are not timed
    simulate(h, sampled_config(warm))
    sampled_solve_ivp_response(SampledLoop(h, sampled_config(warm)), warm)
    sampled_python_control_response(SampledLoop(h, sampled_config(warm)), warm)
    t0 = time.perf_counter()
    r = simulate(h, sampled_config(T))
    out["heliafc"] = {"wall_s": time.perf_counter() - t0, "final": r.state[-1].tolist()}
    for i, (way, method, tol) in enumerate(opts["rows"]):
        loop = SampledLoop(h, sampled_config(T))
        t0 = time.perf_counter()
        if way == "solve_ivp":
            X = sampled_solve_ivp_response(loop, T, method, tol)[1]
        else:
            X = sampled_python_control_response(loop, T, method, tol)[1]
        out[str(i)] = {"wall_s": time.perf_counter() - t0, "final": X[:, -1].tolist()}
    print(json.dumps(out))


def _measure_sampled(
    h: Helicopter,
    plan: _Plan,
    chosen: dict[str, float],
    progress: Callable[[str], None],
) -> dict[str, Any]:
    """The sampled (1 kHz, ZOH) closed loop: heliafc's default mode against the alternatives."""
    H, Hpc, Hp = plan.samp_s, plan.samp_pc_s, plan.samp_plain_s
    loop = SampledLoop(h, sampled_config(H))
    n = loop.n_samples(H)
    idx = {H: n, Hpc: loop.n_samples(Hpc), Hp: loop.n_samples(Hp)}

    progress("heliafc sampled, timing")
    cfg_t = sampled_config(plan.cont_s)
    simulate(h, sampled_config(0.01))
    walls, _ = _timed(lambda: simulate(h, cfg_t), plan.repeat)
    hel_per_s = min(walls) / plan.cont_s

    progress("reference (DOP853, rtol 1e-12, restarted every sample)")
    _, Xref, nref = sampled_solve_ivp_response(loop, H, "DOP853", REFERENCE_TOL)
    fine = simulate(h, dataclasses.replace(sampled_config(H, dt=1e-4), record_every=10))
    hel = simulate(h, dataclasses.replace(sampled_config(H), record_every=1))
    cont = simulate(h, dataclasses.replace(comparison_config(H), record_every=n))
    for r in (fine, hel, cont):
        if r.status.value != "ok":
            raise RuntimeError(f"heliafc run diverged: {r.exit}")
    Xh = np.asarray(hel.state)

    def ref_at(T: float) -> np.ndarray:
        return np.asarray(Xref[:, idx[T]])

    def e_hel(T: float) -> float:
        return _state_error(Xh[idx[T]], ref_at(T))

    out: dict[str, Any] = {
        "closed_loop": "afc_hinf, bemt truth model, controller sampled at 1 kHz with "
        "zero-order hold, RK4 at 1 ms, no noise, Eq. (71) sine force from t = 0",
        "error_metric": "max abs final-state difference over the 13 plant states vs "
        "solve_ivp DOP853 rtol = atol = 1e-12 restarted at every sample",
        "sample_period_s": loop.h,
        "horizon_s": H,
        "python_control_horizon_s": Hpc,
        "plain_horizon_s": Hp,
        "reference": {
            "nfev": nref,
            "heliafc_dt_1e-4_max_diff": float(np.max(np.abs(np.asarray(fine.state) - Xref.T))),
        },
        "sampled_vs_continuous_loop_final_diff": _state_error(Xh[n], cont.state[-1]),
        "heliafc": {
            "method": "RK4, dt 1 ms, controller at 1 kHz (ZOH)",
            "timing_duration_s": plan.cont_s,
            **_stats(walls),
            "wall_per_sim_s": hel_per_s,
            "error": e_hel(H),
        },  # fmt: skip
    }

    if "RK45" in chosen:
        tol_cont, source = chosen["RK45"], "alternatives stage"
    else:
        progress("continuous reference for the RK45 equal-accuracy tolerance")
        cloop = ClosedLoop(h, comparison_config(plan.acc_horizon))
        cref = solve_ivp_response(cloop, plan.acc_horizon, "DOP853", REFERENCE_TOL)[1][:, -1]
        e_cont = _state_error(_heliafc_final(h, comparison_config(plan.acc_horizon)), cref)
        csweep = _continuous_sweep(cloop, plan.acc_horizon, "RK45", cref, e_cont, progress)
        tol_cont = csweep[-1]["rtol"]
        source = f"continuous RK45 sweep over {_f(plan.acc_horizon)} s rerun in this stage"
    out["continuous_rtol"] = {"rtol": tol_cont, "source": source}

    def run(tol: float) -> tuple[np.ndarray, int]:
        _, X, nfev = sampled_solve_ivp_response(loop, H, "RK45", tol)
        return X[:, -1], nfev

    sweep = _sweep(run, H, ref_at(H), e_hel(H), progress, "sampled solve_ivp RK45")
    out["sweep"] = sweep
    tol_samp = sweep[-1]["rtol"]
    out["sampled_rtol"] = {"rtol": tol_samp, "meets": sweep[-1]["error"] <= e_hel(H),
                           "loosest_tried": tol_samp == TOLERANCES[0]}  # fmt: skip
    settings = [(tol_cont, "continuous equal accuracy"), (tol_samp, "sampled equal accuracy")]

    rows: list[dict[str, Any]] = [{
        "way": "heliafc", "blocks": "compiled", "setting": out["heliafc"]["method"],
        "horizon_s": H, "error": e_hel(H), "heliafc_error": e_hel(H),
        "wall_per_sim_s": hel_per_s, "ratio_vs_heliafc": 1.0,
    }]  # fmt: skip

    def add(way: str, blocks: str, tol: float, basis: str, T: float, final: np.ndarray,
            wall: float, nfev: int | None) -> None:  # fmt: skip
        rows.append({"way": way, "blocks": blocks, "method": "RK45", "rtol": tol,
                     "setting": f"RK45, rtol = atol = {tol:.0e} ({basis})", "horizon_s": T,
                     "error": _state_error(final, ref_at(T)), "heliafc_error": e_hel(T),
                     "nfev": nfev, "wall_s": wall, "wall_per_sim_s": wall / T,
                     "ratio_vs_heliafc": wall / T / hel_per_s})  # fmt: skip

    for tol, basis in settings:
        progress(f"sampled solve_ivp RK45 rtol {tol:.0e}")
        t0 = time.perf_counter()
        _, X, nfev = sampled_solve_ivp_response(loop, H, "RK45", tol)
        add("solve_ivp", "compiled", tol, basis, H, X[:, -1], time.perf_counter() - t0, nfev)
    plant = python_control_plant(loop)
    sampled_python_control_response(loop, 2 * loop.h, plant=plant)  # warm (first-call costs)
    for tol, basis in settings:
        progress(f"sampled python-control RK45 rtol {tol:.0e}")
        loop.n_rhs = 0
        t0 = time.perf_counter()
        _, X = sampled_python_control_response(loop, Hpc, "RK45", tol, plant=plant)
        add("python_control", "compiled", tol, basis, Hpc, X[:, -1], time.perf_counter() - t0,
            loop.n_rhs)  # fmt: skip

    progress("sampled, plain-Python blocks (subprocess)")
    plain_rows = [[w, "RK45", tol] for w in ("solve_ivp", "python_control") for tol, _ in settings]
    spec = json.dumps({"T": Hp, "rows": plain_rows})
    code = f"from heliafc.experiments.bench import _sampled_plain_probe; _sampled_plain_probe({spec!r})"
    data = _run_probe(code, {PROBE_ENV: "1"})
    out["plain_jit_disabled"] = data["jit_disabled"]
    d = data["heliafc"]
    rows.append({"way": "heliafc", "blocks": "plain", "setting": out["heliafc"]["method"],
                 "horizon_s": Hp, "error": _state_error(np.array(d["final"]), ref_at(Hp)),
                 "heliafc_error": e_hel(Hp), "wall_s": d["wall_s"],
                 "wall_per_sim_s": d["wall_s"] / Hp,
                 "ratio_vs_heliafc": d["wall_s"] / Hp / hel_per_s,
                 "final_state_diff_vs_compiled": _state_error(np.array(d["final"]), Xh[idx[Hp]])})  # fmt: skip
    for i, (way, _, tol) in enumerate(plain_rows):
        d = data[str(i)]
        add(way, "plain", tol, settings[i % 2][1], Hp, np.array(d["final"]), d["wall_s"], None)
    out["rows"] = rows
    return out


def _machine() -> dict[str, Any]:
    import numba
    import scipy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import control

        ct_version = control.__version__
    except ImportError:  # pragma: no cover
        ct_version = "not installed"
    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": ct_version,
    }


@dataclasses.dataclass(frozen=True)
class _Plan:
    headline_s: float
    repeat: int
    batch_runs: int
    batch_s: float
    workers: int
    acc_horizon: float
    pc_horizon: float
    plain_s: float
    plain_alt_s: float
    cont_s: float
    samp_s: float = 2.0
    samp_pc_s: float = 1.0
    samp_plain_s: float = 0.5


def _plan(quick: bool, workers: int) -> _Plan:
    if quick:
        return _Plan(headline_s=10.0, repeat=2, batch_runs=8, batch_s=1.0, workers=workers,
                     acc_horizon=0.2, pc_horizon=0.1, plain_s=0.02, plain_alt_s=0.01, cont_s=10.0,
                     samp_s=0.2, samp_pc_s=0.05, samp_plain_s=0.02)  # fmt: skip
    return _Plan(headline_s=100.0, repeat=5, batch_runs=64, batch_s=100.0, workers=workers,
                 acc_horizon=2.0, pc_horizon=1.0, plain_s=0.5, plain_alt_s=0.5, cont_s=100.0)  # fmt: skip


@contextmanager
def _progress(enabled: bool, total: int) -> Iterator[Callable[[str, bool], None]]:
    if not enabled:
        yield lambda text, advance: None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                  transient=True) as bar:  # fmt: skip
        task = bar.add_task("bench", total=total)

        def update(text: str, advance: bool) -> None:
            bar.update(task, description=text, advance=1 if advance else 0)

        yield update


def run_benchmarks(
    quick: bool = False,
    stages: Sequence[str] = STAGES,
    workers: int = 2,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the benchmarks and return the results as a JSON-ready dict.

    Parameters
    ----------
    quick : bool
        Short horizons and few repeats (a smoke test; the numbers mean little).
    stages : sequence of str
        Subset of :data:`STAGES` to run.
    workers : int
        Processes of the batch pool.
    progress : bool
        Show a rich progress display on stderr.

    Returns
    -------
    dict
        ``machine``, ``date``, ``quick``, and one entry per stage run.
    """
    plan = _plan(quick, workers)
    h = load_helicopter("paper")
    res: dict[str, Any] = {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "quick": quick,
        "machine": _machine(),
        "plan": dataclasses.asdict(plan),
    }
    with _progress(progress, len(stages)) as update:
        simulate(h, headline_config(0.01))  # load or compile before any timing
        cont_cfg = comparison_config(plan.cont_s)
        simulate(h, dataclasses.replace(cont_cfg, duration=0.01, record_every=1))
        walls, _ = _timed(lambda: simulate(h, cont_cfg), plan.repeat)
        cont_per_s = min(walls) / plan.cont_s
        res["heliafc_continuous"] = {"duration_s": plan.cont_s, **_stats(walls),
                                     "wall_per_sim_s": cont_per_s}  # fmt: skip
        sampled_per_s = math.nan
        for stage in stages:
            update(f"{stage}", False)
            if stage == "headline":
                res["headline"] = _measure_headline(h, plan.headline_s, plan.repeat)
                sampled_per_s = res["headline"]["best_s"] / plan.headline_s
            elif stage == "controllers":
                res["controllers"] = _measure_controllers(h, plan.headline_s, plan.repeat)
            elif stage == "batch":
                res["batch"] = _measure_batch(plan.batch_runs, plan.batch_s, plan.workers)
            elif stage == "compile":
                res["compile"] = _measure_compile()
            elif stage == "alternatives":
                res["alternatives"] = _measure_alternatives(
                    h, plan.acc_horizon, plan.pc_horizon, cont_per_s,
                    lambda text: update(f"alternatives: {text}", False),
                )  # fmt: skip
            elif stage == "plain":
                if math.isnan(sampled_per_s):
                    w, _ = _timed(lambda: simulate(h, headline_config(plan.headline_s)), 1)
                    sampled_per_s = w[0] / plan.headline_s
                chosen = res.get("alternatives", {}).get("chosen", {})
                res["plain_python"] = _measure_plain(
                    h, plan.plain_s, plan.plain_alt_s, chosen, sampled_per_s, cont_per_s
                )
            elif stage == "sampled":
                res["sampled"] = _measure_sampled(
                    h, plan, res.get("alternatives", {}).get("chosen", {}),
                    lambda text: update(f"sampled: {text}", False),
                )  # fmt: skip
            else:
                raise ValueError(f"unknown stage {stage!r} (allowed: {', '.join(STAGES)})")
            update(f"{stage} done", True)
    return res


# ---------------------------------------------------------------------------
# Report


def _f(x: float, digits: int = 3) -> str:
    if x == 0 or not math.isfinite(x):
        return str(x)
    if abs(x) >= 1000 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def markdown_report(res: dict[str, Any]) -> str:
    """Markdown tables of a :func:`run_benchmarks` result.

    Parameters
    ----------
    res : dict

    Returns
    -------
    str
    """
    m = res["machine"]
    lines = [
        f"Date: {res['date']}{' (quick mode)' if res['quick'] else ''}  ",
        f"Machine: {m['nproc']} CPUs, {m['cpu']}, {m['platform']}  ",
        f"Python {m['python']}, numba {m['numba']}, numpy {m['numpy']}, scipy {m['scipy']}, "
        f"python-control {m['control']}",
        "",
    ]
    hc = res["heliafc_continuous"]
    if "headline" in res:
        hd = res["headline"]
        lines += [
            f"### Full closed loop, one core ({hd['scenario']})",
            "",
            "| quantity | value |",
            "|---|---|",
            f"| {_f(hd['duration_s'])} s run, best of {hd['repeats']} | {_f(hd['best_s'])} s "
            f"(median {_f(hd['median_s'])} s) |",
            f"| wall time per 100 simulated s | {_f(hd['wall_per_100_sim_s'])} s |",
            f"| simulated s per wall s | {_f(hd['sim_s_per_wall_s'])} |",
            f"| RK4 steps per s | {_f(hd['steps_per_s'])} |",
            f"| continuous controller (every RK4 stage), no noise, per 100 simulated s "
            f"| {_f(hc['wall_per_sim_s'] * 100)} s |",
            "",
        ]
    if "controllers" in res:
        c = res["controllers"]
        lines += ["### Each controller (exp3, bemt, 1 ms, 1 kHz), warm, one core", "",
                  "| controller | best | median | status |", "|---|---|---|---|"]  # fmt: skip
        for name in CONTROLLERS:
            e = c[name]
            lines.append(f"| {name}, {_f(e['duration_s'])} s | {_f(e['best_s'])} s "
                         f"| {_f(e['median_s'])} s | {e['status']} |")  # fmt: skip
        t1 = c["trim_1_sim_s"]
        lines += [f"| trim, 1 s | {_f(t1['best_s'])} s | {_f(t1['median_s'])} s | |", ""]
    if "batch" in res:
        b = res["batch"]
        lines += [
            f"### Batch of {b['runs']} runs of {_f(b['duration_s'])} s (seeds 0..{b['runs'] - 1})",
            "",
            "| mode | wall | simulated s per wall s | diverged |",
            "|---|---|---|---|",
            f"| sequential, one process | {_f(b['sequential']['wall_s'])} s "
            f"| {_f(b['sequential']['sim_s_per_wall_s'])} | {b['sequential']['diverged']} |",
            f"| process pool, {b['pool']['workers']} workers (warm; start "
            f"{_f(b['pool']['pool_start_s'])} s not counted) | {_f(b['pool']['wall_s'])} s "
            f"| {_f(b['pool']['sim_s_per_wall_s'])} | {b['pool']['diverged']} |",
            f"| speedup | {_f(b['speedup'])}x | | |",
            "",
        ]
    if "compile" in res:
        cc, cw = res["compile"]["clean_cache"], res["compile"]["cached"]
        lines += [
            "### Compilation (fresh process, 0.1 s run)",
            "",
            "| | import | first call | of which compile/load | whole process |",
            "|---|---|---|---|---|",
            f"| empty NUMBA_CACHE_DIR | {_f(cc['import_s'])} s | {_f(cc['first_call_s'])} s "
            f"| {_f(cc['compile_or_load_s'])} s | {_f(cc['process_wall_s'])} s |",
            f"| same cache, second process | {_f(cw['import_s'])} s | {_f(cw['first_call_s'])} s "
            f"| {_f(cw['compile_or_load_s'])} s | {_f(cw['process_wall_s'])} s |",
            "",
        ]
    if "alternatives" in res:
        a = res["alternatives"]
        hel = a["heliafc"]
        lines += [
            f"### Same closed loop, other ways ({a['closed_loop']})",
            "",
            f"Error: {a['error_metric']}, at t = {_f(a['horizon_s'])} s "
            f"(python-control: t = {_f(a['python_control']['horizon_s'])} s). "
            "Ratio: wall time per simulated second / heliafc's (continuous mode, same loop).",
            "",
            "| way | setting | final-state error | wall per simulated s | ratio |",
            "|---|---|---|---|---|",
            f"| heliafc (compiled) | {hel['method']} | {_f(hel['error'])} "
            f"| {_f(hel['wall_per_sim_s'])} s | 1 |",
        ]
        for method, e in a["solve_ivp"].items():
            q = e["equal_accuracy"]
            lines.append(
                f"| solve_ivp, Python rhs | {method}, rtol = atol = {q['rtol']:.0e}"
                f"{'' if q['meets'] else ' (tightest tried; error above heliafc)'} "
                f"| {_f(q['error'])} | {_f(q['wall_per_sim_s'])} s | {_f(q['ratio_vs_heliafc'])} |"
            )
        pc = a["python_control"]
        for method in ("RK45", "DOP853"):
            e = pc[method]
            lines.append(
                f"| python-control interconnect + input_output_response | {method}, "
                f"rtol = atol = {e['rtol']:.0e} | {_f(e['error'])} (heliafc "
                f"{_f(pc['heliafc_error'])}) | {_f(e['wall_per_sim_s'])} s "
                f"| {_f(e['ratio_vs_heliafc'])} |"
            )
        if "plain_python" in res:
            p = res["plain_python"]["continuous"]
            lines.append(
                f"| heliafc as plain Python (NUMBA_DISABLE_JIT=1) | RK4, dt 1 ms, "
                f"{_f(res['plain_python']['duration_s'])} s run | = compiled "
                f"(diff {_f(p['final_state_diff_vs_compiled'])}) | {_f(p['wall_per_sim_s'])} s "
                f"| {_f(p['ratio_vs_heliafc'])} |"
            )
        if "plain_python" in res:
            pp = res["plain_python"]
            for key, label in (
                ("solve_ivp", "solve_ivp, plain-Python rhs"),
                ("python_control", "python-control, plain-Python blocks"),
            ):
                for method in ("RK45", "DOP853"):
                    e = pp[f"{key}/{method}"]
                    lines.append(
                        f"| {label} ({_f(pp['alt_duration_s'])} s run) | {method}, rtol = atol = "
                        f"{e['rtol']:.0e} | {_f(e['error'])} (heliafc {_f(pp['heliafc_error'])}) "
                        f"| {_f(e['wall_per_sim_s'])} s | {_f(e['ratio_vs_heliafc'])} |"
                    )
        lines.append("")
        lines += ["Tolerance sweeps (solve_ivp, loosest first, stopped at equal accuracy):", "",
                  "| method | rtol | error | rhs evaluations | wall per simulated s |",
                  "|---|---|---|---|---|"]  # fmt: skip
        for method, e in a["solve_ivp"].items():
            for s in e["sweep"]:
                lines.append(f"| {method} | {s['rtol']:.0e} | {_f(s['error'])} | {s['nfev']} "
                             f"| {_f(s['wall_per_sim_s'])} s |")  # fmt: skip
        lines.append("")
    if "plain_python" in res:
        p = res["plain_python"]
        s = p["sampled"]
        lines += [
            f"### Plain Python (NUMBA_DISABLE_JIT=1, {_f(p['duration_s'])} s run, extrapolated)",
            "",
            "| loop | wall per simulated s | ratio vs compiled | final state vs compiled |",
            "|---|---|---|---|",
            f"| exp3, 1 kHz sampled, noise | {_f(s['wall_per_sim_s'])} s "
            f"| {_f(s['ratio_vs_heliafc'])} | {_f(s['final_state_diff_vs_compiled'])} |",
            f"| continuous, no noise | {_f(p['continuous']['wall_per_sim_s'])} s "
            f"| {_f(p['continuous']['ratio_vs_heliafc'])} "
            f"| {_f(p['continuous']['final_state_diff_vs_compiled'])} |",
            "",
        ]
    if "sampled" in res:
        lines += _sampled_report(res["sampled"])
    return "\n".join(lines)


def _sampled_report(sm: dict[str, Any]) -> list[str]:
    labels = {
        ("heliafc", "compiled"): "heliafc `simulate` (compiled), default sampled mode",
        ("heliafc", "plain"): "heliafc `simulate` as plain Python (NUMBA_DISABLE_JIT=1)",
        ("solve_ivp", "compiled"): "solve_ivp restarted every sample, Python rhs",
        ("solve_ivp", "plain"): "solve_ivp restarted every sample, plain-Python rhs",
        ("python_control", "compiled"): "python-control `input_output_response` per sample",
        ("python_control", "plain"): "python-control per sample, plain-Python blocks",
    }
    ref = sm["reference"]
    lines = [
        f"### Sampled closed loop (heliafc's default), other ways ({sm['closed_loop']})",
        "",
        f"Error: {sm['error_metric']} (heliafc with dt = 0.1 ms and the same 1 kHz controller "
        f"agrees with that reference to {_f(ref['heliafc_dt_1e-4_max_diff'])} over "
        f"{_f(sm['horizon_s'])} s), at the end of each row's run. Ratio: wall time per "
        "simulated second / heliafc's (compiled, sampled mode, same loop, "
        f"{_f(sm['heliafc']['timing_duration_s'])} s run). RK45 tolerances: "
        f"{sm['continuous_rtol']['rtol']:.0e} is the continuous-loop equal-accuracy choice "
        f"({sm['continuous_rtol']['source']}); {sm['sampled_rtol']['rtol']:.0e} is the loosest "
        "tolerance whose error on this sampled loop is at most heliafc's"
        + (" (the loosest tried)" if sm["sampled_rtol"]["loosest_tried"] else "")
        + ("" if sm["sampled_rtol"]["meets"] else " (none met it; tightest tried)")
        + f". Final state of this loop minus the continuous loop's at {_f(sm['horizon_s'])} s: "
        f"{_f(sm['sampled_vs_continuous_loop_final_diff'])}.",
        "",
        "| way | setting | run | final-state error | wall per simulated s | ratio |",
        "|---|---|---|---|---|---|",
    ]
    for r in sm["rows"]:
        err = _f(r["error"])
        if r["way"] != "heliafc" or r["blocks"] != "compiled":
            err += f" (heliafc {_f(r['heliafc_error'])})"
        if "final_state_diff_vs_compiled" in r:
            err += f"; vs compiled {_f(r['final_state_diff_vs_compiled'])}"
        lines.append(
            f"| {labels[(r['way'], r['blocks'])]} | {r['setting']} | {_f(r['horizon_s'])} s "
            f"| {err} | {_f(r['wall_per_sim_s'])} s | {_f(r['ratio_vs_heliafc'])} |"
        )
    lines += [
        "",
        "Tolerance sweep (solve_ivp RK45 restarted every sample, loosest first, stopped at "
        "equal accuracy):",
        "",
        "| rtol | error | rhs evaluations | wall per simulated s |",
        "|---|---|---|---|",
    ]
    for e in sm["sweep"]:
        lines.append(
            f"| {e['rtol']:.0e} | {_f(e['error'])} | {e['nfev']} | {_f(e['wall_per_sim_s'])} s |"
        )
    lines.append("")
    return lines


# ---------------------------------------------------------------------------
# Command line


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``heliafc bench``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    """
    parser.add_argument("--quick", action="store_true",
                        help="short horizons and few repeats (smoke test)")  # fmt: skip
    parser.add_argument("--out", metavar="FILE.json", help="write the results as JSON")
    parser.add_argument("--markdown", action="store_true", help="print Markdown tables")
    parser.add_argument(
        "--only",
        action="append",
        choices=STAGES,
        metavar="STAGE",
        help=f"run only this stage (repeatable; {', '.join(STAGES)})",
    )
    parser.add_argument("--skip", action="append", choices=STAGES, metavar="STAGE",
                        help="skip this stage (repeatable)")  # fmt: skip
    parser.add_argument("--workers", type=int, default=2, help="batch pool size (default 2)")
    parser.add_argument("--no-progress", action="store_true", help="no progress display")


def _summary(res: dict[str, Any]) -> str:
    out = []
    if "headline" in res:
        hd = res["headline"]
        out.append(f"100 s exp3 afc_hinf at 1 ms / 1 kHz: {_f(hd['wall_per_100_sim_s'])} s "
                   f"({_f(hd['sim_s_per_wall_s'])} sim s per s, {_f(hd['steps_per_s'])} steps/s)")  # fmt: skip
    if "alternatives" in res:
        a = res["alternatives"]
        for m, e in a["solve_ivp"].items():
            out.append(f"solve_ivp {m} at equal accuracy: "
                       f"{_f(e['equal_accuracy']['ratio_vs_heliafc'])}x slower")  # fmt: skip
        for m in ("RK45", "DOP853"):
            out.append(f"python-control {m}: "
                       f"{_f(a['python_control'][m]['ratio_vs_heliafc'])}x slower")  # fmt: skip
    if "plain_python" in res:
        out.append(
            f"plain Python: {_f(res['plain_python']['sampled']['ratio_vs_heliafc'])}x slower"
        )
    if "sampled" in res:
        for r in res["sampled"]["rows"]:
            if r["way"] == "heliafc" and r["blocks"] == "compiled":
                continue
            out.append(
                f"sampled loop, {r['way']} ({r['blocks']}) {r['setting']}: "
                f"{_f(r['ratio_vs_heliafc'])}x slower, error {_f(r['error'])} "
                f"(heliafc {_f(r['heliafc_error'])})"
            )
    return "\n".join(out)


def main_bench(args: argparse.Namespace) -> int:
    """Run ``heliafc bench``; returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed :func:`add_bench_arguments` options.

    Returns
    -------
    int
        0 on success, 2 on bad arguments.
    """
    only = getattr(args, "only", None) or list(STAGES)
    skip = set(getattr(args, "skip", None) or [])
    stages = [s for s in STAGES if s in only and s not in skip]
    workers = int(getattr(args, "workers", 2))
    if workers < 1:
        print("heliafc bench: error: --workers must be >= 1", file=sys.stderr)
        return 2
    res = run_benchmarks(
        quick=bool(getattr(args, "quick", False)),
        stages=stages,
        workers=workers,
        progress=not getattr(args, "no_progress", False),
    )
    res["argv"] = list(sys.argv)
    out = getattr(args, "out", None)
    if out:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(f"{out}.tmp")
        tmp.write_text(json.dumps(res, indent=2) + "\n")
        tmp.replace(out)
    if getattr(args, "markdown", False):
        print(markdown_report(res))
    else:
        print(_summary(res))
    return 0
