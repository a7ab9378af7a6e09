"""Benchmarks: the reference loops, the stage registry, the targets rule, the recorded blocks.

Tests named ``test_wiring_*`` compare the reference loops of the benchmark with
``simulate``: both sides call the same compiled building blocks, so they check
the wiring (how the blocks are connected, integrated and held) only. The
design-model test checks the continuous loop against the closed-form linear
error dynamics instead. ``test_quick_benchmark_run`` runs ``heliafc bench
--quick`` (a smoke run of several seconds; no timing is asserted).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.linalg import expm

from heliafc.control.gains import PAPER_K1_AXIS, PAPER_K2
from heliafc.experiments.bench import (
    STAGES,
    ClosedLoop,
    SampledLoop,
    add_arguments,
    command_line,
    comparison_config,
    headline_config,
    main_bench,
    python_control_response,
    sampled_config,
    sampled_python_control_response,
    sampled_solve_ivp_response,
    select_stages,
    solve_ivp_response,
)
from heliafc.experiments.bench.record import (
    TARGETS,
    Target,
    blocks,
    other_load,
    run_block,
    targets_block,
    verdict,
)
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.params import load_helicopter
from heliafc.sim.reference import ReferenceSine, circle, pack_reference, reference_at
from heliafc.sim.simulate import simulate
from heliafc.support.text import block_markers, read_block

H = load_helicopter("paper")
DOC = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"

HORIZON = 0.5  # s
N_OUT = 11  # compared at t = 0, 0.05, ..., 0.5 s
# Max abs difference over the 13 plant states at the 11 times. heliafc's RK4 at 1 ms
# deviates from a tight solution by ~7e-7 over these 0.5 s (the alternatives at the
# tolerances below by less); a different loop (a sign, a missing term) gives >= 1e-3.
TOL = 5e-6


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser


@pytest.fixture(scope="module")
def heliafc_traj() -> tuple[np.ndarray, np.ndarray]:
    cfg = comparison_config(HORIZON)
    n = round(HORIZON / cfg.dt)
    r = simulate(H, dataclasses.replace(cfg, record_every=n // (N_OUT - 1)))
    assert r.status.value == "ok"
    assert r.state.shape == (N_OUT, 13)
    return r.t, r.state


def _loop() -> ClosedLoop:
    return ClosedLoop(H, comparison_config(HORIZON))


def test_wiring_initial_state_matches_simulate(heliafc_traj: tuple[np.ndarray, np.ndarray]) -> None:
    _, X = heliafc_traj
    np.testing.assert_array_equal(_loop().X0[:13], X[0])


def test_wiring_solve_ivp_loop_matches_simulate(
    heliafc_traj: tuple[np.ndarray, np.ndarray],
) -> None:
    t, X = heliafc_traj
    _, Y, _ = solve_ivp_response(_loop(), HORIZON, "DOP853", 1e-10, t_eval=t)
    err = np.max(np.abs(Y[:13].T - X))
    assert err < TOL, err
    # and the trajectory moves by much more than the tolerance (the test is not vacuous)
    assert np.max(np.abs(X[-1] - X[0])) > 1e-2


def test_wiring_python_control_loop_matches_simulate(
    heliafc_traj: tuple[np.ndarray, np.ndarray],
) -> None:
    t, X = heliafc_traj
    loop = _loop()
    tt, Y = python_control_response(loop, HORIZON, "DOP853", 1e-9, timepts=t)
    np.testing.assert_allclose(tt, t)
    assert Y.shape[0] == loop.n
    err = np.max(np.abs(Y[:13].T - X))
    assert err < TOL, err


def test_continuous_loop_tracks_sines_as_the_linear_error_dynamics() -> None:
    """On the design model the feedback linearization is exact: with a moving reference the
    position error is e1'''' = K1 x and the yaw error e2'' = K2 x (Eq. 20-21), from the
    initial error including -p_d', -p_d'', -p_d''' at t = 0; solve_ivp on the reference
    loop must follow the matrix exponential (independent of simulate)."""
    sines = (*circle(radius=2.0, period=12.0), ReferenceSine("yaw", 0.4, 0.5, -0.2))
    T = 3.0
    cfg = dataclasses.replace(
        comparison_config(T, "hinf"),
        plant="design",
        disturbances=(),
        initial_position=(0.5, -0.5, 0.2),
        initial_yaw=0.0,
        reference_sines=sines,
    )
    loop = ClosedLoop(H, cfg)
    t = np.linspace(0.0, T, 31)
    _, X, _ = solve_ivp_response(loop, T, "DOP853", 1e-11, t_eval=t)
    base, table = pack_reference(cfg.reference_position, cfg.reference_yaw, sines)
    refs = np.zeros((t.size, 18))
    for i, ti in enumerate(t):
        reference_at(base, table, ti, refs[i])
    A4 = np.diag(np.ones(3), 1)
    A4[3, :] = PAPER_K1_AXIS[0]
    A2 = np.array([[0.0, 1.0], PAPER_K2[0]])
    r0 = refs[0]
    for ax in range(3):
        x0 = [cfg.initial_position[ax] - r0[ax], -r0[4 + ax], -r0[8 + ax], -r0[12 + ax]]
        e = np.array([(expm(A4 * ti) @ x0)[0] for ti in t])
        assert np.abs(X[ax] - refs[:, ax] - e).max() < 1e-6
    R = np.zeros((3, 3))
    yaw = []
    for i in range(t.size):
        quat_to_rot(np.ascontiguousarray(X[6:10, i]), R)
        yaw.append(euler_from_rot(R)[2])
    e2 = np.array([(expm(A2 * ti) @ [cfg.initial_yaw - r0[3], -r0[7]])[0] for ti in t])
    yaw_err = (np.array(yaw) - refs[:, 3] + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(yaw_err - e2).max() < 1e-6
    assert np.abs(refs[:, 0] - refs[0, 0]).max() > 0.5  # the reference does move


GUSTS = (
    DisturbanceSpec("force_gust", 0.0, (10.0, 10.0, 10.0), tau=3.0),
    DisturbanceSpec("moment_gust", 0.0, (0.5, 0.5, 0.5), tau=1.0),
)


def test_wiring_gusts_sines_and_cutoffs_continuous_loop_matches_simulate() -> None:
    cfg = dataclasses.replace(
        comparison_config(HORIZON),
        disturbances=GUSTS,
        reference_sines=circle(radius=1.0, period=5.0),
        afc_cutoffs=(3.0, 8.0, 6.0),
        seed=7,
        record_every=50,
    )
    r = simulate(H, cfg)
    assert r.status.value == "ok"
    _, Y, _ = solve_ivp_response(ClosedLoop(H, cfg), HORIZON, "DOP853", 1e-10, t_eval=r.t)
    assert np.max(np.abs(Y[:13].T - r.state)) < TOL
    calm = simulate(H, dataclasses.replace(cfg, disturbances=()))
    assert np.max(np.abs(calm.state - r.state)) > 1e3 * TOL  # the gusts matter


SAMPLED_HORIZON = 0.2  # s, 200 samples of the 1 kHz controller
# Max abs difference over the 13 plant states at all 201 sample times. heliafc's RK4 at
# 1 ms deviates from a tight solution of the sampled loop by ~1e-10 over these 0.2 s,
# the alternatives at rtol 1e-9 by < 1e-12; the continuous-controller loop differs from
# the sampled one by ~0.1, and a sign or hold error by far more than TOL_SAMPLED.
TOL_SAMPLED = 1e-8


@pytest.fixture(scope="module")
def heliafc_sampled_traj() -> np.ndarray:
    r = simulate(H, dataclasses.replace(sampled_config(SAMPLED_HORIZON), record_every=1))
    assert r.status.value == "ok"
    assert r.state.shape == (201, 13)
    return np.asarray(r.state)


def _sampled_loop() -> SampledLoop:
    return SampledLoop(H, sampled_config(SAMPLED_HORIZON))


def test_wiring_sampled_alternatives_match_simulate(heliafc_sampled_traj: np.ndarray) -> None:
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
    cont = simulate(H, dataclasses.replace(comparison_config(SAMPLED_HORIZON), record_every=1))
    assert np.max(np.abs(np.asarray(cont.state) - X)) > 1e3 * TOL_SAMPLED


def test_wiring_sampled_loop_with_gusts_and_sines_matches_simulate() -> None:
    cfg = dataclasses.replace(
        sampled_config(SAMPLED_HORIZON),
        disturbances=GUSTS,
        reference_sines=(ReferenceSine("z", 0.5, 2.0, 0.3), ReferenceSine("yaw", 0.3, 1.0)),
        saturate=True,
        seed=3,
        record_every=1,
    )
    r = simulate(H, cfg)
    assert r.status.value == "ok"
    _, Y, _ = sampled_solve_ivp_response(SampledLoop(H, cfg), SAMPLED_HORIZON, "RK45", 1e-9)
    assert np.max(np.abs(Y.T - r.state)) < TOL_SAMPLED
    plain = simulate(H, dataclasses.replace(cfg, disturbances=(), reference_sines=()))
    assert np.max(np.abs(plain.state - r.state)) > 1e3 * TOL_SAMPLED


def test_reference_loops_refuse_noise_and_a_missing_rate() -> None:
    with pytest.raises(ValueError, match="accel_noise_variance must be 0"):
        ClosedLoop(H, headline_config(1.0))
    with pytest.raises(ValueError, match="control_rate"):
        SampledLoop(H, comparison_config(SAMPLED_HORIZON))


def test_rhs_at_start() -> None:
    """The closed-loop derivative at t = 0: plant at rest with hover thrust, T_M' = 0."""
    loop = _loop()
    d = loop.rhs(0.0, loop.X0)
    assert d.shape == (loop.n,)
    assert np.all(np.isfinite(d))
    assert d[13] == 0.0  # T_M' starts at 0


# -- stages and the command line ---------------------------------------------------------


def test_stage_selection() -> None:
    names = [s.name for s in STAGES]
    assert len(set(names)) == len(names) and len({s.key for s in STAGES}) == len(names)
    default = select_stages(None, None)
    assert "reproduce" not in default and "headline" in default
    assert select_stages(None, None, record_all=True) == names
    assert select_stages(["sampled", "headline"], ["headline"]) == ["sampled"]
    assert select_stages(None, ["compile"]) == [n for n in default if n != "compile"]


def test_command_line_names_the_options_that_shape_results() -> None:
    args = _parser().parse_args(
        ["--record", "docs/benchmarks.md", "--out", "results/b.json", "--no-progress"]
    )
    assert command_line(args) == "heliafc bench --record docs/benchmarks.md --out results/b.json"
    args = _parser().parse_args(["--quick", "--only", "sampled", "--workers", "3"])
    assert command_line(args) == "heliafc bench --quick --only sampled --workers 3"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--workers", "0"], "workers"),
        (["--only", "headline", "--skip", "headline"], "no stage"),
        (["--record", "/nonexistent-dir/bench.md"], "does not exist"),
    ],
)
def test_bad_options_exit_2_before_running(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main_bench(_parser().parse_args([*argv, "--no-progress"])) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


# -- the targets rule, on constructed results --------------------------------------------


def test_verdict_rule() -> None:
    assert verdict([0.18], 0.2, at_most=True) == "yes"
    assert verdict([0.2], 0.2, at_most=True) == "yes"
    assert verdict([0.18, 0.21], 0.2, at_most=True) == "no"
    assert verdict([150.0, 100.0], 100.0, at_most=False) == "yes"
    assert verdict([150.0, 99.9], 100.0, at_most=False) == "no"
    assert verdict([], 100.0, at_most=False) == "not measured"


def _constructed(quick: bool = False) -> dict[str, Any]:
    def row(way: str, blocks: str, ratio: float) -> dict[str, Any]:
        return {"way": way, "blocks": blocks, "ratio_vs_heliafc": ratio}

    return {
        "quick": quick,
        "plan": {"reproduce_args": []},
        "headline": {"wall_per_100_sim_s": 0.07},
        "heliafc_continuous": {"wall_per_sim_s": 0.0031},
        "sampled": {
            "rows": [
                row("heliafc", "compiled", 1.0),
                row("python_control", "compiled", 179.0),
                row("python_control", "compiled", 198.0),
                row("solve_ivp", "compiled", 62.0),
                row("python_control", "plain", 500.0),
                row("solve_ivp", "plain", 270.0),
            ]
        },
        "alternatives": {
            "solve_ivp": {
                "RK45": {"equal_accuracy": {"ratio_vs_heliafc": 6.0}},
                "DOP853": {"equal_accuracy": {"ratio_vs_heliafc": 3.0}},
            },
            "python_control": {
                "RK45": {"ratio_vs_heliafc": 43.0},
                "DOP853": {"ratio_vs_heliafc": 24.0},
            },
        },
        "plain_python": {
            "python_control/RK45": {"ratio_vs_heliafc": 609.0},
            "python_control/DOP853": {"ratio_vs_heliafc": 186.0},
            "solve_ivp/RK45": {"ratio_vs_heliafc": 73.0},
            "solve_ivp/DOP853": {"ratio_vs_heliafc": 37.0},
        },
    }


def test_targets_table_from_constructed_results() -> None:
    table = targets_block(_constructed())
    rows = {line.split(" | ")[0].lstrip("| "): line for line in table.splitlines()[2:] if line}
    headline = next(v for k, v in rows.items() if k.startswith("100 s paper"))
    assert headline.endswith("| 0.07 s | yes |")
    continuous = next(v for k, v in rows.items() if "controller continuous" in k)
    assert continuous.endswith("| 0.31 s | no |")
    pc = "at least 100x faster than python-control at equal accuracy: "
    assert rows[pc + "sampled 1 kHz loop (the paper's setting), compiled blocks"].endswith(
        "| 179-198x | yes |"
    )
    assert rows[pc + "continuous loop, compiled blocks"].endswith("| 24-43x | no |")
    assert rows[pc + "continuous loop, plain-Python blocks"].endswith("| 186-609x | yes |")
    ivp = "at least 100x faster than solve_ivp at equal accuracy: "
    assert rows[ivp + "sampled 1 kHz loop (the paper's setting), compiled blocks"].endswith(
        "| 62x | no |"
    )
    assert rows[ivp + "sampled 1 kHz loop, plain-Python blocks"].endswith("| 270x | yes |")
    cold = next(v for k, v in rows.items() if "cold start" in k)
    assert cold.endswith("| - | not measured |")  # no reproduce stage in these results
    res = _constructed()
    res["reproduce"] = {"cold_wall_s": 61.0}
    assert targets_block(res).count("| 61 s | no |") == 1
    quick = targets_block(_constructed(quick=True))
    assert "| yes |" not in quick and "| no |" not in quick
    assert "other load" not in targets_block(res)
    res["load_average"] = {"start": 2.0, "end": 2.0}
    assert "This run had other load" in targets_block(res)
    assert sum(len(t.rows(res)) for t in TARGETS) == 12
    mc = next(v for k, v in rows.items() if "--runs 10000" in k)
    assert mc.endswith("| - | not measured |")  # no campaign stage in these results
    res["campaign"] = {"projected_10000": {"workers": 2, "wall_s": 250.0}}
    assert targets_block(res).count("| 250 s | yes |") == 1
    res["campaign"] = {"projected_10000": {"workers": 1, "wall_s": 250.0}}
    assert targets_block(res).count("| 250 s |") == 0  # the target is on 2 workers


def test_target_rows_come_from_the_rule() -> None:
    t = Target("a made-up limit of 1 s", 1.0, True, "s", lambda res: [("x", res["v"])])
    assert targets_block({"quick": False, "v": [0.5, 1.5]}, [t]).splitlines()[2] == (
        "| a made-up limit of 1 s: x | 0.5-1.5 s | no |"
    )


def test_other_load_rule() -> None:
    assert other_load(0.6) and not other_load(0.2) and not other_load(None)
    res: dict[str, Any] = {
        "date": "2000-01-01 00:00 UTC",
        "quick": False,
        "machine": {
            "nproc": 2,
            "cpu": "cpu",
            "platform": "os",
            "python": "3",
            "numba": "0",
            "numpy": "2",
            "scipy": "1",
            "control": "0.10",
        },
        "provenance": {"heliafc": "0.1.0", "git": None},
        "stages": ["headline"],
        "wall_s": 12.0,
        "load_average": {"start": 1.5, "end": 2.0},
        "plan": {
            k: 1.0
            for k in (
                "headline_s",
                "repeat",
                "batch_runs",
                "batch_s",
                "workers",
                "cont_s",
                "acc_horizon",
                "pc_horizon",
                "plain_s",
                "plain_alt_s",
                "samp_s",
                "samp_pc_s",
                "samp_plain_s",
                "campaign_runs",
                "campaign_s",
                "campaign_machinery_runs",
            )
        },
    }
    assert "the machine had other load" in run_block(res)
    res["load_average"] = {"start": 0.1, "end": 1.0}
    assert "no other load at the start" in run_block(res)


def test_docs_have_every_generated_block() -> None:
    """docs/benchmarks.md holds a block for the run, each stage and the targets, each
    opened by the stamp line of a `heliafc bench --record` run."""
    names = ["bench: run", *(f"bench: {s.name}" for s in STAGES), "bench: targets"]
    text = DOC.read_text(encoding="utf-8")
    for name in names:
        begin, end = block_markers(name)
        assert text.count(begin) == 1 and text.count(end) == 1, name
        content = read_block(DOC, name)
        assert content is not None
        assert content.startswith("_Generated by `heliafc bench"), name
        assert "--record docs/benchmarks.md" in content.splitlines()[0], name


# -- a quick run end to end --------------------------------------------------------------


def test_quick_benchmark_run(tmp_path: Path) -> None:
    """``heliafc bench --quick --record`` into a copy of docs/benchmarks.md (several seconds:
    every stage but compile and reproduce, with short horizons). Structure only."""
    out, doc = tmp_path / "bench.json", tmp_path / "benchmarks.md"
    doc.write_text(DOC.read_text(encoding="utf-8"), encoding="utf-8")
    argv = ["--quick", "--out", str(out), "--no-progress", "--markdown", "--record", str(doc)]
    args = _parser().parse_args([*argv, "--skip", "compile", "--skip", "reproduce"])
    assert main_bench(args) == 0
    res = json.loads(out.read_text())
    for key in ("machine", "date", "headline", "controllers", "batch", "alternatives"):
        assert key in res
    assert "compile" not in res and "reproduce" not in res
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
    mc = res["campaign"]
    assert {(r["path"], r["workers"]) for r in mc["rows"]} == {
        (p, w) for p in ("per_run", "batched") for w in (1, 2)
    }
    for r in mc["rows"]:
        assert r["failed"] == 0 and r["simulations"] == 2 * mc["runs"] and r["wall_s"] > 0
    assert set(mc["setup"]) == {"hinf", "afc_hinf"}
    assert all(0 < s["prepare_share"] < 1 for s in mc["setup"].values())
    assert "projected_10000" not in mc  # quick runs are shorter than exp1
    assert mc["machinery"]["runs"] == 100 and mc["machinery"]["wall_s"] > 0
    # the record rewrote the blocks of the stages run, in place, and kept the others
    written = blocks(res)
    text = doc.read_text(encoding="utf-8")
    for name, content in written.items():
        assert text.count(block_markers(name)[0]) == 1, name  # rewritten in place
        got = read_block(doc, name)
        assert got is not None and got.startswith("_Generated by `heliafc bench --quick")
        assert got.split("\n", 2)[2] == content
    assert read_block(doc, "bench: compile") == read_block(DOC, "bench: compile")
    assert "not measured" in (read_block(doc, "bench: targets") or "")


def test_vectorization_report_is_passed_on_or_said_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    import heliafc.sim.batch as batch
    from heliafc.experiments.bench.campaign_stage import campaign_section, vectorization

    monkeypatch.delattr(batch, "vectorization_report", raising=False)
    missing = vectorization()
    assert missing == {
        "available": False,
        "reason": "heliafc.sim.batch has no vectorization_report",
    }
    row = {"function": "heliafc.sim.batch_lanes.lanes_full_bemt", "packed": 120, "scalar": 7}
    report = {"lanes": 8, "functions": [{**row, "vectorized": True}], "vectorized": True}
    monkeypatch.setattr(batch, "vectorization_report", lambda: report, raising=False)
    assert vectorization() == {"available": True, **report}
    setup = {"simulate": {"best_s": 1.0}, "prepare": {"best_s": 0.1}, "noise": {"best_s": 0.05}}
    res = {
        "campaign": {
            "scenario": "exp1",
            "runs": 4,
            "duration_s": 100.0,
            "controllers": ["hinf"],
            "vary": ["mass=10%"],
            "rows": [],
            "machinery": {"runs": 10, "workers": 2, "wall_s": 1.0, "per_run_ms": 100.0},
            "setup": {
                "hinf": {**setup, "noise_rows": 10, "prepare_share": 0.1, "noise_share": 0.05}
            },
            "vectorization": vectorization(),
        }
    }
    text = "\n".join(campaign_section(res))
    assert "| heliafc.sim.batch_lanes.lanes_full_bemt | 120 | 7 | True |" in text
    assert "every loop vectorized: True" in text
    res["campaign"]["vectorization"] = missing
    assert "not available: heliafc.sim.batch has no vectorization_report." in (
        "\n".join(campaign_section(res))
    )


def test_campaign_stage_times_a_set_up_that_draws_its_noise() -> None:
    """The set-up the campaign stage times draws the noise on every call, as a seed's first
    run does, instead of taking the table the repeat before kept."""
    from heliafc.experiments.bench.campaign_stage import _drawing
    from heliafc.params import load_helicopter
    from heliafc.sim import SimConfig
    from heliafc.sim.simulate import prepare

    H = load_helicopter("paper")
    cfg = SimConfig(duration=0.2, seed=77)
    kept = prepare(H, cfg, H)[0].noise
    assert prepare(H, cfg, H)[0].noise is kept  # a second run of the seed takes the table
    drawn = _drawing(prepare, H, cfg, H)()[0].noise
    assert drawn is not kept and np.array_equal(drawn, kept)
