"""The random streams of one run, all drawn from the run's seed.

Each random process of a run has its own stream, so that switching one on
leaves the draws of the others unchanged:

- the measurement noise of the accelerations: ``default_rng(seed)`` itself
  (:mod:`heliafc.sim.run_inputs`);
- the j-th force gust (Eq. 74): ``SeedSequence(seed, spawn_key=(GUST_STREAM, j))``;
- the Dryden turbulence: ``SeedSequence(seed, spawn_key=WIND_STREAM)``;
- the IMU's bias random walk and gyro noise: ``SeedSequence(seed, spawn_key=IMU_STREAM)``.

The long tables of Gaussian draws (the measurement noise, the IMU's) are drawn by
:func:`normal_table`: numba's port of NumPy's ziggurat on the generator's own bit
generator, the same numbers as ``Generator.normal`` bit for bit, several times faster
(docs/architecture.md, "The noise draw").
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit_exact, numba_config

__all__ = ["GUST_STREAM", "IMU_STREAM", "WIND_STREAM", "normal_table", "stream"]

#: First spawn-key entry of the force gusts; the second is the gust's index.
GUST_STREAM = 1
#: Spawn key of the Dryden turbulence.
WIND_STREAM = (2,)
#: Spawn key of the IMU's random processes.
IMU_STREAM = (3,)


def stream(seed: int, key: tuple[int, ...]) -> np.random.Generator:
    """The generator of the stream ``key`` of the run seed ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


@jit_exact
def _fill_normal(rng: np.random.Generator, loc: float, scale: float, out: np.ndarray) -> None:
    """``out`` (2-D, C order) filled element by element with ``rng.normal(loc, scale)``."""
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] = rng.normal(loc, scale)


def normal_table(
    rng: np.random.Generator, loc: float, scale: float, rows: int, cols: int
) -> np.ndarray:
    """``rng.normal(loc, scale, size=(rows, cols))``, drawn by compiled code.

    numba compiles NumPy's Gaussian ziggurat (the same tables and the same arithmetic,
    ``loc + scale * z``) on ``rng``'s bit generator, so the values and the generator's
    state after the draw are those of ``Generator.normal``, bit for bit; without the
    per-element calls through NumPy's generic distribution loop it is several times
    faster. Plain Python (``NUMBA_DISABLE_JIT=1``) calls ``Generator.normal`` itself.
    """
    if numba_config.DISABLE_JIT:
        return rng.normal(loc, scale, size=(rows, cols))
    out = np.empty((rows, cols))
    _fill_normal(rng, loc, scale, out)
    return out
