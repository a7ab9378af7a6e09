"""heliafc compare: metric definitions on constructed traces, the statistics, the verdict rule,
the command end to end on short scenarios, bad input, and the blocks of docs/baselines.md."""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from heliafc.cli.main import main
from heliafc.experiments.compare import metrics as M
from heliafc.experiments.compare import record
from heliafc.experiments.compare.paper_tables import render
from heliafc.experiments.compare.runner import BATCH_SEEDS, INDICES, Task, _tasks, run_task
from heliafc.experiments.compare.stats import aggregate, mean_ci
from heliafc.experiments.compare.verdict import THRESHOLD, verdict
from heliafc.experiments.reference_tables import same_text
from heliafc.experiments.scenario import load_scenario, scenario_path
from heliafc.params import INPUT_NAMES
from heliafc.support.text import read_block

DOC = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"
T975 = {1: 12.7062, 2: 4.3027}  # Student t quantiles 0.975 from a printed table


def _rows(t: np.ndarray, pos: np.ndarray, inputs: np.ndarray | None = None) -> SimpleNamespace:
    n = len(t)
    state = np.zeros((n, 13))
    state[:, 0:3] = pos
    return SimpleNamespace(
        t=t,
        state=state,
        reference=np.zeros((n, 4)),
        inputs=np.zeros((n, 4)) if inputs is None else inputs,
    )


# --- metric definitions, by hand ----------------------------------------------------------


def test_peak_position_error_is_the_largest_norm() -> None:
    rows = _rows(np.arange(3.0), np.array([[1.0, 0, 0], [3.0, -4.0, 0], [0, 0, 0.5]]))
    rows.reference[:, 0] = [0.0, 0.0, 0.5]  # p_d moves: the error is p - p_d
    err = M.position_error_norm(rows)
    assert err.tolist() == pytest.approx([1.0, 5.0, math.hypot(0.5, 0.5)])
    assert M.peak_position_error(err) == 5.0


def test_settling_time_is_the_first_sample_after_the_last_one_outside_the_band() -> None:
    t = np.arange(11.0)
    err = np.array([2.0, 1.5, 0.2, 0.05, 0.12, 0.04, 0.03, 0.02, 0.01, 0.0, 0.0])
    assert M.settling_time(t, err) == 5.0  # band max(0.05 * 2, 0.05) = 0.1: last out at t = 4
    assert M.settling_time(t, np.full(11, 0.01)) == 0.0  # never outside
    assert M.settling_time(t, np.r_[err[:-1], 0.5]) is None  # outside at the end
    small = np.array([0.4, 0.06, 0.049, 0.03, 0.0, 0, 0, 0, 0, 0, 0])  # band: the 5 cm floor
    assert M.settling_time(t, small) == 2.0


def test_input_rate_rms_per_input_and_overall() -> None:
    h, n = 0.01, 6
    u = np.zeros((n, 4))
    u[:, 0] = 0.01 * np.arange(n)  # a ramp of 1 rad/s
    u[:, 1] = 0.001 * (-1.0) ** np.arange(n)  # steps of 0.002 rad: 0.2 rad/s
    u[:, 2] = 0.3  # constant
    u[-1] = [9.0, 9.0, 9.0, 9.0]  # the last row repeats the held inputs: not read
    got = M.input_rate_rms(u, h)
    assert got["a1s"] == pytest.approx(1.0)
    assert got["b1s"] == pytest.approx(0.2)
    assert got["theta_M"] == 0.0 and got["theta_T"] == 0.0
    assert got["overall"] == pytest.approx(math.sqrt((1.0 + 0.04) / 4.0))
    assert all(math.isnan(v) for v in M.input_rate_rms(u[:2], h).values())


def test_time_saturated_counts_held_inputs_at_or_beyond_a_limit() -> None:
    h = 0.02
    lo, hi = np.full(4, -1.0), np.full(4, 1.0)
    u = np.zeros((8, 4))
    u[2, 0] = 1.0  # at the upper limit
    u[3, 0] = 1.0 - 1e-7  # within the tolerance
    u[4, 1] = 1.0 - 1e-3  # not at the limit
    u[5, 3] = -1.5  # beyond the lower limit (limits off)
    u[-1, 2] = 1.0  # the last row is not held
    assert M.time_saturated(u, lo, hi, h) == pytest.approx(3 * h)


# --- statistics ---------------------------------------------------------------------------


def test_mean_and_student_t_interval() -> None:
    got = mean_ci([1.0, 2.0, 3.0, None, math.nan])
    assert got["n"] == 3 and got["mean"] == 2.0
    assert got["ci95"] == pytest.approx(T975[2] * 1.0 / math.sqrt(3), rel=1e-4)
    assert mean_ci([0.335] * 5)["ci95"] == 0.0  # exactly, not a rounding error
    assert mean_ci([0.7]) == {"mean": 0.7, "ci95": None, "n": 1}
    assert mean_ci([None]) == {"mean": None, "ci95": None, "n": 0}


def test_aggregate_leaves_diverged_runs_out_and_counts_statuses() -> None:
    runs = [
        {"seed": 0, "status": "ok", "E_position_m": 1.0, "inputs_min": {"a1s": 0.1}},
        {"seed": 1, "status": "heading_lost", "E_position_m": 3.0, "inputs_min": {"a1s": 0.3}},
        {"seed": 2, "status": "diverged", "E_position_m": 500.0, "inputs_min": {"a1s": -9.0}},
    ]
    got = aggregate(runs)
    assert got["status_counts"] == {"ok": 1, "heading_lost": 1, "diverged": 1}
    assert got["E_position_m"]["mean"] == 2.0 and got["E_position_m"]["n"] == 2
    assert got["inputs_min"]["a1s"]["mean"] == pytest.approx(0.2)
    assert "seed" not in got


# --- the verdict rule ---------------------------------------------------------------------


def _runs(values: list[float], status: str = "ok") -> list[dict[str, Any]]:
    return [{"status": status, "E_position_m": v, "E_yaw_rad": v} for v in values]


@pytest.mark.parametrize(
    ("afc", "base", "outcome"),
    [
        ([0.1], [0.5], "better"),  # win
        ([0.5], [0.1], "worse"),  # loss
        ([1.0], [1.05], "tie"),  # under the threshold
        ([1.0], [THRESHOLD], "tie"),  # boundary: "more than" the factor
        ([1.0], [THRESHOLD + 1e-9], "better"),
        ([THRESHOLD], [1.0], "tie"),
        ([1.0, 1.0, 1.0], [0.2, 3.5, 2.6], "tie"),  # factor 2.1, paired interval holds 0
        ([1.0, 2.0, 3.0], [1.5, 2.6, 3.4], "better"),  # factor 1.25, every seed lower
        ([1.5, 2.6, 3.4], [1.0, 2.0, 3.0], "worse"),
    ],
)
def test_verdict_on_constructed_values(afc: list[float], base: list[float], outcome: str) -> None:
    v = verdict(_runs(afc), _runs(base), "E_position_m")
    assert v.outcome == outcome
    assert v.factor == pytest.approx(statistics.mean(base) / statistics.mean(afc))


def test_verdict_when_a_run_failed() -> None:
    ok, div, lost = _runs([1.0]), _runs([0.01], "diverged"), _runs([5.0], "heading_lost")
    assert verdict(div, ok, "E_position_m").text() == "worse (AFC diverged)"
    assert verdict(ok, div, "E_position_m").text() == "better (baseline diverged)"
    assert verdict(div, div, "E_yaw_rad").outcome == "n/a"
    # heading lost: a failure of the yaw index only; its position index is compared
    assert verdict(ok, lost, "E_yaw_rad").text() == "better (baseline heading lost)"
    assert verdict(ok, lost, "E_position_m").text() == "better x5"
    assert verdict(lost, _runs([5.0]), "E_position_m").outcome == "tie"
    # one failed seed of several decides
    assert verdict(_runs([1.0, 1.0]), [*_runs([9.0]), *div], "E_position_m").outcome == "better"
    with pytest.raises(ValueError, match="same number"):
        verdict(ok, _runs([1.0, 2.0]), "E_position_m")


# --- the command end to end ---------------------------------------------------------------


def _short_scenarios(tmp: Path) -> tuple[Path, Path]:
    exp1 = tmp / "exp1-short.toml"
    text = scenario_path("exp1").read_text()
    assert "duration = 100.0" in text
    exp1.write_text(text.replace("duration = 100.0", "duration = 2.0"))
    gust = tmp / "gust-short.toml"
    gust.write_text(
        'name = "gust-short"\nduration = 2.0\n[[disturbances]]\ntype = "force_gust"\n'
        "start = 0.0\namplitude = [10.0, 10.0, 10.0]\ntau = 0.5\n"
    )
    return exp1, gust


def test_compare_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from heliafc import load_helicopter, simulate

    exp1, gust = _short_scenarios(tmp_path)
    out = tmp_path / "cmp"
    argv = ["compare", str(exp1), str(gust), "--controllers", "hinf,afc_hinf"]
    rc = main([*argv, "--seeds", "2", "--workers", "1", "--out", str(out), "--no-progress"])
    assert rc == 0, capsys.readouterr().err
    assert "wrote" in capsys.readouterr().out
    for name in ("compare.json", "compare.md", "compare.png", "manifest.json"):
        assert (out / name).stat().st_size > 0
    doc = json.loads((out / "compare.json").read_text())
    assert doc["seeds"] == 2 and doc["controllers"] == ["hinf", "afc_hinf"]
    first, second = doc["scenarios"]
    base_seed = load_scenario(exp1).seed
    assert first["seeds"] == [base_seed, base_seed + 1]
    for entry in (first, second):
        for data in entry["controllers"].values():
            assert len(data["runs"]) == 2
            for run in data["runs"]:
                assert run["status"] in ("ok", "heading_lost", "diverged")
                for key in ("E_position_m", "E_yaw_rad", "peak_position_error_m"):
                    assert isinstance(run[key], float) and run[key] >= 0.0
                assert run["settling_time_s"] is None or isinstance(run["settling_time_s"], float)
                assert isinstance(run["time_saturated_s"], float) and run["time_saturated_s"] >= 0
                assert set(run["input_rate_rms"]) == {*INPUT_NAMES, "overall"}
                assert set(run["inputs_min"]) == set(INPUT_NAMES) == set(run["inputs_max"])
                assert run["peak_position_error_m"] >= run["final_position_error_m"]
            agg, e = data["aggregate"], [r["E_position_m"] for r in data["runs"]]
            if agg["status_counts"]["diverged"] == 0:
                assert agg["E_position_m"]["mean"] == pytest.approx(statistics.mean(e))
                half = T975[1] * abs(e[0] - e[1]) / 2.0
                assert agg["E_position_m"]["ci95"] == pytest.approx(half, rel=1e-4, abs=1e-15)
            assert sum(agg["status_counts"].values()) == 2
        assert set(entry["verdicts"]["hinf"]) == set(INDICES)
    # exp1 has noise only, which hinf does not read: its seeds agree exactly; AFC's do not
    assert first["controllers"]["hinf"]["aggregate"]["E_position_m"]["ci95"] == 0.0
    assert first["controllers"]["afc_hinf"]["aggregate"]["E_position_m"]["ci95"] > 0.0
    # the gusts follow the seed: hinf's runs differ there
    assert second["controllers"]["hinf"]["aggregate"]["E_position_m"]["ci95"] > 0.0
    # seed i is the scenario's seed + i: a direct simulation gives the same index
    sc = load_scenario(exp1).replace(seed=base_seed + 1)
    direct = simulate(load_helicopter("paper"), sc.sim_config("afc_hinf")).metrics
    assert first["controllers"]["afc_hinf"]["runs"][1]["E_position_m"] == direct["E_position_m"]
    md = (out / "compare.md").read_text()
    assert md.count("| controller | runs |") == 2 and "±" in md and "Verdict rule" in md
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["files"] == ["compare.json", "compare.md", "compare.png", "manifest.json"]
    assert manifest["version"] and "git_revision" in manifest and len(manifest["scenarios"]) == 2
    # parallel workers give the same runs
    out2 = tmp_path / "cmp2"
    rc = main([*argv, "--seeds", "2", "--workers", "2", "--out", str(out2), "--no-progress"])
    assert rc == 0
    again = json.loads((out2 / "compare.json").read_text())["scenarios"]
    assert [e["controllers"] for e in again] == [e["controllers"] for e in doc["scenarios"]]


def test_seeds_of_a_pair_go_in_blocks_that_cover_them_in_order() -> None:
    scen = [load_scenario("exp1"), load_scenario("exp3")]
    for seeds, workers in ((1, 2), (5, 2), (20, 2), (20, 1), (3, 8)):
        tasks = _tasks(scen, ["hinf", "afc_hinf"], seeds, workers)
        for i in range(2):
            for c in ("hinf", "afc_hinf"):
                blocks = [
                    t.seed_indices for t in tasks if (t.scenario_index, t.controller) == (i, c)
                ]
                assert [k for b in blocks for k in b] == list(range(seeds))
                assert all(1 <= len(b) <= BATCH_SEEDS for b in blocks)
        assert len(tasks) >= min(2 * workers, 4 * seeds)  # every worker gets work


def test_a_batch_of_seeds_gives_the_runs_of_each_seed_alone() -> None:
    short = load_scenario("gust").replace(duration=1.0)
    together = run_task(Task(0, short, "afc_hinf", (0, 1, 2)))
    alone = [run_task(Task(0, short, "afc_hinf", (k,)))[0] for k in (0, 1, 2)]
    assert together == alone
    assert [e["seed"] for e in together] == [short.seed + k for k in (0, 1, 2)]
    assert together[0]["E_position_m"] != together[1]["E_position_m"]  # the seeds differ


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        (
            ["exp1", "--controllers", "hinf,foo"],
            ["unknown controller 'foo'", "allowed:", "afc_hinf"],
        ),
        (["exp1", "--controllers", "hinf,hinf"], ["'hinf' is given twice", "allowed:"]),
        (["exp1", "--controllers", ","], ["no controller named", "allowed:"]),
        (["exp9", "--controllers", "hinf"], ["exp9", "not a shipped scenario", "exp1"]),
        (["exp1", "--seeds", "0"], ["--seeds", "from 1 to 1000, got '0'"]),
        (["exp1", "--seeds", "two"], ["--seeds", "got 'two'"]),
        (["exp1", "--seeds", "1001"], ["--seeds", "got '1001'"]),
        (["exp1", "--rotor", "magic"], ["--rotor", "'magic'", "bemt"]),
        (["exp1", "--workers", "0"], ["--workers", "got '0'"]),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], needles: list[str]
) -> None:
    out = tmp_path / "o"
    assert main(["compare", *argv, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("heliafc compare: error:"), err
    assert "Traceback" not in err[0]
    for needle in needles:
        assert needle in err[0], (needle, err[0])
    assert not out.exists()


def test_bad_scenario_and_out_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = -1.0\n")
    out = tmp_path / "o"
    assert main(["compare", str(bad), "--controllers", "hinf", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and "'duration'" in err[0], err
    assert not out.exists()
    out.mkdir()
    (out / "keep.txt").write_text("x")
    assert main(["compare", "exp1", "--controllers", "hinf", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not empty" in err[0] and "--overwrite" in err[0], err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert main(["compare", "exp1", "--out", str(out / "keep.txt")]) == 2
    assert "not a directory" in capsys.readouterr().err


# --- docs/baselines.md --------------------------------------------------------------------


def _entry(afc: dict[str, Any], base: dict[str, Any]) -> dict[str, Any]:
    return {
        "controllers": {"afc_hinf": {"runs": [afc]}, "hinf": {"runs": [base]}},
        "verdicts": {"hinf": {k: verdict([afc], [base], k).to_dict() for k in INDICES}},
    }


def test_paper_block_counts_the_verdicts_and_lists_what_afc_does_not_win() -> None:
    ok = {"status": "ok", "E_position_m": 0.1, "E_yaw_rad": 0.01}
    keyed = [
        ("bemt", "exp1", _entry(ok, {**ok, "E_position_m": 0.5, "E_yaw_rad": 0.0105})),
        ("bemt", "exp3", _entry(ok, {**ok, "status": "diverged", "time": 12.0})),
        ("linear", "exp1", _entry({**ok, "E_yaw_rad": 0.05}, {**ok, "status": "heading_lost"})),
    ]
    text = render(keyed, [load_scenario("exp1")], ("hinf", "afc_hinf"), "cmd")
    assert text.splitlines()[0].startswith("_Generated by `cmd`")
    rows = [line for line in text.splitlines() if line.startswith("| `hinf` |")]
    # position: better x5, better (baseline diverged), tie x1; yaw: tie, better, better
    assert rows == [
        "| `hinf` | E position | 2 | 1 | 0 | 0 | x5 to x5 | exp1 linear: tie x1 | none |",
        "| `hinf` | E yaw | 2 | 1 | 0 | 0 | - | exp1 bemt: tie x1.05 | none |",
    ]
    assert "diverged at 12.0 s" in text and "(heading lost)" in text
    assert "### Rotor model `bemt`" in text and "### Rotor model `linear`" in text
    worse = _entry({**ok, "E_position_m": 0.5}, ok)  # AFC 5 times higher
    text = render([("bemt", "exp2", worse)], [load_scenario("exp2")], ("afc_hinf", "hinf"), "c")
    assert "| `hinf` | E position | 0 | 0 | 1 | 0 | - | none | exp2 bemt: worse x0.2 |" in text


def test_report_block_goes_into_its_section(tmp_path: Path) -> None:
    doc = tmp_path / "b.md"
    doc.write_text("# Baselines\n\n## pid\n\nText.\n\n## pid_x\n\nOther.\n")
    assert record.write_report_block(doc, "pid", "REPORT 1")
    assert record.write_report_block(doc, "pid", "REPORT 2")  # rewritten in place
    text = doc.read_text()
    assert text.count("BEGIN GENERATED baseline: pid -->") == 1 and "REPORT 1" not in text
    assert text.index("Text.") < text.index("REPORT 2") < text.index("## pid_x")
    before = doc.read_text()
    assert not record.write_report_block(doc, "lqr", "R")
    assert doc.read_text() == before


def _without_stamp(block: str | None) -> str | None:
    return None if block is None else "\n".join(block.splitlines()[1:]).strip()


def test_generated_reference_blocks_of_baselines_md_are_current() -> None:
    """The bandwidths and the metric definitions as the code gives them now
    (``python -m heliafc.experiments.compare.record docs/baselines.md --reports-only``)."""
    got = _without_stamp(read_block(DOC, record.BANDWIDTH_BLOCK))
    assert got == _without_stamp(record.bandwidths_block())
    got = _without_stamp(read_block(DOC, record.DEFINITIONS_BLOCK))
    assert got == _without_stamp(record.definitions_block())


@pytest.mark.parametrize("name", sorted(record.design_reports()))
def test_design_report_block_is_current(name: str) -> None:
    """Every baseline's ``design_report()`` is in docs/baselines.md as the code gives it now
    (to round-off)."""
    block = read_block(DOC, f"baseline: {name}")
    assert block is not None, f"docs/baselines.md has no block 'baseline: {name}'"
    report = record.design_reports()[name]()
    # to round-off: the last bits, and residuals below 1e-10, depend on the CPU's BLAS
    fresh = record.report_block(name, report)
    assert same_text(_without_stamp(block), _without_stamp(fresh), rel=1e-9, abs_tol=1e-10)


def test_paper_block_exists() -> None:
    block = read_block(DOC, record.BLOCK)
    assert block is not None and block.startswith("_Generated by `")
    assert "### AFC against each baseline" in block


def test_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--help"]) == 0
    out = capsys.readouterr().out
    assert "usage: heliafc compare" in out and "--seeds" in out and "afc_hinf" in out
    assert main(["--help"]) == 0
    assert "compare" in capsys.readouterr().out
