"""The random streams of a run are distinct, so that one random process switched on
leaves the draws of the others unchanged; the compiled Gaussian draw equals NumPy's
(heliafc.model.streams)."""

from __future__ import annotations

import numpy as np
import pytest

from heliafc.model.streams import GUST_STREAM, IMU_STREAM, WIND_STREAM, normal_table, stream

# the start of the ziggurat's tail (the base strip's edge r of NumPy's 256-strip tables)
ZIGGURAT_R = 3.6541528853610088


def test_streams_differ_from_each_other_and_from_the_noise() -> None:
    seed = 7
    draws = {
        "noise": np.random.default_rng(seed).normal(size=64),
        "gust 0": stream(seed, (GUST_STREAM, 0)).normal(size=64),
        "gust 1": stream(seed, (GUST_STREAM, 1)).normal(size=64),
        "wind": stream(seed, WIND_STREAM).normal(size=64),
        "imu": stream(seed, IMU_STREAM).normal(size=64),
    }
    names = list(draws)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            # independent draws: correlation at the 1/sqrt(64) level, never identical
            assert abs(np.corrcoef(draws[a], draws[b])[0, 1]) < 0.5, (a, b)


@pytest.mark.parametrize(
    ("seed", "loc", "scale", "rows", "cols"),
    [
        (0, 0.0, 1.0, 200_000, 6),
        (7, 0.0, 0.05, 100_001, 6),
        (123, 1.5, 0.2, 3, 3),
        (9, -2.0, 3.0, 1, 1),
    ],
)
def test_compiled_normal_draw_equals_numpys_bit_for_bit(
    seed: int, loc: float, scale: float, rows: int, cols: int
) -> None:
    ours, numpys = np.random.default_rng(seed), np.random.default_rng(seed)
    got = normal_table(ours, loc, scale, rows, cols)
    want = numpys.normal(loc, scale, size=(rows, cols))
    assert got.shape == want.shape and np.array_equal(got.view(np.int64), want.view(np.int64))
    assert ours.bit_generator.state == numpys.bit_generator.state  # same bits consumed


def test_compiled_normal_draw_covers_the_ziggurats_tail() -> None:
    """1.2 million draws reach the tail (|z| > r, the log1p branch) and the wedges (the
    exp branch), so the comparison above runs through every path of the ziggurat."""
    got = normal_table(np.random.default_rng(0), 0.0, 1.0, 200_000, 6)
    assert np.count_nonzero(np.abs(got) > ZIGGURAT_R) > 50
