"""``simulate``: build the flat inputs of the compiled loop, run it, wrap the result."""

from __future__ import annotations

import hashlib
import math
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.control.inverse_aero import inverse_aero
from heliafc.model.disturbance import pack_disturbances
from heliafc.model.layout import N_STATE, P_G, P_M, pack_params
from heliafc.model.plant import DESIGN, FULL
from heliafc.model.rigid_body import euler_to_quat
from heliafc.model.trim import hover_trim, rotor_code
from heliafc.params import INPUT_NAMES, Helicopter
from heliafc.sim.config import CONTROLLERS, PLANTS, SimConfig
from heliafc.sim.kernel import (
    M_E_POS,
    M_E_YAW,
    M_FINAL_POS,
    M_FINAL_YAW,
    M_MAX_PITCH,
    M_MAX_ROLL,
    M_UMAX,
    M_UMIN,
    N_METRICS,
    run_kernel,
)
from heliafc.sim.reference import pack_reference
from heliafc.sim.result import ExitReason, Result, Status

__all__ = ["ControllerArrays", "controller_arrays", "simulate", "steps"]

_EMPTY2 = np.zeros((0, 0))


#: Largest run accepted, in RK4 steps (2e4 simulated seconds at 1 ms).
MAX_STEPS = 2 * 10**7
#: Largest recorded time series accepted, in rows (about 1 GB; use ``record_every``).
MAX_RECORDED_ROWS = 5 * 10**6


def steps(config: SimConfig) -> tuple[int, int]:
    """(number of RK4 steps, steps per controller sample); 0 per sample when continuous.

    Raises ValueError when the duration or the control period is not a whole
    number of steps, or the run exceeds :data:`MAX_STEPS` steps or
    :data:`MAX_RECORDED_ROWS` recorded rows.
    """
    if not (math.isfinite(config.dt) and math.isfinite(config.duration)):
        raise ValueError("dt and duration must be finite")
    if not (config.dt > 0.0 and config.duration > 0.0):
        raise ValueError("dt and duration must be > 0")
    ratio = config.duration / config.dt
    if not ratio <= MAX_STEPS:
        raise ValueError(f"duration / dt = {ratio:.3g} steps exceeds the limit of {MAX_STEPS}")
    n = round(ratio)
    if abs(n * config.dt - config.duration) > 1e-9 * config.duration:
        raise ValueError(f"dt = {config.dt} does not divide duration = {config.duration}")
    if config.record_every > 0 and n // config.record_every + 1 > MAX_RECORDED_ROWS:
        raise ValueError(
            f"recording every {config.record_every} step(s) keeps {n // config.record_every + 1} "
            f"rows, more than {MAX_RECORDED_ROWS}; raise record_every (0 keeps none)"
        )
    if config.control_rate is None:
        return n, 0
    if not (math.isfinite(config.control_rate) and config.control_rate > 0.0):
        raise ValueError("control_rate must be finite and > 0")
    per = 1.0 / (config.control_rate * config.dt)
    sps = round(per)
    if sps < 1 or abs(sps - per) > 1e-9 * per:
        raise ValueError(
            f"control period 1/{config.control_rate} s is not a whole number of steps dt = {config.dt}"
        )
    return n, sps


class ControllerArrays:
    """Gains and AFC prefilter matrices of one controller, as kernel arrays."""

    def __init__(self, K1: np.ndarray, K2: np.ndarray, pos: tuple[np.ndarray, ...],
                 yaw: tuple[np.ndarray, ...]) -> None:  # fmt: skip
        self.K1 = np.ascontiguousarray(K1, dtype=float)
        self.K2 = np.ascontiguousarray(np.reshape(K2, (1, 2)), dtype=float)
        self.pos = tuple(np.ascontiguousarray(a, dtype=float) for a in pos)
        self.yaw = tuple(np.ascontiguousarray(a, dtype=float) for a in yaw)


def _gains_stamp(gains: str) -> str:
    """Content hash of a gains file ('' for the named gain sets), so an edited file is read
    again by :func:`controller_arrays`."""
    if gains in ("paper", "synthesized"):
        return ""
    try:
        return hashlib.sha256(Path(gains).read_bytes()).hexdigest()
    except OSError:
        return ""


@lru_cache(maxsize=16)
def controller_arrays(
    controller: str,
    gains: str,
    sample_period: float | None,
    stamp: str = "",
    afc_cutoffs: tuple[float, float, float] = (5.0, 10.0, 10.0),
) -> ControllerArrays:
    """Gains (Eq. 66-67, synthesized, or a gains file) and AFC matrices (Eq. 68 + yaw prefilter).

    ``stamp`` only keys the cache (see :func:`_gains_stamp`). The AFC system is
    z' = Az z + Bz Delta, v~ = Cz z; for a sampled
    controller its exact zero-order-hold discretization (Phi, Gamma) over one
    sample period is used.
    """
    from heliafc.control import afc, hinf
    from heliafc.control import gains as paper_gains

    if gains == "paper":
        K1, K2 = paper_gains.PAPER_K1, paper_gains.PAPER_K2
    elif gains == "synthesized":
        K1 = hinf.synthesize(hinf.position_channel()).K
        K2 = hinf.synthesize(hinf.yaw_channel()).K
    else:  # a gains file written by `heliafc synth --save` or by hand
        user = paper_gains.load_gains(gains)
        K1, K2 = user.K1, user.K2
    systems = []
    c_pos, c_d2, c_yaw = afc_cutoffs
    position_filters = (afc.Prefilter.binomial(3, c_pos),) * 3 + (
        afc.Prefilter.binomial(1, c_d2),
    ) * 3
    yaw_filters = (afc.Prefilter.binomial(1, c_yaw),)
    for sys_ in (
        afc.build_afc(hinf.position_channel(), K1, position_filters),  # Eq. (59), (63), (68)
        afc.build_afc(hinf.yaw_channel(), K2, yaw_filters),
    ):
        if sample_period is None:
            Phi, Gam = _EMPTY2, _EMPTY2
        else:
            Phi, Gam = afc.discretize(sys_, sample_period)
        systems.append((sys_.Az, sys_.Bz, sys_.Cz, Phi, Gam))
    if controller != "afc_hinf":
        systems = [(_EMPTY2, np.zeros((0, 6)), np.zeros((3, 0)), _EMPTY2, np.zeros((0, 6))),
                   (_EMPTY2, np.zeros((0, 1)), np.zeros((1, 0)), _EMPTY2, np.zeros((0, 1)))]  # fmt: skip
    return ControllerArrays(K1, K2, systems[0], systems[1])


def simulate(helicopter: Helicopter, config: SimConfig, design: Helicopter | None = None) -> Result:
    """Simulate one closed-loop run.

    Parameters
    ----------
    helicopter : Helicopter
        Parameters (Table 1, Sec. V, Eq. 75).
    config : SimConfig
        The run: controller, plant, rotor model, step, rate, scenario.
    design : Helicopter, optional
        The parameters the controller believes (its design model, Eq. 12,
        30, 31, 62). Default: the same as ``helicopter``. Give the nominal
        helicopter here and a perturbed one as ``helicopter`` to study
        parameter errors the controller does not know about.

    Returns
    -------
    Result
        Never raises for a run that diverges: ``status`` says so, with the
        reason and the time.
    """
    if config.controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {config.controller!r} (allowed: {CONTROLLERS})")
    if config.plant not in PLANTS:
        raise ValueError(f"unknown plant {config.plant!r} (allowed: {PLANTS})")
    n_steps, sps = steps(config)
    continuous = sps == 0
    P = pack_params(helicopter)
    Pc = P if design is None else pack_params(design)
    plant_kind = DESIGN if config.plant == "design" else FULL
    rotor_kind = rotor_code(config.rotor)
    ctrl_kind = CONTROLLERS.index(config.controller)

    x0 = np.zeros(N_STATE)
    x0[0:3] = config.initial_position
    euler_to_quat(0.0, 0.0, config.initial_yaw, x0[6:10])
    mg = Pc[P_M] * Pc[P_G]  # the controller's thrust state starts at its own hover thrust
    u0 = np.zeros(4)
    inverse_aero(Pc, mg, 0.0, 0.0, 0.0, u0)  # design-model hover inputs
    if config.controller == "trim":
        u_trim = np.array(hover_trim(helicopter, config.plant, config.rotor).inputs)
        u0 = u_trim.copy()
    else:
        u_trim = u0.copy()
    ref0, ref_sines = pack_reference(
        config.reference_position, config.reference_yaw, config.reference_sines
    )

    period = None if continuous else sps * config.dt
    cutoffs = tuple(float(c) for c in config.afc_cutoffs)
    if len(cutoffs) != 3 or not all(c > 0.0 and math.isfinite(c) for c in cutoffs):
        raise ValueError(f"afc_cutoffs must be three finite numbers > 0, got {config.afc_cutoffs}")
    ca = controller_arrays(
        config.controller,
        config.gains,
        period,
        _gains_stamp(config.gains),
        (cutoffs[0], cutoffs[1], cutoffs[2]),
    )
    noise = _measurement_noise(config, n_steps, sps)

    rec = config.record_every
    n_rec = n_steps // rec + 1 if rec > 0 else 0
    out_t = np.zeros(n_rec)
    out_x = np.zeros((n_rec, N_STATE))
    out_u = np.zeros((n_rec, 4))
    out_acc = np.zeros((n_rec, 6))
    out_ref = np.zeros((n_rec, 4))
    metrics = np.zeros(N_METRICS)
    kernel: Any = run_kernel  # numba dispatcher; typed by its Python signature
    status, t_end, n_done = kernel(
        P,
        Pc,
        plant_kind,
        rotor_kind,
        ctrl_kind,
        config.saturate,
        continuous,
        config.dt,
        n_steps,
        max(sps, 1),
        x0,
        mg,
        u0,
        ref0,
        ref_sines,
        pack_disturbances(config.disturbances, config.duration, config.seed),
        noise,
        ca.K1,
        ca.K2,
        u_trim,
        *ca.pos,
        *ca.yaw,
        rec,
        out_t,
        out_x,
        out_u,
        out_acc,
        out_ref,
        metrics,
    )
    exit_reason = ExitReason(status)
    return Result(
        config=config,
        status=Status.OK if exit_reason is ExitReason.COMPLETED else Status.DIVERGED,
        exit=exit_reason,
        t_end=float(t_end),
        t=out_t[:n_done],
        state=out_x[:n_done],
        inputs=out_u[:n_done],
        reference=out_ref[:n_done],
        accel_measured=out_acc[:n_done],
        metrics=_metrics_dict(metrics),
    )


def _measurement_noise(config: SimConfig, n_steps: int, sps: int) -> np.ndarray:
    """Noise of the measured accelerations, one row per measurement (sample or step).

    Gaussian, variance ``accel_noise_variance`` per axis per draw, from
    ``numpy.random.default_rng(seed)``; with ``accel_noise_rate`` the draws are
    made at that rate and held between draws.
    """
    n_meas = n_steps + 1 if sps == 0 else (n_steps + sps - 1) // sps
    if config.accel_noise_variance == 0.0:
        return np.zeros((1, 6))  # the kernel reuses a single row
    std = math.sqrt(config.accel_noise_variance)
    rng = np.random.default_rng(config.seed)
    if config.accel_noise_rate is None:
        return rng.normal(0.0, std, size=(n_meas, 6))
    meas_rate = 1.0 / (config.dt * max(sps, 1))
    if not 0.0 < config.accel_noise_rate <= meas_rate * (1.0 + 1e-9):
        raise ValueError(
            f"accel_noise_rate must be > 0 and at most the measurement rate {meas_rate:g} Hz"
        )
    t_meas = np.arange(n_meas) * (config.dt * max(sps, 1))
    idx = np.floor(t_meas * config.accel_noise_rate + 1e-9).astype(np.int64)
    draws = rng.normal(0.0, std, size=(int(idx[-1]) + 1, 6))
    return np.ascontiguousarray(draws[idx])


def _metrics_dict(m: np.ndarray) -> dict[str, object]:
    return {
        "E_position_m": float(m[M_E_POS]),
        "E_yaw_rad": float(m[M_E_YAW]),
        "final_position_error_m": float(m[M_FINAL_POS]),
        "final_yaw_error_rad": float(m[M_FINAL_YAW]),
        "max_abs_roll_rad": float(m[M_MAX_ROLL]),
        "max_abs_pitch_rad": float(m[M_MAX_PITCH]),
        "inputs_min": {n: float(m[M_UMIN + i]) for i, n in enumerate(INPUT_NAMES)},
        "inputs_max": {n: float(m[M_UMAX + i]) for i, n in enumerate(INPUT_NAMES)},
    }
