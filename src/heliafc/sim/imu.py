"""A strapdown IMU: the accelerometer at its mounting point, a gyro, and the controllers'
reconstruction of the c.g. acceleration from them (docs/model.md, "Accelerometer and IMU
model", "Angular acceleration from a gyro").

Per plant step, :func:`raw_specific_force` gives what the accelerometer's
sensing element sees: the specific force at the mount in body axes, with
scale-factor error, bias and the rotor vibration lines; the optional
anti-alias filter runs on it at every step (:func:`antialias_step`). At each
controller sample :func:`imu_sample` quantizes it, pushes it with the gyro's
sample through the IMU's delay, and reconstructs p'' (NED) and w' as the
controllers use them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_inline
from heliafc.model.layout import P_G, X_OMEGA
from heliafc.sim.devices_layout import (
    D_BIAS,
    D_GYRO,
    D_GYRO_BIAS,
    D_H,
    D_IMU_DELAY,
    D_LEVER,
    D_LPF_A,
    D_NVIB,
    D_QUANT,
    D_SCALE,
    D_VIB,
    VIB_SIZE,
)

__all__ = [
    "ANGULAR_ACCELERATION",
    "VIBRATION_SOURCES",
    "ImuSpec",
    "VibrationLine",
    "antialias_step",
    "imu_sample",
    "raw_specific_force",
]

#: How the controllers get w': measured directly (the paper), or differenced from a gyro.
ANGULAR_ACCELERATION = ("measured", "gyro_difference")
#: The rotor whose speed a vibration line's frequency is a harmonic of.
VIBRATION_SOURCES = ("main", "tail")


@dataclass(frozen=True)
class VibrationLine:
    """One vibration line, ``amplitude * sin(harmonic * Omega t + phase)`` per body axis.

    ``source``: ``"main"`` or ``"tail"``, whose Omega (Table 1) sets the
    frequency; ``harmonic``: 1 for 1/rev, the blade count b for b/rev.
    """

    source: str
    harmonic: int
    amplitude: tuple[float, float, float]
    phase: float = 0.0


@dataclass(frozen=True)
class ImuSpec:
    """The accelerometer and gyro of a real IMU (all effects zero by default).

    Parameters
    ----------
    lever_arm : 3 floats
        Accelerometer position relative to the c.g., body axes, m.
    bias : 3 floats
        Constant accelerometer bias, body axes, m/s^2.
    bias_random_walk : float
        Velocity random walk of the bias, (m/s^2)/sqrt(s): the bias drifts by
        a Gaussian step of variance bias_random_walk^2 h per sample.
    scale_factor : 3 floats
        Scale-factor error per axis (0.01: reads 1 % high).
    vibration : tuple of VibrationLine
        Rotor vibration lines on the specific force.
    delay : int
        Delay of the IMU's output, controller samples.
    quantization : float
        Accelerometer output step, m/s^2; 0: none.
    antialias_cutoff : float or None
        First-order anti-alias low-pass on the accelerometer, rad/s, run at
        every plant step; ``None``: none.
    angular_acceleration : {"measured", "gyro_difference"}
        w' as the paper has it, or the backward difference of the gyro's
        samples (and the gyro's rates in the reconstruction).
    gyro_bias : 3 floats
        Constant gyro bias, rad/s.
    gyro_noise : float
        Standard deviation of the gyro's white noise per sample, rad/s.
    """

    lever_arm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bias_random_walk: float = 0.0
    scale_factor: tuple[float, float, float] = (0.0, 0.0, 0.0)
    vibration: tuple[VibrationLine, ...] = field(default_factory=tuple)
    delay: int = 0
    quantization: float = 0.0
    antialias_cutoff: float | None = None
    angular_acceleration: str = "measured"
    gyro_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_noise: float = 0.0


@jit
def _cross(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> tuple:
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@jit_inline
def _lever_terms(
    w0: float, w1: float, w2: float, d0: float, d1: float, d2: float, dev: np.ndarray
) -> tuple:
    """w' x r + w x (w x r) at the lever arm r."""
    r0, r1, r2 = dev[D_LEVER], dev[D_LEVER + 1], dev[D_LEVER + 2]
    e0, e1, e2 = _cross(d0, d1, d2, r0, r1, r2)
    c0, c1, c2 = _cross(w0, w1, w2, r0, r1, r2)
    f0, f1, f2 = _cross(w0, w1, w2, c0, c1, c2)
    return e0 + f0, e1 + f1, e2 + f2


@jit_inline
def raw_specific_force(
    dev: np.ndarray,
    P: np.ndarray,
    t: float,
    X: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    noise_row: np.ndarray,
    f: np.ndarray,
) -> None:
    """The accelerometer's sensed specific force at ``t``, body axes, into ``f`` (3).

    f = (1 + s) * (R^T (p'' - g e_z) + w' x r + w x (w x r)) + b0 + b_rw
    + sum_i A_i sin(omega_i t + phase_i); ``acc``: the true [p'', w'];
    ``noise_row[0:3]``: the bias random walk of the sample.
    """
    a0, a1, a2 = acc[0], acc[1], acc[2] - P[P_G]
    w0, w1, w2 = X[X_OMEGA], X[X_OMEGA + 1], X[X_OMEGA + 2]
    l0, l1, l2 = _lever_terms(w0, w1, w2, acc[3], acc[4], acc[5], dev)
    for i in range(3):
        sf = R[0, i] * a0 + R[1, i] * a1 + R[2, i] * a2  # R^T (p'' - g e_z)
        sf += l0 if i == 0 else (l1 if i == 1 else l2)
        f[i] = (1.0 + dev[D_SCALE + i]) * sf + dev[D_BIAS + i] + noise_row[i]
    for k in range(int(dev[D_NVIB])):
        base = D_VIB + VIB_SIZE * k
        s = _trig.sin(dev[base] * t + dev[base + 1])
        for i in range(3):
            f[i] += dev[base + 2 + i] * s


@jit_inline
def antialias_step(dev: np.ndarray, f: np.ndarray, y: np.ndarray) -> None:
    """One plant step of the anti-alias low-pass, exact for ``f`` held over the step:
    y <- a y + (1 - a) f, a = exp(-w_c dt)."""
    a = dev[D_LPF_A]
    for i in range(3):
        y[i] = a * y[i] + (1.0 - a) * f[i]


@jit_inline
def imu_sample(
    dev: np.ndarray,
    P: np.ndarray,
    j: int,
    X: np.ndarray,
    R: np.ndarray,
    acc: np.ndarray,
    f: np.ndarray,
    noise_row: np.ndarray,
    ring: np.ndarray,
    acc_meas: np.ndarray,
) -> None:
    """Sample ``j`` of the IMU: the measured [p'' (NED), w'] as a controller reconstructs them.

    ``f``: the accelerometer's output before sampling (the filter's state, or
    the raw specific force); it is quantized, stored with the gyro's sample
    (rates + bias + ``noise_row[3:6]``) in ``ring`` (delay + 2 rows: the delay
    line, then the previous delayed gyro sample) and read back ``delay``
    samples later. Reconstruction with the attitude ``R`` and the rates known:
    p''_est = R (f_d - w'_m x r - w_m x (w_m x r)) + g e_z; w'_m the true w'
    or the backward difference of the delayed gyro samples over h.
    """
    d = int(dev[D_IMU_DELAY])
    n = d + 1
    q = dev[D_QUANT]
    slot = j % n
    for i in range(3):
        v = f[i]
        if q > 0.0:
            v = q * math.floor(v / q + 0.5)
        ring[slot, i] = v
        ring[slot, 3 + i] = X[X_OMEGA + i] + dev[D_GYRO_BIAS + i] + noise_row[3 + i]
    if j == 0:  # the delay line starts full of the first sample
        for k in range(n + 1):
            for i in range(6):
                ring[k, i] = ring[0, i]
    src = (j + 1) % n  # sample j - d
    gyro = dev[D_GYRO] != 0.0
    if gyro:
        h = dev[D_H]
        w0, w1, w2 = ring[src, 3], ring[src, 4], ring[src, 5]
        d0, d1, d2 = (w0 - ring[n, 3]) / h, (w1 - ring[n, 4]) / h, (w2 - ring[n, 5]) / h
        ring[n, 3], ring[n, 4], ring[n, 5] = w0, w1, w2
    else:
        w0, w1, w2 = X[X_OMEGA], X[X_OMEGA + 1], X[X_OMEGA + 2]
        d0, d1, d2 = acc[3], acc[4], acc[5]
    l0, l1, l2 = _lever_terms(w0, w1, w2, d0, d1, d2, dev)
    b0, b1, b2 = ring[src, 0] - l0, ring[src, 1] - l1, ring[src, 2] - l2
    for i in range(3):
        acc_meas[i] = R[i, 0] * b0 + R[i, 1] * b1 + R[i, 2] * b2
    acc_meas[2] += P[P_G]
    acc_meas[3], acc_meas[4], acc_meas[5] = d0, d1, d2
