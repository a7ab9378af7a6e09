"""The batched kernel: every run of a batch equals the per-run kernel's bit for bit, for
every controller and every model option it takes; the rest falls back; its right-hand side
vectorizes and marks exactly the runs whose rotor needs the series."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from heliafc.model.air import STILL
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.layout import N_PARAM, pack_params
from heliafc.model.loads import FULL, ROTOR_BEMT
from heliafc.model.plant import plant_core
from heliafc.model.wind import WindSpec
from heliafc.params import load_helicopter
from heliafc.sim import SimConfig, simulate
from heliafc.sim.actuators import ActuatorSpec
from heliafc.sim.batch import LANES, simulate_batch, vectorization_report
from heliafc.sim.batch_lanes import (
    B_OUT,
    B_P,
    B_TRIG,
    B_U,
    B_XS,
    N_ROWS,
    lanes_full_bemt,
    redo_series_lanes,
)
from heliafc.sim.reference import ReferenceSine
from heliafc.sim.trajectory import Waypoint

H = load_helicopter("paper")
CONTROLLERS = ("trim", "hinf", "afc_hinf", "hinf_i", "indi", "adrc", "pid", "lqr")
DISTURBANCES = (
    DisturbanceSpec("force_step", 1.0, (2.0, -1.0, 1.0)),
    DisturbanceSpec("moment_sine", 0.5, (0.2, 0.1, 0.3), omega=2.0),
)


def _same(a, b) -> bool:
    return (
        a.exit == b.exit
        and a.t_end == b.t_end
        and a.metrics == b.metrics
        and np.array_equal(a.state, b.state)
        and np.array_equal(a.inputs, b.inputs)
        and np.array_equal(a.accel_measured, b.accel_measured)
        and np.array_equal(a.reference, b.reference)
    )


def _draws(n: int) -> list:
    """Plants 0 .. n-1: mass and inertia off by up to +-15 % (one diverges, for some
    controllers)."""
    return [
        H.replace(m=H.body.m * (0.85 + 0.3 * i / max(n - 1, 1)), Ixx=H.body.Ixx * (1 + 0.05 * i))
        for i in range(n)
    ]


def _check(base: SimConfig, n: int = LANES + 3) -> list:
    helis = _draws(n)
    configs = [replace(base, seed=i) for i in range(n)]
    batch = simulate_batch(helis, configs, design=H)
    for h, c, r in zip(helis, configs, batch, strict=True):
        assert _same(r, simulate(h, c, design=H)), (c.controller, c.seed)
    return batch


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_batch_equals_per_run_for_every_controller(controller: str) -> None:
    base = SimConfig(controller=controller, duration=3.0, record_every=9, disturbances=DISTURBANCES)
    _check(base)


@pytest.mark.parametrize(
    "changes",
    [
        dict(rotor="linear"),
        dict(plant="design"),
        dict(saturate=True, initial_position=(4.0, -3.0, 2.0)),
        dict(control_rate=100.0, accel_noise_rate=50.0),
        dict(reference_sines=(ReferenceSine("x", 0.5, 1.0, 0.3), ReferenceSine("yaw", 0.4, 0.5))),
        dict(waypoints=(Waypoint(0.0, (0.0, 0.0, 0.0)), Waypoint(3.0, (1.0, 0.5, -0.5)))),
        dict(accel_noise_variance=0.0, record_every=0),
    ],
    ids=["linear", "design", "saturate", "rate100", "sines", "waypoints", "quiet"],
)
def test_batch_equals_per_run_for_every_option(changes: dict) -> None:
    for controller in ("hinf", "afc_hinf"):
        _check(replace(SimConfig(controller=controller, duration=3.0, record_every=5), **changes))


def test_batch_runs_that_end_early_drop_out_alone() -> None:
    """A plant with 2 % of the design's roll and pitch inertia leaves the envelope at once;
    its batch-mates fly on, and each matches its per-run result."""
    helis = [H, H.replace(Ixx=H.body.Ixx * 0.02, Iyy=H.body.Iyy * 0.02), H]
    configs = [SimConfig(controller="hinf", duration=4.0, seed=i, plant="design") for i in range(3)]
    batch = simulate_batch(helis, configs, design=H)
    assert batch[1].exit.value != 0 and batch[0].exit.value == 0
    for h, c, r in zip(helis, configs, batch, strict=True):
        assert _same(r, simulate(h, c, design=H))


def test_wiring_runs_the_batch_does_not_take_go_per_run() -> None:
    """Continuous mode, wind, servos and the printed rotor run through the per-run kernel
    (the same code on both sides: this checks the routing only)."""
    for changes in (
        dict(control_rate=None),
        dict(wind=WindSpec(mean=(2.0, 0.0, 0.0))),
        dict(actuators=ActuatorSpec(bandwidth=(40.0,) * 4)),
        dict(rotor="printed"),
    ):
        _check(replace(SimConfig(controller="afc_hinf", duration=1.0), **changes), n=2)


def test_batch_refuses_mismatched_lengths() -> None:
    with pytest.raises(ValueError, match="2 helicopters for 1 configs"):
        simulate_batch([H, H], [SimConfig()])


def _lane_buffer(theta_main: np.ndarray) -> np.ndarray:
    S = np.zeros((N_ROWS, LANES))
    S[B_P : B_P + N_PARAM] = pack_params(H)[:, None]
    S[B_XS + 6] = 1.0
    S[B_XS + 5] = np.linspace(-0.5, 0.5, LANES)  # climb and sink
    S[B_XS + 10] = np.linspace(-0.2, 0.2, LANES)
    u = np.array([0.01, -0.005, 0.0, 0.12])[:, None] * np.ones(LANES)
    u[2] = theta_main
    S[B_U : B_U + 4] = u
    S[B_TRIG : B_TRIG + 4] = [np.sin(u[0]), np.cos(u[0]), np.sin(u[1]), np.cos(u[1])]
    return S


def test_lanes_rhs_equals_the_scalar_core_and_marks_the_series_runs() -> None:
    """Across the runs the bemt right-hand side gives the scalar core's numbers exactly, and
    NaN exactly where the scalar rotor takes its series (collective 0 or within ~1e-4 rad)."""
    theta = np.array([0.1, 0.0, 1e-7, -0.08, 0.15, -1e-6, 0.05, 0.2])
    S = _lane_buffer(theta)
    flat = S.ravel().copy()
    lanes_full_bemt(flat, STILL, (0.0,) * 9)
    out = flat.reshape(N_ROWS, LANES)[B_OUT : B_OUT + 10]
    P = pack_params(H)
    for b in range(LANES):
        x = tuple(S[B_XS : B_XS + 13, b])
        u = tuple(S[B_U : B_U + 4, b])
        trig = tuple(S[B_TRIG : B_TRIG + 4, b])
        _, a, qd = plant_core(P, FULL, ROTOR_BEMT, STILL, x, u, trig, (0.0,) * 9, 0.0, 0.0, 0.0)
        expected = np.array([*a, *qd])
        if abs(theta[b]) < 1e-4:
            assert np.isnan(out[:6, b]).any(), b
        else:
            assert np.array_equal(out[:, b], expected), b
    assert not math.isnan(out[0, 0])


def test_series_runs_are_recomputed_by_the_scalar_rotor() -> None:
    """After the vector rotor, :func:`redo_series_lanes` gives every active run the scalar
    core's numbers, the series runs included; inactive runs and runs past ``n`` are left."""
    theta = np.array([0.1, 0.0, 1e-7, -0.08, 0.15, -1e-6, 0.05, 0.2])
    flat = _lane_buffer(theta).ravel().copy()
    lanes_full_bemt(flat, STILL, (0.0,) * 9)
    PL = np.repeat(pack_params(H)[None, :], LANES, axis=0)
    active = np.ones(LANES, dtype=bool)
    active[5] = False
    redo_series_lanes(flat, PL, STILL, (0.0,) * 9, active, LANES - 1)
    S = flat.reshape(N_ROWS, LANES)
    for b in range(LANES):
        x = tuple(S[B_XS : B_XS + 13, b])
        u = tuple(S[B_U : B_U + 4, b])
        trig = tuple(S[B_TRIG : B_TRIG + 4, b])
        _, a, qd = plant_core(PL[b], FULL, ROTOR_BEMT, STILL, x, u, trig, (0.0,) * 9, 0.0, 0.0, 0.0)
        if b == 5:
            assert np.isnan(S[B_OUT : B_OUT + 6, b]).any()  # inactive: left as it was
        else:
            assert np.array_equal(S[B_OUT : B_OUT + 10, b], [*a, *qd]), b


def test_vectorization_report_counts_packed_arithmetic() -> None:
    """The plant's right-hand side, the hinf / afc_hinf control law and estimate and the AFC
    prefilter each compile to packed arithmetic across the runs (on a machine with AVX2).
    Each has more than 50 arithmetic instructions: the estimate's formula is about 65
    operations, one instruction each where one AVX-512 register holds all eight runs."""
    report = vectorization_report()
    assert report["lanes"] == LANES
    names = [f["function"].rsplit(".", 1)[1] for f in report["functions"]]
    assert names == ["lanes_full_bemt", "lanes_estimate", "lanes_fl_law", "lanes_prefilter"]
    for f in report["functions"]:
        assert f["packed"] + f["scalar"] > 50, f
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists() and " avx2" in cpuinfo.read_text():
        assert report["vectorized"], report


def test_runs_of_one_seed_share_their_noise_table_and_others_do_not() -> None:
    """The noise table is drawn once per seed (kept for the next controller of that seed),
    equals a fresh draw of numpy's generator, and differs between seeds."""
    from heliafc.sim.simulate import prepare

    base = SimConfig(duration=0.5, seed=11)
    a, _ = prepare(H, base, H)
    b, _ = prepare(H, replace(base, controller="hinf"), H)
    c, _ = prepare(H, replace(base, seed=12), H)
    assert b.noise is a.noise
    assert c.noise is not a.noise and not np.array_equal(c.noise, a.noise)
    fresh = np.random.default_rng(11).normal(0.0, math.sqrt(base.accel_noise_variance), (500, 6))
    assert np.array_equal(a.noise, fresh)


def test_wiring_the_loops_are_compiled_without_reference_counting() -> None:
    """The per-run, continuous and batched loops are ``jit_unmanaged`` (numba's ``_nrt``
    off where numba has the option); their results equal the managed code's bit for bit by
    the comparisons above and the recorded tables. Checks the decoration only."""
    from heliafc._jit import UNMANAGED
    from heliafc.sim.batch_kernel import run_batch_kernel
    from heliafc.sim.kernel import run_continuous, run_kernel

    for loop in (run_kernel, run_continuous, run_batch_kernel):
        options = getattr(loop, "targetoptions", None)
        if options is None:
            pytest.skip("NUMBA_DISABLE_JIT: the loops run as plain Python")
        assert options.get("_nrt", True) is (not UNMANAGED), loop
