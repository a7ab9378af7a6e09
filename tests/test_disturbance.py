"""Disturbances: steps and sines of Eq. (70)-(74), and Gauss-Markov gusts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliafc.model.disturbance import (
    DisturbanceSpec,
    disturbance_at,
    gust_samples,
    pack_disturbances,
)
from heliafc.params import load_helicopter
from heliafc.sim import SimConfig, Status, simulate


def _at(table: np.ndarray, t: float) -> np.ndarray:
    out = np.zeros(9)
    disturbance_at(table, t, out)
    return out


def test_steps_and_sines_sum_in_their_frames() -> None:
    specs = [
        DisturbanceSpec("force_step", 20.0, (50.0, 0.0, 0.0)),  # Eq. (70), first step
        DisturbanceSpec("force_sine", 20.0, (10.0, 10.0, 10.0), omega=0.2),  # Eq. (71)
        DisturbanceSpec("force_step", 0.0, (1.0, 2.0, 3.0), end=5.0, frame="body"),
        DisturbanceSpec("moment_sine", 20.0, (4.0, 4.0, 4.0), omega=0.5),  # Eq. (74)
    ]
    table = pack_disturbances(specs)
    assert np.allclose(_at(table, 3.0), [0, 0, 0, 1, 2, 3, 0, 0, 0])
    t = 30.0
    expect = np.zeros(9)
    expect[0:3] = [50.0 + 10 * math.sin(0.2 * t)] + [10 * math.sin(0.2 * t)] * 2
    expect[6:9] = 4 * math.sin(0.5 * t)
    assert np.allclose(_at(table, t), expect, rtol=0, atol=1e-12)
    assert np.allclose(_at(table, 19.999), 0.0)


def test_gust_statistics_match_the_gauss_markov_process() -> None:
    spec = DisturbanceSpec("force_gust", 0.0, (2.0, 5.0, 0.5), tau=1.0)
    x, rate = gust_samples(spec, 4000.0, np.random.default_rng(3))
    assert rate == pytest.approx(100.0)  # h = min(tau / 20, 0.01)
    std = x.std(axis=0)
    assert np.allclose(std, [2.0, 5.0, 0.5], rtol=0.05)
    lag = round(rate * 1.0)  # one correlation time
    for k in range(3):
        rho = np.corrcoef(x[:-lag, k], x[lag:, k])[0, 1]
        assert rho == pytest.approx(math.exp(-1.0), abs=0.05)
    assert np.abs(x.mean(axis=0)).max() < 0.1 * std.max()


def test_gust_is_interpolated_between_its_samples_and_switched() -> None:
    spec = DisturbanceSpec("moment_gust", 1.0, (1.0, 1.0, 1.0), tau=0.4, end=3.0)
    table = pack_disturbances([DisturbanceSpec("force_step", 0.0, (7.0, 0, 0)), spec], 5.0, 11)
    x, rate = gust_samples(spec, 5.0, np.random.default_rng([11, 1, 1]))
    h = 1.0 / rate
    for j in (0, 5, 17):
        t = 1.0 + j * h
        assert np.allclose(_at(table, t)[6:9], x[j], atol=1e-12)
        mid = _at(table, t + 0.5 * h)[6:9]
        assert np.allclose(mid, 0.5 * (x[j] + x[j + 1]), atol=1e-12)
        assert _at(table, t)[0] == 7.0  # the step row before the gust still counts
    assert np.allclose(_at(table, 0.5)[6:9], 0.0) and np.allclose(_at(table, 3.0)[6:9], 0.0)


def test_gust_runs_are_seeded_and_leave_the_noise_stream_alone() -> None:
    H = load_helicopter("paper")
    gust = DisturbanceSpec("force_gust", 0.0, (10.0, 10.0, 10.0), tau=3.0)
    cfg = SimConfig(controller="afc_hinf", rotor="linear", duration=20.0, disturbances=(gust,))
    a, b = simulate(H, cfg), simulate(H, cfg)
    assert np.array_equal(a.state, b.state)
    c = simulate(H, SimConfig(**{**cfg.__dict__, "seed": 1}))
    assert not np.array_equal(a.state, c.state)
    # under hinf the noise does not feed back: the measured-acceleration noise is the same
    # with and without a gust (an independent stream)
    h0 = SimConfig(controller="hinf", rotor="linear", duration=5.0)
    h1 = SimConfig(**{**h0.__dict__, "disturbances": (gust,)})
    quiet = SimConfig(**{**h1.__dict__, "accel_noise_variance": 0.0})
    n_with = simulate(H, h1).accel_measured - simulate(H, quiet).accel_measured
    n_without = (
        simulate(H, h0).accel_measured
        - simulate(H, SimConfig(**{**h0.__dict__, "accel_noise_variance": 0.0})).accel_measured
    )
    assert np.allclose(n_with, n_without, atol=1e-9)


def test_afc_attenuates_a_slow_gust() -> None:
    H = load_helicopter("paper")
    dist = (
        DisturbanceSpec("force_gust", 0.0, (10.0, 10.0, 10.0), tau=3.0),
        DisturbanceSpec("moment_gust", 0.0, (0.5, 0.5, 0.5), tau=3.0),
    )
    base = dict(rotor="linear", duration=100.0, initial_position=(0.0, 0.0, 0.0),
                initial_yaw=0.0, disturbances=dist, record_every=0)  # fmt: skip
    e = {c: simulate(H, SimConfig(controller=c, **base)) for c in ("hinf", "afc_hinf")}
    assert all(r.status is Status.OK for r in e.values())
    assert e["afc_hinf"].metrics["E_position_m"] < 0.5 * e["hinf"].metrics["E_position_m"]
    assert e["afc_hinf"].metrics["E_yaw_rad"] < 0.2 * e["hinf"].metrics["E_yaw_rad"]


def test_gust_needs_a_duration_and_tau() -> None:
    with pytest.raises(ValueError, match="duration"):
        pack_disturbances([DisturbanceSpec("force_gust", 0.0, (1.0, 1.0, 1.0))])
    with pytest.raises(ValueError, match="tau"):
        DisturbanceSpec("force_gust", 0.0, (1.0, 1.0, 1.0), tau=0.0)
