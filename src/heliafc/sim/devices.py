"""The servos, flapping and IMU of a run as the kernel takes them: ``dev`` and its noise table.

:func:`pack_devices` builds the flat vector of :mod:`heliafc.sim.devices_layout`
from a :class:`~heliafc.sim.config.SimConfig` and the helicopter, and the
per-sample table of the IMU's random processes, drawn from their own seeded
stream (independent of the accelerometer noise and of the gusts).
"""

from __future__ import annotations

import math

import numpy as np

from heliafc.model.streams import IMU_STREAM, normal_table, stream
from heliafc.params import Helicopter
from heliafc.sim import devices_layout as D
from heliafc.sim.actuators import FEEDBACKS, FLAPPING, command_ring_size, flapping_time_constant
from heliafc.sim.config import SimConfig
from heliafc.sim.imu import ANGULAR_ACCELERATION, VIBRATION_SOURCES

__all__ = ["devices_on", "pack_devices"]


def devices_on(config: SimConfig) -> bool:
    """Whether the run has servos, first-order flapping or an IMU."""
    return (
        config.actuators is not None or config.flapping != "quasi_static" or config.imu is not None
    )


def pack_devices(
    helicopter: Helicopter, config: SimConfig, period: float, n_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """(``dev``, the per-sample noise table) of a sampled run of ``n_samples`` samples.

    Raises ValueError for a setting the simulation cannot run (names, ranges;
    the scenario schema reports the same against the file's field).
    """
    dev = np.zeros(D.N_DEV)
    noise = np.zeros((1, D.N_DEV_NOISE))
    if not devices_on(config):
        return dev, noise
    dev[D.D_ON] = 1.0
    dev[D.D_H] = period
    dev[D.D_NBUF] = 2
    dev[D.D_RATE : D.D_RATE + 4] = math.inf
    a = config.actuators
    if a is not None:
        if a.feedback not in FEEDBACKS:
            raise ValueError(f"actuators.feedback must be one of {FEEDBACKS}, got {a.feedback!r}")
        if not a.delay >= 0.0:
            raise ValueError(f"actuators.delay must be >= 0 s, got {a.delay}")
        dev[D.D_DELAY] = a.delay
        dev[D.D_NBUF] = command_ring_size(a.delay, period)
        dev[D.D_FEEDBACK] = FEEDBACKS.index(a.feedback)
        if a.rate_limit is not None and a.bandwidth is None:
            raise ValueError("actuators.rate_limit needs a bandwidth")
        if a.bandwidth is not None:
            _positive(a.bandwidth, "actuators.bandwidth")
            dev[D.D_SERVO] = 1.0
            dev[D.D_BW : D.D_BW + 4] = a.bandwidth
        if a.rate_limit is not None:
            _positive(a.rate_limit, "actuators.rate_limit")
            dev[D.D_RATE : D.D_RATE + 4] = a.rate_limit
    if config.flapping not in FLAPPING:
        raise ValueError(f"flapping must be one of {FLAPPING}, got {config.flapping!r}")
    if config.flapping == "first_order":
        _positive((config.lock_number,), "lock_number")
        dev[D.D_FLAP] = 1.0
        dev[D.D_TAU_F] = flapping_time_constant(config.lock_number, helicopter.main_rotor.Omega)
    if config.imu is not None:
        noise = _pack_imu(helicopter, config, period, n_samples, dev)
    return dev, noise


def _positive(values: tuple[float, ...], name: str) -> None:
    if len(values) not in (1, 4) or not all(math.isfinite(v) and v > 0.0 for v in values):
        raise ValueError(f"{name} must be finite numbers > 0, got {values}")


def _pack_imu(
    helicopter: Helicopter, config: SimConfig, period: float, n_samples: int, dev: np.ndarray
) -> np.ndarray:
    imu = config.imu
    assert imu is not None
    if imu.angular_acceleration not in ANGULAR_ACCELERATION:
        raise ValueError(f"angular_acceleration must be one of {ANGULAR_ACCELERATION}")
    if len(imu.vibration) > D.MAX_VIBRATION_LINES:
        raise ValueError(f"at most {D.MAX_VIBRATION_LINES} vibration lines")
    if not (imu.delay >= 0 and imu.quantization >= 0.0 and imu.gyro_noise >= 0.0):
        raise ValueError("IMU delay, quantization and gyro noise must be >= 0")
    dev[D.D_IMU] = 1.0
    dev[D.D_GYRO] = float(imu.angular_acceleration == "gyro_difference")
    dev[D.D_LEVER : D.D_LEVER + 3] = imu.lever_arm
    dev[D.D_SCALE : D.D_SCALE + 3] = imu.scale_factor
    dev[D.D_BIAS : D.D_BIAS + 3] = imu.bias
    dev[D.D_GYRO_BIAS : D.D_GYRO_BIAS + 3] = imu.gyro_bias
    dev[D.D_QUANT] = imu.quantization
    dev[D.D_IMU_DELAY] = imu.delay
    if imu.antialias_cutoff is not None:
        dev[D.D_LPF_A] = math.exp(-imu.antialias_cutoff * config.dt)  # exact for f held
    dev[D.D_NVIB] = len(imu.vibration)
    for k, line in enumerate(imu.vibration):
        if line.source not in VIBRATION_SOURCES or line.harmonic < 1:
            raise ValueError(f"vibration line {k}: source {line.source!r}, harmonic >= 1")
        rotor = helicopter.main_rotor if line.source == "main" else helicopter.tail_rotor
        base = D.D_VIB + D.VIB_SIZE * k
        dev[base] = line.harmonic * rotor.Omega
        dev[base + 1] = line.phase
        dev[base + 2 : base + 5] = line.amplitude
    if imu.bias_random_walk == 0.0 and imu.gyro_noise == 0.0:
        return np.zeros((1, D.N_DEV_NOISE))  # the loop reuses a single row
    rng = stream(config.seed, IMU_STREAM)
    table = np.zeros((n_samples, D.N_DEV_NOISE))
    steps = normal_table(rng, 0.0, imu.bias_random_walk * math.sqrt(period), n_samples, 3)
    steps[0] = 0.0  # the bias starts at its constant part
    table[:, 0:3] = np.cumsum(steps, axis=0)
    table[:, 3:6] = normal_table(rng, 0.0, imu.gyro_noise, n_samples, 3)
    return table
