"""External force and moment disturbances, Eq. (70), (71), (73), (74), and random gusts.

A disturbance is a step, a sine or a gust of a 3-vector, switched on at
``start`` and off at ``end``. Forces are in newtons and act by default in the
inertial (NED) frame, like a wind gust; moments are in newton metres and act in
the body frame. A force may be given in the body frame instead
(``frame = "body"``), which is the literal reading of Eq. (5):
Delta-bar_F = (1/m) R Delta_F.

Sines follow the paper literally: ``amplitude * sin(omega * t + phase)`` with the
absolute time t, so Eq. (71), 10 sin(0.2 t) from t = 20 s, switches on at a
value of 10 sin(4) = -7.57 N.

Gusts (beyond the paper) are first-order Gauss-Markov processes per axis:
stationary, zero mean, standard deviation ``amplitude`` and correlation time
``tau`` (autocorrelation exp(-|lag| / tau), a low-pass of white noise with
corner 1/tau rad/s). A realization is drawn exactly at a sample step of
tau / 20 (within 1-10 ms) from a seeded generator and interpolated linearly in
time, so the same seed gives the same gust and the compiled kernel only reads
a table.

The simulation kernel takes the flat table of :func:`pack_disturbances`: one
row per step or sine; for a gust, a header row followed by its samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heliafc import _trig
from heliafc._jit import jit_inline
from heliafc.model.streams import GUST_STREAM, stream

__all__ = [
    "KINDS",
    "MAX_GUST_SAMPLES",
    "DisturbanceSpec",
    "disturbance_at",
    "gust_samples",
    "gust_step",
    "pack_disturbances",
]

# Disturbance kinds: the code in the packed table, and the name in scenarios (KINDS[code]).
FORCE_STEP, FORCE_SINE, MOMENT_STEP, MOMENT_SINE, FORCE_GUST, MOMENT_GUST = range(6)
KIND_CODES = {
    "force_step": FORCE_STEP,
    "force_sine": FORCE_SINE,
    "moment_step": MOMENT_STEP,
    "moment_sine": MOMENT_SINE,
    "force_gust": FORCE_GUST,
    "moment_gust": MOMENT_GUST,
}
KINDS = tuple(KIND_CODES)
FRAME_INERTIAL, FRAME_BODY = 0, 1
FRAME_CODES = {"inertial": FRAME_INERTIAL, "body": FRAME_BODY}
FRAMES = tuple(FRAME_CODES)

# Columns of the packed table (step and sine rows).
D_KIND, D_FRAME, D_START, D_END, D_AX, D_AY, D_AZ, D_OMEGA, D_PHASE = range(9)
D_COLS = 9
# A gust header row: D_KIND, D_FRAME, D_START, D_END, then the sample count and the
# sample rate (1/s) in the next two columns; its samples follow, one row each, in D_AX..D_AZ.
D_NSAMP, D_RATE = D_AX, D_AY


@dataclass(frozen=True)
class DisturbanceSpec:
    """One step, sine or gust disturbance.

    Parameters
    ----------
    kind : {"force_step", "force_sine", "moment_step", "moment_sine", "force_gust", \
"moment_gust"}
    start : float
        Switch-on time, s.
    amplitude : tuple of 3 floats
        N (forces) or N m (moments); for a step, its value; for a gust, the
        standard deviation per axis.
    omega : float
        rad/s, sines only.
    phase : float
        rad, sines only.
    end : float
        Switch-off time, s (``inf``: never).
    frame : {"inertial", "body"}
        Frame of a force; moments always act in the body frame.
    tau : float
        Correlation time of a gust, s.
    """

    kind: str
    start: float
    amplitude: tuple[float, float, float]
    omega: float = 0.0
    phase: float = 0.0
    end: float = math.inf
    frame: str = "inertial"
    tau: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(
                f"unknown disturbance kind {self.kind!r} (allowed: {', '.join(KINDS)})"
            )
        if self.frame not in FRAMES:
            raise ValueError(f"unknown frame {self.frame!r} (allowed: {', '.join(FRAMES)})")
        if self.kind.startswith("moment") and self.frame != "body":
            object.__setattr__(self, "frame", "body")
        if self.kind.endswith("gust") and not self.tau > 0.0:
            raise ValueError(f"a gust needs tau > 0 s, got {self.tau}")


#: Largest gust realization accepted, in samples (per gust).
MAX_GUST_SAMPLES = 5 * 10**6


def gust_step(tau: float) -> float:
    """Sample step of a gust realization, s: tau / 20, within [1 ms, 10 ms]."""
    return min(max(tau / 20.0, 1e-3), 0.01)


def gust_samples(
    spec: DisturbanceSpec, duration: float, rng: np.random.Generator
) -> tuple[np.ndarray, float]:
    """A realization of the gust ``spec`` from its start to min(end, duration).

    Returns the samples (n, 3) and the sample rate (1/s). The first sample is
    drawn from the stationary distribution; then x_{k+1} = phi x_k +
    sqrt(1 - phi^2) sigma w_k with phi = exp(-h / tau), the exact
    discretization of the Gauss-Markov process at the step h of
    :func:`gust_step`.
    """
    from scipy.signal import lfilter

    h = gust_step(spec.tau)
    stop = min(spec.end, duration)
    n = max(2, math.ceil((stop - spec.start) / h) + 2)
    if n > MAX_GUST_SAMPLES:
        raise ValueError(
            f"a gust of {stop - spec.start:g} s at a step of {h:g} s needs {n} samples, "
            f"more than {MAX_GUST_SAMPLES}"
        )
    sigma = np.asarray(spec.amplitude, dtype=float)
    phi = math.exp(-h / spec.tau)
    w = rng.standard_normal((n, 3))
    x = np.empty((n, 3))
    for k in range(3):
        # x_0 = sigma w_0; x_k = phi x_{k-1} + q sigma w_k (lfilter with initial state)
        q = math.sqrt(1.0 - phi * phi) * sigma[k]
        x[0, k] = sigma[k] * w[0, k]
        x[1:, k] = lfilter([q], [1.0, -phi], w[1:, k], zi=[phi * x[0, k]])[0]
    return x, 1.0 / h


def pack_disturbances(
    specs: tuple[DisturbanceSpec, ...] | list[DisturbanceSpec],
    duration: float = 0.0,
    seed: int = 0,
) -> np.ndarray:
    """Flat float64 table for the compiled kernel.

    Gusts are drawn here: the j-th gust of the list (counting gusts only) uses
    ``SeedSequence(seed, spawn_key=(GUST_STREAM, j))`` (:mod:`heliafc.model.streams`), a stream
    independent of the measurement noise (``default_rng(seed)``), over
    ``duration`` seconds.
    """
    rows: list[np.ndarray] = []
    n_gusts = 0
    for s in specs:
        head = np.zeros(D_COLS)
        head[D_KIND] = KIND_CODES[s.kind]
        head[D_FRAME] = FRAME_CODES[s.frame]
        head[D_START] = s.start
        head[D_END] = s.end
        if s.kind.endswith("gust"):
            if not duration > 0.0:
                raise ValueError("pack_disturbances: a gust needs the run's duration")
            rng = stream(seed, (GUST_STREAM, n_gusts))
            n_gusts += 1
            samples, rate = gust_samples(s, duration, rng)
            head[D_NSAMP] = samples.shape[0]
            head[D_RATE] = rate
            data = np.zeros((samples.shape[0], D_COLS))
            data[:, D_AX : D_AZ + 1] = samples
            rows += [head[None, :], data]
            continue
        head[D_AX : D_AZ + 1] = s.amplitude
        head[D_OMEGA] = s.omega
        head[D_PHASE] = s.phase
        rows.append(head[None, :])
    if not rows:
        return np.zeros((0, D_COLS))
    return np.ascontiguousarray(np.vstack(rows))


@jit_inline
def disturbance_at(table: np.ndarray, t: float, out: np.ndarray) -> None:
    """Sum the disturbances at time ``t``.

    ``out[0:3]``: inertial-frame force, N; ``out[3:6]``: body-frame force, N;
    ``out[6:9]``: body-frame moment, N m.
    """
    for k in range(9):
        out[k] = 0.0
    i = 0
    while i < table.shape[0]:
        kind = int(table[i, D_KIND])
        row = i
        i += 1
        gust = kind == FORCE_GUST or kind == MOMENT_GUST
        if gust:  # header, then its samples
            i += int(table[row, D_NSAMP])
        if t < table[row, D_START] or t >= table[row, D_END]:
            continue
        if kind == MOMENT_STEP or kind == MOMENT_SINE or kind == MOMENT_GUST:
            base = 6
        elif int(table[row, D_FRAME]) == FRAME_BODY:
            base = 3
        else:
            base = 0
        if gust:
            n = int(table[row, D_NSAMP])
            s = (t - table[row, D_START]) * table[row, D_RATE]
            j = min(int(s), n - 2)
            f = s - j
            for k in range(3):
                a, b = table[row + 1 + j, D_AX + k], table[row + 2 + j, D_AX + k]
                out[base + k] += a + f * (b - a)
            continue
        scale = 1.0
        if kind == FORCE_SINE or kind == MOMENT_SINE:
            scale = _trig.sin(table[row, D_OMEGA] * t + table[row, D_PHASE])
        for k in range(3):
            out[base + k] += scale * table[row, D_AX + k]
