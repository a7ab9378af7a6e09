"""Monte Carlo campaigns: seeding, determinism, resume, extension, faults, Dask, command line.

Most tests use a cheap fake run function (tests/campaign_fakes.py, picklable)
instead of the real closed loop; one end-to-end test runs the real simulation
on a short scenario. Signals: test_campaign_signals.py; figures and the
recorded numbers: test_campaign_outputs.py.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from campaign_fakes import FakeSim
from heliafc.experiments.campaign import (
    CampaignError,
    VarySpec,
    add_montecarlo_arguments,
    draw_parameters,
    executors,
    inert_parameters,
    load_records,
    main_montecarlo,
    parse_vary,
    run_campaign,
    run_seed,
)
from heliafc.experiments.scenario import load_scenario
from heliafc.params import load_helicopter

RUNS = 12


@pytest.fixture(scope="module")
def scenario() -> Any:
    return load_scenario("exp1")


def _csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _campaign(scenario: Any, out: Path, **kw: Any) -> Any:
    kw.setdefault("run_fn", FakeSim())
    kw.setdefault("progress", False)
    kw.setdefault("vary", ["mass=10%", "Ixx=20%"])
    kw.setdefault("seed", 7)
    return run_campaign(scenario, kw.pop("runs", RUNS), out, **kw)


@pytest.fixture(scope="module")
def reference(scenario: Any, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An uninterrupted campaign on 2 worker processes; its runs.csv is the reference."""
    out = tmp_path_factory.mktemp("ref") / "camp"
    _campaign(scenario, out, workers=2)
    return out


# --- arguments and seeding ---------------------------------------------------


def test_parse_vary_accepts_names_and_aliases() -> None:
    assert parse_vary("mass=10%") == VarySpec("m", 0.1)
    assert parse_vary("Ixx=20%") == VarySpec("Ixx", 0.2)
    assert parse_vary(" S_TM1 = 5 % ") == VarySpec("S_TM1", 0.05)
    assert parse_vary("main_Omega=2.5%") == VarySpec("main_Omega", 0.025)
    assert str(parse_vary("tail_a=1e1%")) == "tail_a=10%"


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("mass", "expected NAME=PCT%"),
        ("mass=10", "expected NAME=PCT%"),
        ("mass=ten%", "expected NAME=PCT%"),
        ("mass=-5%", "expected NAME=PCT%"),
        ("wingspan=10%", "unknown parameter 'wingspan'"),
        ("mass=0%", "0 < PCT < 100"),
        ("mass=100%", "0 < PCT < 100"),
    ],
)
def test_parse_vary_rejects_with_one_line(text: str, needle: str) -> None:
    with pytest.raises(CampaignError) as info:
        parse_vary(text)
    msg = str(info.value)
    assert needle in msg and "\n" not in msg and repr(text) in msg


def test_seeds_are_spawned_and_independent_of_campaign_size() -> None:
    ss = np.random.SeedSequence(7).spawn(2)[0].spawn(5)
    assert [run_seed(7, i) for i in range(5)] == [
        int(c.generate_state(1, np.uint32)[0]) for c in ss
    ]
    assert len({run_seed(7, i) for i in range(1000)}) == 1000
    assert run_seed(7, 3) != run_seed(8, 3)


def test_draws_stay_within_ranges_and_do_not_depend_on_other_ranges() -> None:
    vary = [VarySpec("m", 0.1), VarySpec("Ixx", 0.2)]
    nominal = {"m": 8.0, "Ixx": 0.2}
    draws = np.array([list(draw_parameters(3, i, vary, nominal).values()) for i in range(2000)])
    assert np.all(draws[:, 0] >= 8.0 * 0.9) and np.all(draws[:, 0] < 8.0 * 1.1)
    assert np.all(draws[:, 1] >= 0.2 * 0.8) and np.all(draws[:, 1] < 0.2 * 1.2)
    # spread over the whole range, roughly uniform
    assert draws[:, 0].min() < 8.0 * 0.91 and draws[:, 0].max() > 8.0 * 1.09
    assert abs(np.mean(draws[:, 1]) - 0.2) < 0.005
    alone = [draw_parameters(3, i, vary[:1], nominal)["m"] for i in range(50)]
    assert alone == list(draws[:50, 0])


# --- determinism, outputs ---------------------------------------------------


def test_outputs_and_draws(reference: Path, scenario: Any) -> None:
    rows = _csv(reference / "runs.csv")
    assert [int(r["run"]) for r in rows] == list(range(RUNS))
    assert [int(r["seed"]) for r in rows] == [run_seed(7, i) for i in range(RUNS)]
    heli = load_helicopter("paper")
    for r in rows:
        m, ixx = float(r["m"]), float(r["Ixx"])
        assert heli.body.m * 0.9 <= m < heli.body.m * 1.1
        assert heli.body.Ixx * 0.8 <= ixx < heli.body.Ixx * 1.2
        for ctrl in scenario.controllers:  # every controller on the same draw
            assert r[f"{ctrl}.status"] == "ok"
            assert float(r[f"{ctrl}.mass_seen"]) == m
            assert float(r[f"{ctrl}.Ixx_seen"]) == ixx
            assert f"{ctrl}.inputs_min.theta_M" in r
    summary = json.loads((reference / "summary.json").read_text())
    for ctrl in scenario.controllers:
        entry = summary["controllers"][ctrl]
        assert entry["counts"] == {"ok": RUNS, "heading_lost": 0, "diverged": 0, "failed": 0}
        e = np.array([float(r[f"{ctrl}.E_position_m"]) for r in rows])
        assert entry["E_position_m"]["mean"] == pytest.approx(e.mean())
        assert entry["E_position_m"]["median"] == pytest.approx(np.median(e))
        assert entry["E_position_m"]["p95"] == pytest.approx(np.percentile(e, 95))
        assert entry["E_position_m"]["max"] == pytest.approx(e.max())
    assert "hinf vs afc_hinf" in summary["paired"] or "afc_hinf vs hinf" in summary["paired"]
    manifest = json.loads((reference / "campaign.json").read_text())
    assert manifest["runs"] == RUNS and manifest["seed"] == 7
    assert manifest["vary"] == ["m=10%", "Ixx=20%"]
    for name in ("E_boxplot.png", "position_error_envelope.png", "envelope.npz"):
        assert (reference / name).stat().st_size > 0
    env = np.load(reference / "envelope.npz")
    assert env["t"].shape == (201,) and int(env["afc_hinf.n"]) == RUNS


def test_same_seed_same_table_for_one_and_two_workers(
    reference: Path, scenario: Any, tmp_path: Path
) -> None:
    _campaign(scenario, tmp_path / "w1", workers=1)
    _campaign(scenario, tmp_path / "serial", executor="serial", chunk_size=5)
    ref = (reference / "runs.csv").read_bytes()
    assert (tmp_path / "w1" / "runs.csv").read_bytes() == ref
    assert (tmp_path / "serial" / "runs.csv").read_bytes() == ref
    assert (tmp_path / "w1" / "summary.json").read_bytes() == (
        reference / "summary.json"
    ).read_bytes()
    other = _campaign(scenario, tmp_path / "seed8", seed=8, executor="serial")
    assert other.files["csv"].read_bytes() != ref


# --- resume -----------------------------------------------------------------


def test_resume_after_interrupt_gives_the_same_table(
    reference: Path, scenario: Any, tmp_path: Path
) -> None:
    out = tmp_path / "camp"
    stop = FakeSim(interrupt=frozenset({run_seed(7, 5)}))
    with pytest.raises(KeyboardInterrupt):
        _campaign(scenario, out, workers=1, chunk_size=2, run_fn=stop)
    kept = load_records(out)
    assert 0 < len(kept) < RUNS and set(range(4)) <= set(kept)
    assert not (out / "runs.csv").exists()
    assert not list((out / "runs").glob(".*.tmp"))
    cs = _campaign(scenario, out, workers=2, resume=True)
    assert cs.new_runs == RUNS - len(kept)
    assert (out / "runs.csv").read_bytes() == (reference / "runs.csv").read_bytes()


def test_resume_after_lost_run_files(reference: Path, scenario: Any, tmp_path: Path) -> None:
    out = tmp_path / "camp"
    _campaign(scenario, out, executor="serial")
    for i in (0, 4, 11):
        (out / "runs" / f"run_{i:06d}.json").unlink()
    (out / "runs" / "run_000002.json").write_text("{truncated")  # unreadable: re-run
    (out / "runs.csv").unlink()
    calls = _campaign(scenario, out, workers=2, resume=True)
    assert calls.new_runs == 4
    assert (out / "runs.csv").read_bytes() == (reference / "runs.csv").read_bytes()
    again = _campaign(scenario, out, workers=2, resume=True)  # nothing left to do
    assert again.new_runs == 0


def test_resume_refuses_a_different_campaign(scenario: Any, tmp_path: Path) -> None:
    out = tmp_path / "camp"
    _campaign(scenario, out, executor="serial")
    with pytest.raises(CampaignError, match="already holds a campaign"):
        _campaign(scenario, out, executor="serial")
    with pytest.raises(CampaignError, match=r"different campaign \(seed: 7 there, 8 here\)"):
        _campaign(scenario, out, executor="serial", resume=True, seed=8)
    with pytest.raises(CampaignError, match="different campaign \\(vary"):
        _campaign(scenario, out, executor="serial", resume=True, vary=["mass=5%"])
    with pytest.raises(CampaignError, match="scenario content"):
        _campaign(scenario.replace(duration=50.0), out, executor="serial", resume=True)
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("x")
    with pytest.raises(CampaignError, match="not empty"):
        _campaign(scenario, tmp_path / "full", executor="serial")


# --- extension --------------------------------------------------------------


def _run_files(out: Path) -> dict[str, tuple[bytes, int]]:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in (out / "runs").iterdir()}


def test_extending_a_finished_campaign_gives_the_fresh_campaign(
    reference: Path, scenario: Any, tmp_path: Path
) -> None:
    """8 runs extended to 12 with the same seed and ranges: the table, the summary and every
    run file are those of a fresh 12-run campaign, and the 8 kept runs are not rewritten."""
    out = tmp_path / "camp"
    first = _campaign(scenario, out, runs=8, workers=2)
    rows8 = _csv(first.files["csv"])
    kept = _run_files(out)
    fresh = _run_files(reference)
    assert sorted(kept) == [f"run_{i:06d}.json" for i in range(8)]
    for name, (data, _) in kept.items():  # a run does not depend on the number of runs
        assert data == fresh[name][0], name
    cs = _campaign(scenario, out, workers=2, resume=True)
    assert cs.new_runs == RUNS - 8 and cs.runs == RUNS
    assert (out / "runs.csv").read_bytes() == (reference / "runs.csv").read_bytes()
    assert (out / "summary.json").read_bytes() == (reference / "summary.json").read_bytes()
    assert _csv(out / "runs.csv")[:8] == rows8
    after = _run_files(out)
    assert {name: after[name] for name in kept} == kept  # same bytes, never rewritten
    assert {name: data for name, (data, _) in after.items()} == {
        name: data for name, (data, _) in fresh.items()
    }
    manifest = json.loads((out / "campaign.json").read_text())
    assert manifest["runs"] == RUNS and manifest["trace_runs"] == RUNS
    assert [(e["from_runs"], e["to_runs"]) for e in manifest["extended"]] == [(8, RUNS)]


def test_extension_keeps_the_traced_runs_of_the_campaign(scenario: Any, tmp_path: Path) -> None:
    kw: dict[str, Any] = {"executor": "serial", "trace_runs": 5}
    _campaign(scenario, tmp_path / "fresh", **kw)
    _campaign(scenario, tmp_path / "ext", runs=8, **kw)
    _campaign(scenario, tmp_path / "ext", resume=True, **kw)
    assert (tmp_path / "ext" / "runs.csv").read_bytes() == (
        tmp_path / "fresh" / "runs.csv"
    ).read_bytes()
    env = np.load(tmp_path / "ext" / "envelope.npz")
    assert int(env["hinf.n"]) == 5
    with pytest.raises(CampaignError, match=r"different campaign \(trace_runs: 5 there, 6 here\)"):
        _campaign(scenario, tmp_path / "ext", runs=20, resume=True, executor="serial", trace_runs=6)


def test_shrinking_a_campaign_is_refused_with_one_line(
    scenario: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "c"
    _campaign(scenario, out, executor="serial")
    before = _run_files(out)
    with pytest.raises(CampaignError, match="cannot shrink; use --runs 12 or more") as info:
        _campaign(scenario, out, runs=8, executor="serial", resume=True)
    assert "\n" not in str(info.value)
    args = _args(runs=8, out=out, vary=["mass=10%", "Ixx=20%"], seed=7, resume=True)
    args.executor, args.no_progress = "serial", True
    assert main_montecarlo(args, run_fn=FakeSim()) == 2
    err = capsys.readouterr().err
    assert err.startswith("heliafc montecarlo: error: --runs 8: ") and err.count("\n") == 1
    assert _run_files(out) == before
    assert json.loads((out / "campaign.json").read_text())["runs"] == RUNS


# --- faults -----------------------------------------------------------------


def test_divergence_is_counted_and_not_fatal(scenario: Any, tmp_path: Path) -> None:
    bad = frozenset({run_seed(7, 2), run_seed(7, 9)})
    cs = _campaign(scenario, tmp_path / "c", workers=2, run_fn=FakeSim(diverge=bad))
    for ctrl in scenario.controllers:
        assert cs.counts[ctrl] == {"ok": RUNS - 2, "heading_lost": 0, "diverged": 2, "failed": 0}
    rows = _csv(cs.files["csv"])
    assert [r["hinf.status"] for r in rows].count("diverged") == 2
    assert rows[2]["hinf.reason"] == "attitude beyond 90 deg"
    # statistics are over ok runs only
    ok = [float(r["hinf.E_position_m"]) for r in rows if r["hinf.status"] == "ok"]
    assert cs.summary["controllers"]["hinf"]["E_position_m"]["max"] == pytest.approx(max(ok))


def test_crashing_worker_costs_only_its_runs(
    reference: Path, scenario: Any, tmp_path: Path
) -> None:
    flags = tmp_path / "flags"
    flags.mkdir()
    fake = FakeSim(
        crash=frozenset({run_seed(7, 3)}),
        crash_once=frozenset({run_seed(7, 8)}),
        flag_dir=str(flags),
    )
    cs = _campaign(scenario, tmp_path / "c", workers=2, chunk_size=3, run_fn=fake)
    rows = _csv(cs.files["csv"])
    ref = _csv(reference / "runs.csv")
    for i, (row, want) in enumerate(zip(rows, ref, strict=True)):
        if i == 3:  # crashed twice: failed, the draw still recorded
            assert row["hinf.status"] == row["afc_hinf.status"] == "failed"
            assert "died" in row["hinf.reason"]
            assert row["m"] == want["m"] and row["seed"] == want["seed"]
        else:  # run 8 crashed once and was retried; the rest never noticed
            assert row == want, i
    assert (flags / f"crashed_{run_seed(7, 8)}").exists()
    for ctrl in scenario.controllers:
        assert cs.counts[ctrl] == {"ok": RUNS - 1, "heading_lost": 0, "diverged": 0, "failed": 1}


def test_exception_in_a_run_is_recorded_as_failed(scenario: Any, tmp_path: Path) -> None:
    def boom(helicopter: Any, config: Any) -> Any:
        raise RuntimeError("kernel exploded\nsecond line")

    cs = _campaign(scenario, tmp_path / "c", executor="serial", run_fn=boom)
    rows = _csv(cs.files["csv"])
    assert {r["hinf.status"] for r in rows} == {"failed"}
    assert rows[0]["hinf.reason"] == "RuntimeError: kernel exploded second line"
    assert cs.summary["controllers"]["hinf"]["E_position_m"]["mean"] is None


# --- Dask -------------------------------------------------------------------


def test_dask_local_cluster_gives_the_same_table(
    reference: Path, scenario: Any, tmp_path: Path
) -> None:
    import distributed  # a dev dependency: missing it is a failure, not a skip

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        cs = _campaign(
            scenario,
            tmp_path / "dask",
            executor="dask",
            scheduler=cluster.scheduler_address,
            chunk_size=3,
        )
    assert cs.files["csv"].read_bytes() == (reference / "runs.csv").read_bytes()


def test_unreachable_scheduler_leaves_out_untouched(
    scenario: Any,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import socket

    with socket.socket() as sock:  # a port that was free a moment ago: nothing listens there
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    monkeypatch.setattr(executors, "SCHEDULER_TIMEOUT_S", 2.0)
    out = tmp_path / "c"
    with pytest.raises(CampaignError, match=f"--scheduler {address}: cannot connect"):
        _campaign(scenario, out, executor="dask", scheduler=address)
    assert not out.exists()
    args = _args(runs=3, out=out, scheduler=address, no_progress=True)
    assert main_montecarlo(args, run_fn=FakeSim()) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--scheduler" in err
    assert not out.exists()
    out.mkdir()  # an existing empty directory stays empty
    assert main_montecarlo(args, run_fn=FakeSim()) == 2
    assert list(out.iterdir()) == []


# --- command line -----------------------------------------------------------


def _args(**kw: Any) -> argparse.Namespace:
    parser = add_montecarlo_arguments(argparse.ArgumentParser(prog="heliafc montecarlo"))
    argv = [kw.pop("scenario", "exp1")]
    for k, v in kw.items():
        flag = "--" + k.replace("_", "-")
        for item in v if isinstance(v, list) else [v]:
            argv += [flag] if item is True else [flag, str(item)]
    return parser.parse_args(argv)


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"runs": 0}, "--runs must be an integer >= 1, got 0"),
        ({"runs": 3, "vary": ["wingspan=10%"]}, "unknown parameter 'wingspan'"),
        ({"runs": 3, "vary": ["mass=10"]}, "expected NAME=PCT%"),
        ({"runs": 3, "vary": ["mass=10%", "m=5%"]}, "more than once"),
        ({"runs": 3, "scenario": "no-such-scenario"}, "no-such-scenario"),
        ({"runs": 3, "workers": 0}, "--workers"),
        ({"runs": 3, "executor": "process", "scheduler": "tcp://x:1"}, "--scheduler"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(
    kw: dict[str, Any], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = _args(out=tmp_path / "c", no_progress=True, **kw)
    assert main_montecarlo(args, run_fn=FakeSim()) == 2
    err = capsys.readouterr().err
    assert err.startswith("heliafc montecarlo: error: ") and needle in err
    assert err.count("\n") == 1


def test_cli_runs_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = _args(runs=4, out=tmp_path / "c", vary=["mass=10%"], executor="serial", no_progress=True)
    assert main_montecarlo(args, run_fn=FakeSim()) == 0
    out = capsys.readouterr().out
    assert "4 runs (4 new)" in out and "afc_hinf" in out
    assert main_montecarlo(args, run_fn=FakeSim()) == 2  # exists, no --resume
    assert "--resume" in capsys.readouterr().err
    args.resume = True
    assert main_montecarlo(args, run_fn=FakeSim()) == 0
    assert "4 runs (0 new)" in capsys.readouterr().out
    args.runs = 6  # extend
    assert main_montecarlo(args, run_fn=FakeSim()) == 0
    assert "6 runs (2 new)" in capsys.readouterr().out


def test_cli_interrupt_exits_130_and_keeps_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = _args(runs=4, out=tmp_path / "c", executor="serial", no_progress=True)
    fake = FakeSim(interrupt=frozenset({run_seed(0, 2)}))
    assert main_montecarlo(args, run_fn=fake) == 130
    assert "2 of 4 runs are saved" in capsys.readouterr().err
    assert sorted(load_records(tmp_path / "c")) == [0, 1]


# --- the real closed loop ---------------------------------------------------


def test_end_to_end_real_simulation(scenario: Any, tmp_path: Path) -> None:
    short = scenario.replace(duration=2.0)
    kw: dict[str, Any] = {"vary": ["mass=10%"], "seed": 1, "progress": False, "trace_runs": 2}
    a = run_campaign(short, 4, tmp_path / "a", workers=2, **kw)
    b = run_campaign(short, 4, tmp_path / "b", executor="serial", **kw)
    assert a.files["csv"].read_bytes() == b.files["csv"].read_bytes()
    rows = _csv(a.files["csv"])
    # On the bemt rotor H-infinity alone turns away from its heading (docs/reproduction.md).
    assert {r["afc_hinf.status"] for r in rows} == {"ok"}
    for ctrl in short.controllers:
        assert {r[f"{ctrl}.status"] for r in rows} <= {"ok", "heading_lost", "diverged"}
        assert all(float(r[f"{ctrl}.E_position_m"]) >= 0.0 for r in rows)


def test_varying_an_unused_S_constant_warns(tmp_path: Path, capsys: Any) -> None:
    """exp1 simulates the `bemt` rotor, which uses no S constant: a draw of S_TM1 changes
    nothing in the plant (the controller keeps the nominal), so the command says so."""
    args = _args(runs=2, out=tmp_path / "c", vary=["S_TM1=5%", "mass=5%"], no_progress=True)
    assert main_montecarlo(args, run_fn=FakeSim()) == 0
    err = capsys.readouterr().err
    assert "warning: --vary S_TM1 has no effect" in err and "mass" not in err
    linear = load_scenario("exp1").replace(rotor="linear")
    assert inert_parameters(linear, [parse_vary("S_TM1=5%")]) == []
