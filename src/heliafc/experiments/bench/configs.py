"""The runs the benchmarks time: the paper scenario exp3 and the two comparison loops."""

from __future__ import annotations

import dataclasses

from heliafc.model.disturbance import DisturbanceSpec
from heliafc.sim.config import SimConfig

__all__ = [
    "PAPER_SINE",
    "REFERENCE_TOL",
    "SINE_FROM_ZERO",
    "TOLERANCES",
    "comparison_config",
    "headline_config",
    "sampled_config",
]

#: Eq. (71): 10 sin(0.2 t) N on each inertial axis, from t = 20 s (exp3).
PAPER_SINE = DisturbanceSpec("force_sine", 20.0, (10.0, 10.0, 10.0), omega=0.2)
#: The same sine switched on at t = 0 (continuous there), for the short comparison runs.
SINE_FROM_ZERO = dataclasses.replace(PAPER_SINE, start=0.0)
#: rtol = atol of the tight solve_ivp (DOP853) reference every error is measured against.
REFERENCE_TOL = 1e-12
#: The equal-accuracy sweep: rtol = atol in half decades, 1e-3, 3e-4, ..., loosest first.
TOLERANCES = tuple(float(f"{10.0 ** (-k / 2):.0e}") for k in range(6, 24))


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
