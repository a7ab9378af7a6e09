"""The flat inputs of one run: run size, initial state, reference, disturbances, noise.

:class:`RunInputs` is what :func:`heliafc.sim.kernel.run_kernel` takes besides the
controller; it is also the state of a run driven from Python (controllers
written in Python, the gymnasium environment).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from heliafc.control.controllers import ControllerSetup
from heliafc.model.air import air_carrier
from heliafc.model.disturbance import pack_disturbances
from heliafc.model.inverse_aero import inverse_aero
from heliafc.model.layout import N_STATE, P_G, P_M, pack_params
from heliafc.model.plant import DESIGN, FULL
from heliafc.model.rigid_body import euler_to_quat
from heliafc.model.streams import normal_table
from heliafc.model.trim import rotor_code
from heliafc.model.wind import wind_table
from heliafc.params import Helicopter
from heliafc.sim import kernel_layout as L
from heliafc.sim.config import PLANTS, SimConfig
from heliafc.sim.devices import devices_on, pack_devices
from heliafc.sim.reference import pack_reference
from heliafc.sim.trajectory import pack_waypoints, with_waypoints

__all__ = [
    "MAX_RECORDED_ROWS",
    "MAX_STEPS",
    "RunInputs",
    "clear_noise_tables",
    "hover_inputs",
    "steps",
]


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


def hover_inputs(design: Helicopter) -> np.ndarray:
    """Hover inputs of the design model: Eq. (31) at T_M = m g and zero moments, rad."""
    P = pack_params(design)
    u = np.zeros(4)
    inverse_aero(P, P[P_M] * P[P_G], 0.0, 0.0, 0.0, u)
    return u


class RunInputs:
    """The flat arrays of one run, as :func:`heliafc.sim.kernel.run_kernel` takes them.

    Built by :func:`prepare`; also the state of a run driven from Python
    (controllers written in Python, the gymnasium environment).
    """

    def __init__(
        self, helicopter: Helicopter, config: SimConfig, design: Helicopter | None, code: int
    ) -> None:
        if config.plant not in PLANTS:
            raise ValueError(f"unknown plant {config.plant!r} (allowed: {PLANTS})")
        self.config = config
        self.helicopter = helicopter
        self.design = helicopter if design is None else design
        self.n_steps, sps = steps(config)
        self.continuous = sps == 0
        self.steps_per_sample = max(sps, 1)
        self.P = pack_params(helicopter)
        self.Pc = self.P if design is None else pack_params(design)
        self.opts = np.zeros(L.N_OPTS, dtype=np.int64)
        self.opts[L.O_PLANT] = DESIGN if config.plant == "design" else FULL
        self.opts[L.O_ROTOR] = rotor_code(config.rotor)
        self.opts[L.O_CTRL] = code
        self.opts[L.O_SATURATE] = int(config.saturate)
        self.opts[L.O_CONTINUOUS] = int(self.continuous)
        self.opts[L.O_STEPS] = self.n_steps
        self.opts[L.O_SPS] = self.steps_per_sample
        self.opts[L.O_RECORD] = config.record_every
        self.x0 = np.zeros(N_STATE)
        self.x0[0:3] = config.initial_position
        euler_to_quat(0.0, 0.0, config.initial_yaw, self.x0[6:10])
        self.ref0, self.ref_sines = pack_reference(
            config.reference_position, config.reference_yaw, config.reference_sines
        )
        self.ref0 = with_waypoints(
            self.ref0,
            pack_waypoints(config.waypoints, config.reference_position, config.reference_yaw),
        )
        self.dist = pack_disturbances(config.disturbances, config.duration, config.seed)
        self.wind = wind_table(config.wind, self.n_steps, config.dt, config.seed)
        self.air = air_carrier(config.aerodynamics, self.wind)
        self.noise = _measurement_noise(config, self.n_steps, sps)
        self.devices = devices_on(config)
        if self.devices and self.continuous:
            raise ValueError(
                "servos, first-order flapping and the IMU need a control_rate (sampled mode)"
            )
        n_samples = (self.n_steps + self.steps_per_sample - 1) // self.steps_per_sample
        self.dev, self.dev_noise = pack_devices(
            helicopter, config, self.steps_per_sample * config.dt, n_samples
        )
        rec = config.record_every
        self.out = np.zeros((self.n_steps // rec + 1 if rec > 0 else 0, L.N_COLS))
        self.metrics = np.zeros(L.N_METRICS)

    def recorded_wind(self, n_rows: int) -> np.ndarray:
        """The wind (NED, m/s) at the first ``n_rows`` recorded steps; zeros in still air."""
        rec = self.config.record_every
        if self.wind.shape[0] == 0 or rec <= 0:
            return np.zeros((n_rows, 3))
        return np.ascontiguousarray(self.wind[::rec][:n_rows])

    def setup(self) -> ControllerSetup:
        """What a controller is built from."""
        period = None if self.continuous else self.steps_per_sample * self.config.dt
        return ControllerSetup(
            self.helicopter, self.design, self.config, hover_inputs(self.design), period
        )


def _measurement_noise(config: SimConfig, n_steps: int, sps: int) -> np.ndarray:
    """Noise of the measured accelerations, one row per measurement (sample or step).

    Gaussian, variance ``accel_noise_variance`` per axis per draw, from
    ``numpy.random.default_rng(seed)``; with ``accel_noise_rate`` the draws are
    made at that rate and held between draws. The kernels only read the table, and
    the last :data:`NOISE_TABLES_KEPT` tables are kept (:func:`_noise_table`), so runs
    of one seed with several controllers (a campaign's, a comparison's) draw it once.
    """
    return _noise_table(
        config.seed, config.accel_noise_variance, config.accel_noise_rate, config.dt, n_steps, sps
    )


#: Noise tables kept for reuse: two batches of runs (:data:`heliafc.sim.batch.LANES`).
NOISE_TABLES_KEPT = 16


def clear_noise_tables() -> None:
    """Forget the kept noise tables, so that the next run of any seed draws its own (a
    benchmark of the set-up a seed's first run pays)."""
    _noise_table.cache_clear()


@functools.lru_cache(maxsize=NOISE_TABLES_KEPT)
def _noise_table(
    seed: int, variance: float, rate: float | None, dt: float, n_steps: int, sps: int
) -> np.ndarray:
    """The table of :func:`_measurement_noise`, a function of these numbers only."""
    n_meas = n_steps + 1 if sps == 0 else (n_steps + sps - 1) // sps
    if variance == 0.0:
        return np.zeros((1, 6))  # the kernel reuses a single row
    std = math.sqrt(variance)
    rng = np.random.default_rng(seed)
    if rate is None:
        return normal_table(rng, 0.0, std, n_meas, 6)
    meas_rate = 1.0 / (dt * max(sps, 1))
    if not 0.0 < rate <= meas_rate * (1.0 + 1e-9):
        raise ValueError(
            f"accel_noise_rate must be > 0 and at most the measurement rate {meas_rate:g} Hz"
        )
    t_meas = np.arange(n_meas) * (dt * max(sps, 1))
    idx = np.floor(t_meas * rate + 1e-9).astype(np.int64)
    draws = normal_table(rng, 0.0, std, int(idx[-1]) + 1, 6)
    return np.ascontiguousarray(draws[idx])
