"""Benchmarks: the alternatives implement the same closed loops; ``heliafc bench --quick`` runs.

No timing is asserted here.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from heliafc.experiments.bench import (
    ClosedLoop,
    SampledLoop,
    add_bench_arguments,
    comparison_config,
    main_bench,
    python_control_response,
    sampled_config,
    sampled_python_control_response,
    sampled_solve_ivp_response,
    solve_ivp_response,
)
from heliafc.params import load_helicopter
from heliafc.sim.simulate import simulate

HORIZON = 0.5  # s
N_OUT = 11  # compared at t = 0, 0.05, ..., 0.5 s
# Max abs difference over the 13 plant states at the 11 times. heliafc's RK4 at 1 ms
# deviates from a tight solution by ~7e-7 over these 0.5 s (the alternatives at the
# tolerances below by less); a different loop (a sign, a missing term) gives >= 1e-3.
TOL = 5e-6


@pytest.fixture(scope="module")
def heliafc_traj() -> tuple[np.ndarray, np.ndarray]:
    h = load_helicopter("paper")
    cfg = comparison_config(HORIZON)
    n = round(HORIZON / cfg.dt)
    r = simulate(h, dataclasses.replace(cfg, record_every=n // (N_OUT - 1)))
    assert r.status.value == "ok"
    assert r.state.shape == (N_OUT, 13)
    return r.t, r.state


def _loop() -> ClosedLoop:
    return ClosedLoop(load_helicopter("paper"), comparison_config(HORIZON))


def test_initial_state_matches(heliafc_traj: tuple[np.ndarray, np.ndarray]) -> None:
    _, X = heliafc_traj
    np.testing.assert_array_equal(_loop().X0[:13], X[0])


def test_solve_ivp_same_closed_loop(heliafc_traj: tuple[np.ndarray, np.ndarray]) -> None:
    t, X = heliafc_traj
    _, Y, _ = solve_ivp_response(_loop(), HORIZON, "DOP853", 1e-10, t_eval=t)
    err = np.max(np.abs(Y[:13].T - X))
    assert err < TOL, err
    # and the trajectory moves by much more than the tolerance (the test is not vacuous)
    assert np.max(np.abs(X[-1] - X[0])) > 1e-2


def test_python_control_same_closed_loop(heliafc_traj: tuple[np.ndarray, np.ndarray]) -> None:
    t, X = heliafc_traj
    loop = _loop()
    tt, Y = python_control_response(loop, HORIZON, "DOP853", 1e-9, timepts=t)
    np.testing.assert_allclose(tt, t)
    assert Y.shape[0] == loop.n
    err = np.max(np.abs(Y[:13].T - X))
    assert err < TOL, err


SAMPLED_HORIZON = 0.2  # s, 200 samples of the 1 kHz controller
# Max abs difference over the 13 plant states at all 201 sample times. heliafc's RK4 at
# 1 ms deviates from a tight solution of the sampled loop by ~1e-10 over these 0.2 s,
# the alternatives at rtol 1e-9 by < 1e-12; the continuous-controller loop differs from
# the sampled one by ~0.1, and a sign or hold error by far more than TOL_SAMPLED.
TOL_SAMPLED = 1e-8


@pytest.fixture(scope="module")
def heliafc_sampled_traj() -> np.ndarray:
    h = load_helicopter("paper")
    r = simulate(h, dataclasses.replace(sampled_config(SAMPLED_HORIZON), record_every=1))
    assert r.status.value == "ok"
    assert r.state.shape == (201, 13)
    return np.asarray(r.state)


def _sampled_loop() -> SampledLoop:
    return SampledLoop(load_helicopter("paper"), sampled_config(SAMPLED_HORIZON))


def test_sampled_alternatives_same_closed_loop(heliafc_sampled_traj: np.ndarray) -> None:
    X = heliafc_sampled_traj
    loop = _sampled_loop()
    np.testing.assert_array_equal(loop.x0, X[0])
    t, Y, nfev = sampled_solve_ivp_response(loop, SAMPLED_HORIZON, "RK45", 1e-9)
    np.testing.assert_allclose(t, np.arange(201) * 1e-3)
    assert nfev >= 6 * 200  # restarted every sample: at least one RK45 step per sample
    err_ivp = np.max(np.abs(Y.T - X))
    assert err_ivp < TOL_SAMPLED, err_ivp
    _, Z = sampled_python_control_response(_sampled_loop(), SAMPLED_HORIZON, "RK45", 1e-9)
    err_pc = np.max(np.abs(Z.T - X))
    assert err_pc < TOL_SAMPLED, err_pc
    # not vacuous: the trajectory moves, and the continuous-controller loop is far away
    assert np.max(np.abs(X[-1] - X[0])) > 1e-2
    cont = simulate(load_helicopter("paper"),
                    dataclasses.replace(comparison_config(SAMPLED_HORIZON), record_every=1))  # fmt: skip
    assert np.max(np.abs(np.asarray(cont.state) - X)) > 1e3 * TOL_SAMPLED


def test_sampled_loop_needs_a_rate() -> None:
    with pytest.raises(ValueError, match="control_rate"):
        SampledLoop(load_helicopter("paper"), comparison_config(SAMPLED_HORIZON))


def test_rhs_matches_at_start() -> None:
    """The closed-loop derivative at t = 0: plant at rest with hover thrust, T_M' = 0."""
    loop = _loop()
    d = loop.rhs(0.0, loop.X0)
    assert d.shape == (loop.n,)
    assert np.all(np.isfinite(d))
    assert d[13] == 0.0  # T_M' starts at 0


def test_quick_bench_writes_json(tmp_path: Path) -> None:
    parser = argparse.ArgumentParser()
    add_bench_arguments(parser)
    out = tmp_path / "bench.json"
    args = parser.parse_args(
        ["--quick", "--out", str(out), "--no-progress", "--skip", "compile", "--markdown"]
    )
    assert main_bench(args) == 0
    res = json.loads(out.read_text())
    for key in ("machine", "date", "headline", "controllers", "batch", "alternatives"):
        assert key in res
    assert "compile" not in res
    assert res["headline"]["steps_per_s"] > 0
    assert res["alternatives"]["heliafc"]["error"] > 0
    assert set(res["alternatives"]["solve_ivp"]) == {"RK45", "DOP853"}
    assert res["plain_python"]["jit_disabled"] is True
    assert res["plain_python"]["sampled"]["final_state_diff_vs_compiled"] < 1e-9
    sm = res["sampled"]
    assert sm["plain_jit_disabled"] is True
    assert {(r["way"], r["blocks"]) for r in sm["rows"]} == {
        (w, b) for w in ("heliafc", "solve_ivp", "python_control") for b in ("compiled", "plain")
    }
    assert all(r["error"] < 1e-6 for r in sm["rows"])


def test_bad_workers_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_bench_arguments(parser)
    assert main_bench(parser.parse_args(["--workers", "0", "--no-progress"])) == 2
    assert "workers" in capsys.readouterr().err
