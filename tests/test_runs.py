"""Runs of scenarios: files written, summary keys and types, determinism; the slow
regression test of the whole reproduction against docs/reproduction.md."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from heliafc.cli.main import main
from heliafc.experiments.runs import COLUMNS, METRIC_KEYS, RUN_FILES, run_scenario
from heliafc.experiments.scenario import load_scenario
from heliafc.params import INPUT_NAMES

DOC = Path(__file__).parents[1] / "docs" / "reproduction.md"

SHORT = 2.0  # s of simulated time


def _short(name: str, **changes: object):
    return load_scenario(name).replace(duration=SHORT, **changes)


@pytest.fixture(scope="module")
def exp2_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("exp2")
    # Step forces start at 20 s: move them into the short window.
    s = _short("exp2")
    s = s.replace(
        disturbances=tuple(
            type(d)(d.kind, 0.5 * (i + 1), d.amplitude) for i, d in enumerate(s.disturbances)
        )
    )
    return out, run_scenario(s, out, progress=False)


def test_files_written_and_non_empty(exp2_run: tuple[Path, dict]) -> None:
    out, _ = exp2_run
    for name in RUN_FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    for png in ("response.png", "inputs.png", "path3d.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*.tmp")), "temporary files left behind"


def test_summary_keys_and_types(exp2_run: tuple[Path, dict]) -> None:
    out, returned = exp2_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary == returned
    assert set(summary["controllers"]) == {"hinf", "afc_hinf"}
    for entry in summary["controllers"].values():
        assert entry["status"] in ("ok", "heading_lost", "diverged")
        if entry["status"] == "diverged":
            assert isinstance(entry["reason"], str) and isinstance(entry["time"], float)
        else:
            assert "reason" not in entry and "time" not in entry
        if entry["status"] == "heading_lost":
            assert entry["heading_lost_time_s"] > 0.0
        assert entry["max_abs_heading_error_rad"] >= 0.0
        for key in METRIC_KEYS:
            assert isinstance(entry[key], float) and entry[key] >= 0.0, key
        for key in ("inputs_min", "inputs_max"):
            assert set(entry[key]) == set(INPUT_NAMES)
            assert all(isinstance(v, float) for v in entry[key].values())
        for n in INPUT_NAMES:
            assert entry["inputs_min"][n] <= entry["inputs_max"][n]


def test_timeseries_contents(exp2_run: tuple[Path, dict]) -> None:
    out, _ = exp2_run
    with np.load(out / "timeseries.npz") as z:
        assert list(z["controllers"]) == ["hinf", "afc_hinf"]
        for c in ("hinf", "afc_hinf"):
            t = z[f"{c}_t"]
            n = len(t)
            assert n > 100 and t[0] == 0.0 and t[-1] == pytest.approx(SHORT)
            assert z[f"{c}_state"].shape == (n, 13)
            assert z[f"{c}_euler"].shape == (n, 3)
            assert z[f"{c}_inputs"].shape == (n, 4)
            assert z[f"{c}_reference"].shape == (n, 4)
            assert z[f"{c}_accel_measured"].shape == (n, 6)
        for name, columns in COLUMNS.items():
            assert list(z[f"{name}_columns"]) == [c for c, _ in columns]
            assert list(z[f"{name}_units"]) == [u for _, u in columns]
            assert len(columns) == (z[f"hinf_{name}"].shape + (1,))[1]


def test_timeseries_columns_are_the_simulators_names() -> None:
    """The column names of timeseries.npz, in order, are those of
    :meth:`heliafc.sim.Result.to_dict_of_arrays` (the simulator's own names)."""
    from heliafc.params import load_helicopter
    from heliafc.sim import simulate

    cfg = _short("exp1").replace(duration=0.01).sim_config("hinf")
    names = list(simulate(load_helicopter("paper"), cfg).to_dict_of_arrays())
    assert [c for cols in COLUMNS.values() for c, _ in cols] == names


def test_manifest(exp2_run: tuple[Path, dict]) -> None:
    out, _ = exp2_run
    m = json.loads((out / "manifest.json").read_text())
    assert m["seed"] == 0
    assert m["scenario"]["duration"] == SHORT
    assert m["scenario"]["controllers"]["names"] == ["hinf", "afc_hinf"]
    assert len(m["scenario"]["disturbances"]) == 3
    assert isinstance(m["version"], str) and m["version"]
    assert m["git_revision"] is None or isinstance(m["git_revision"], str)
    assert "summary.json" in m["files"]


def _metrics(tmp_path: Path, seed: int, tag: str) -> dict:
    s = _short("exp1", seed=seed).replace(controllers=("afc_hinf",))
    return run_scenario(s, tmp_path / tag, progress=False)["controllers"]["afc_hinf"]


def test_determinism_same_seed_identical_other_seed_differs(tmp_path: Path) -> None:
    a = _metrics(tmp_path, 0, "a")
    b = _metrics(tmp_path, 0, "b")
    c = _metrics(tmp_path, 1, "c")
    assert a == b
    assert a["E_position_m"] != c["E_position_m"]
    with (
        np.load(tmp_path / "a" / "timeseries.npz") as za,
        np.load(tmp_path / "b" / "timeseries.npz") as zb,
    ):
        np.testing.assert_array_equal(za["afc_hinf_state"], zb["afc_hinf_state"])
        np.testing.assert_array_equal(za["afc_hinf_accel_measured"], zb["afc_hinf_accel_measured"])


def test_saturated_run_respects_limits(tmp_path: Path) -> None:
    from heliafc.params import load_helicopter

    lim = load_helicopter("paper").limits
    summary = run_scenario(_short("exp2-sat"), tmp_path, progress=False)
    entry = summary["controllers"]["afc_hinf"]
    for n in INPUT_NAMES:
        lo, hi = getattr(lim, n)
        assert entry["inputs_min"][n] >= lo - 1e-12
        assert entry["inputs_max"][n] <= hi + 1e-12


def test_nothing_recorded_writes_no_figures_and_says_so(tmp_path: Path) -> None:
    out = tmp_path / "run"
    run_scenario(_short("exp1"), out, progress=False)  # a run with figures first
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        summary = run_scenario(_short("exp1", record_every=0), out, progress=False)
    skipped = {"timeseries.npz", "response.png", "inputs.png", "path3d.png"}
    assert set(summary["not_written"]) == skipped
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "summary.json"]
    m = json.loads((out / "manifest.json").read_text())
    assert m["files"] == ["summary.json", "manifest.json"] and set(m["not_written"]) == skipped
    assert isinstance(summary["controllers"]["afc_hinf"]["E_position_m"], float)


def test_run_refuses_a_non_empty_out_unless_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "run"
    args = ["run", "exp1", "--out", str(out), "--duration", "0.5", "--no-progress"]
    assert main(args) == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert set(before) == set(RUN_FILES)
    capsys.readouterr()

    def no_simulation(*a: Any, **k: Any) -> None:
        raise AssertionError("simulated before refusing")

    monkeypatch.setattr("heliafc.experiments.runs.simulate_controller", no_simulation)
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not empty" in err[0] and "--overwrite" in err[0]
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    monkeypatch.undo()
    assert main([*args, "--overwrite"]) == 0
    assert set(p.name for p in out.iterdir()) == set(RUN_FILES)


# ---------------------------------------------------------------------------
# The whole reproduction against docs/reproduction.md (slow: about 30 s on 2 workers)


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """One full ``heliafc reproduce`` (42 runs of 100 s), shared by the slow tests."""
    from heliafc.experiments.paper.report import reproduce

    out = tmp_path_factory.mktemp("reproduce")
    result = reproduce(out, workers=2, progress=False)
    result["out"] = out
    return result


def test_paper_jobs_record_every_step() -> None:
    """The steady and tilt statistics are taken over recorded rows: the reproduction's jobs
    record every step whatever the shipped scenarios' recording default."""
    from heliafc.experiments.paper.experiments import job_scenario, jobs_for

    assert {job_scenario(j).record_every for j in jobs_for(["linear"])} == {1}


@pytest.mark.slow
def test_every_recorded_index_matches(reproduction: dict[str, Any]) -> None:
    """All 84 recorded E values (42 runs x position, yaw) to 1e-6 relative (the runs are
    deterministic, so a change of model, controller or integrator shows here)."""
    from heliafc.experiments.paper.record import recorded_values

    recorded = recorded_values(DOC)
    assert sum(len(v) for v in recorded.values()) == 84
    got = {f"{r['rotor']}/{r['scenario']}/{r['controller']}": r for r in reproduction["rows"]}
    assert set(got) == set(recorded)
    off = [
        f"{label} {key}: recorded {ref[key]!r}, now {got[label][key]!r}"
        for label, ref in sorted(recorded.items())
        for key in ("E_position_m", "E_yaw_rad")
        if got[label][key] != pytest.approx(ref[key], rel=1e-6)
    ]
    assert not off, "\n".join(off)


@pytest.mark.slow
def test_recorded_section_is_current(reproduction: dict[str, Any]) -> None:
    """The generated section of docs/reproduction.md (tables, steady errors, claims with
    their rules) is what this run renders, apart from its stamp line and the last bits."""
    from heliafc.experiments.paper.record import BLOCK, render
    from heliafc.experiments.reference_tables import same_text
    from heliafc.support.text import read_block

    tables = json.loads((reproduction["out"] / "tables.json").read_text())
    recorded = read_block(DOC, BLOCK)
    assert recorded is not None
    fresh = render(tables)
    # equal to 1e-12: the last bit of a run depends on the CPU (the LAPACK and libm kernels
    # numpy and glibc pick for it: 1 ulp of one index moved between two machines)
    assert same_text(recorded, fresh, rel=1e-12), "run `make record`"


@pytest.mark.slow
def test_report_links_each_failed_claim(reproduction: dict[str, Any]) -> None:
    """Each "not reproduced" verdict of report.md links to its section of
    docs/reproduction.md (the anchors exist: tests/test_claims.py), rule beside it."""
    import re

    out = reproduction["out"]
    report = (out / "report.md").read_text()
    links = re.findall(r"\*\*not reproduced\*\* \(\[why\]\(([^)#]+)#([^)]+)\)\)", report)
    failed = [c for c in reproduction["claims"] if c["verdict"] == "not reproduced"]
    assert failed and len(links) == len(failed)
    assert {a for _, a in links} == {c["anchor"] for c in failed}
    for path, _ in links:
        assert (out / path).resolve() == DOC.resolve()
    for c in failed:
        assert c["rule"].replace("|", "\\|") in report


def test_run_uses_and_records_the_design_model(tmp_path: Path) -> None:
    """A heavier simulated helicopter with the controller designed on the nominal one
    (``[controllers] design = "paper"``) is a model error: H-inf's error grows."""
    from importlib import resources

    paper = resources.files("heliafc") / "data" / "paper.toml"
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(paper.read_text().replace("m = 9.5 ", "m = 11.5 ", 1))
    s = load_scenario("exp1").replace(
        duration=10.0, rotor="linear", helicopter=str(heavy), controllers=("hinf",), record_every=0
    )
    told = run_scenario(s, tmp_path / "told", progress=False)
    untold = run_scenario(s.replace(design="paper"), tmp_path / "untold", progress=False)
    assert (told["design"], untold["design"]) == ("simulated", "paper")
    e_told = told["controllers"]["hinf"]["E_position_m"]
    assert untold["controllers"]["hinf"]["E_position_m"] > 1.5 * e_told
