"""Runs of scenarios: files written, summary keys and types, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from heliafc.experiments.runs import METRIC_KEYS, run_scenario
from heliafc.experiments.scenario import load_scenario
from heliafc.params import INPUT_NAMES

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
    for name in ("summary.json", "timeseries.npz", "response.png", "inputs.png", "manifest.json"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    for png in ("response.png", "inputs.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*.tmp")), "temporary files left behind"


def test_summary_keys_and_types(exp2_run: tuple[Path, dict]) -> None:
    out, returned = exp2_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary == returned
    assert set(summary["controllers"]) == {"hinf", "afc_hinf"}
    for entry in summary["controllers"].values():
        assert entry["status"] in ("ok", "diverged")
        if entry["status"] == "diverged":
            assert isinstance(entry["reason"], str) and isinstance(entry["time"], float)
        else:
            assert "reason" not in entry and "time" not in entry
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


@pytest.mark.slow
def test_full_length_paper_experiment_matches_recorded(tmp_path: Path) -> None:
    """Full 100 s exp3 and exp5 (Tables 3-4, bemt rotor, seed 0): E equal to the values
    recorded in docs/reproduction.md to 1e-6 relative (the runs are deterministic, so this is
    far tighter than the 5 % the issue asks for)."""
    from heliafc.experiments.record import recorded_values

    recorded = recorded_values(Path(__file__).parents[1] / "docs" / "reproduction.md")
    for exp in ("exp3", "exp5"):
        summary = run_scenario(load_scenario(exp), tmp_path / exp, progress=False)
        for ctrl in ("hinf", "afc_hinf"):
            ref = recorded[f"bemt/{exp}/{ctrl}"]
            got = summary["controllers"][ctrl]
            assert got["E_position_m"] == pytest.approx(ref["E_position_m"], rel=1e-6)
            assert got["E_yaw_rad"] == pytest.approx(ref["E_yaw_rad"], rel=1e-6)
