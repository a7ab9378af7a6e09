"""Disturbances: steps and sines of Eq. (70)-(74), and Gauss-Markov gusts."""

from __future__ import annotations

import dataclasses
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
    """Standard deviation per axis and autocorrelation exp(-lag / tau) at two lags (tau = 3 s
    so that swapping tau and 1/tau would show)."""
    tau = 3.0
    spec = DisturbanceSpec("force_gust", 0.0, (2.0, 5.0, 0.5), tau=tau)
    x, rate = gust_samples(spec, 12000.0, np.random.default_rng(3))
    assert rate == pytest.approx(100.0)  # step tau / 20 capped at 10 ms
    std = x.std(axis=0)
    assert np.allclose(std, [2.0, 5.0, 0.5], rtol=0.06)
    for lag_s in (1.0, 3.0):
        lag = round(rate * lag_s)
        for k in range(3):
            rho = np.corrcoef(x[:-lag, k], x[lag:, k])[0, 1]
            assert rho == pytest.approx(math.exp(-lag_s / tau), abs=0.05)
    assert np.abs(x.mean(axis=0)).max() < 0.15 * std.max()


def test_gust_is_interpolated_between_its_samples_and_switched() -> None:
    spec = DisturbanceSpec("moment_gust", 1.0, (1.0, 1.0, 1.0), tau=0.4, end=3.0)
    table = pack_disturbances([DisturbanceSpec("force_step", 0.0, (7.0, 0, 0)), spec], 5.0, 11)
    x, rate = gust_samples(
        spec, 5.0, np.random.default_rng(np.random.SeedSequence(11, spawn_key=(1, 0)))
    )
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
    cfg = SimConfig(
        controller="afc_hinf",
        rotor="linear",
        duration=20.0,
        disturbances=(gust,),
        accel_noise_variance=0.0,  # so that only the gust depends on the seed
    )
    a, b = simulate(H, cfg), simulate(H, cfg)
    assert np.array_equal(a.state, b.state)
    c = simulate(H, dataclasses.replace(cfg, seed=1))
    assert not np.array_equal(a.state, c.state)
    # the gust stream is not the noise stream of the same seed
    table = pack_disturbances([gust], 20.0, 0)
    draws = np.random.default_rng(0).standard_normal((4, 3)) * 10.0
    assert not np.allclose(table[1:5, 4:7], draws)
    # a step inserted before the gust does not change the gust
    with_step = pack_disturbances([DisturbanceSpec("force_step", 0.0, (1, 0, 0)), gust], 20.0, 0)
    assert np.array_equal(with_step[1:], table)
    # under hinf the noise does not feed back: the measured-acceleration noise is the same
    # with and without a gust
    h0 = SimConfig(controller="hinf", rotor="linear", duration=5.0)
    h1 = dataclasses.replace(h0, disturbances=(gust,))
    n_with = (
        simulate(H, h1).accel_measured
        - simulate(H, dataclasses.replace(h1, accel_noise_variance=0.0)).accel_measured
    )
    n_without = (
        simulate(H, h0).accel_measured
        - simulate(H, dataclasses.replace(h0, accel_noise_variance=0.0)).accel_measured
    )
    assert np.allclose(n_with, n_without, atol=1e-9)


@pytest.mark.parametrize("rate", [None, 1000.0])
def test_body_frame_gust_that_ends_early_in_both_controller_modes(rate: float | None) -> None:
    """A body-frame gust that stops at 2 s: the run is unaffected afterwards compared with
    an identical run whose gust has the same samples (determinism), and it differs from a
    run without it."""
    H = load_helicopter("paper")
    gust = DisturbanceSpec("force_gust", 0.5, (5.0, 5.0, 5.0), tau=0.5, end=2.0, frame="body")
    cfg = SimConfig(controller="afc_hinf", plant="design", duration=4.0, control_rate=rate,
                    accel_noise_variance=0.0, disturbances=(gust,))  # fmt: skip
    r = simulate(H, cfg)
    quiet = simulate(H, dataclasses.replace(cfg, disturbances=()))
    assert r.status is Status.OK
    late = r.t >= 2.0
    assert not np.allclose(r.state[late], quiet.state[late])
    assert np.array_equal(r.state, simulate(H, cfg).state)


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
