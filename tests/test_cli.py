"""The command line end to end: help, run on a short scenario, reproduce on a short run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from heliafc.cli.main import main


@pytest.mark.parametrize("command", ["run", "reproduce", "synth", "montecarlo", "bench"])
def test_help_on_each_subcommand(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([command, "--help"]) == 0
    assert "usage: heliafc" in capsys.readouterr().out


def test_top_level_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("run", "reproduce", "synth", "montecarlo", "bench"):
        assert command in out


def test_run_short_scenario_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scen = tmp_path / "short.toml"
    scen.write_text(
        'name = "short-sine-moment"\nduration = 1.5\n'
        '[[disturbances]]\ntype = "moment_sine"\nstart = 0.5\namplitude = [4.0, 4.0, 4.0]\n'
        "omega = 0.5\n"
    )
    out = tmp_path / "out"
    rc = main(["run", str(scen), "--out", str(out), "--no-progress"])
    printed = capsys.readouterr().out
    assert rc == 0
    assert "afc_hinf" in printed and "E pos" in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "short-sine-moment"
    assert set(summary["controllers"]) == {"hinf", "afc_hinf"}
    for name in ("timeseries.npz", "response.png", "inputs.png", "manifest.json"):
        assert (out / name).stat().st_size > 0


def test_out_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "file"
    f.write_text("x")
    rc = main(["run", "exp1", "--out", str(f), "--duration", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "not a directory" in err[0]


def test_subprocess_entry_point_bad_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = [1, 2\n")
    proc = subprocess.run(
        [sys.executable, "-m", "heliafc.cli", "run", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "invalid TOML" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_reproduce_quick(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rep"
    rc = main(
        [
            "reproduce",
            "--out",
            str(out),
            "--rotor",
            "linear",
            "--duration",
            "1",
            "--workers",
            "1",
            "--no-progress",
        ]
    )
    assert rc == 0
    assert "claim" in capsys.readouterr().out.lower()
    for name in ("tables.md", "tables.json", "report.md"):
        assert (out / name).stat().st_size > 0
    for k in range(5, 15):
        png = out / "linear" / f"fig{k:02d}.png"
        assert png.stat().st_size > 0, png
    tables = json.loads((out / "tables.json").read_text())
    rows = tables["rows"]
    assert len(rows) == 14
    assert {(r["experiment"], r["controller"], r["saturated"]) for r in rows} >= {
        ("exp3", "hinf", False),
        ("exp5", "afc_hinf", False),
        ("exp2", "afc_hinf", True),
    }
    exp3_h = next(r for r in rows if r["scenario"] == "exp3" and r["controller"] == "hinf")
    assert exp3_h["paper_E_position_m"] == 0.1872 and exp3_h["paper_E_yaw_rad"] == 0.0066
    assert isinstance(exp3_h["E_position_m"], float)
    exp1 = next(r for r in rows if r["scenario"] == "exp1")
    assert exp1["paper_E_position_m"] is None
    report = (out / "report.md").read_text()
    assert "Quick run" in report and "reproduced" in report
    assert len(tables["claims"]) == 7


def test_bad_run_override_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    rc = main(["run", "exp1", "--out", str(out), "--duration", "1e12"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith("heliafc run: error: --duration 1e+12: ") and "'duration'" in err[0]
    rc = main(["run", "exp1", "--out", str(out), "--duration", "1.0005", "--seed", "3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "--duration 1.0005: " in err[0], err
    rc = main(["run", "exp1", "--out", str(out), "--duration", "1", "--seed", str(2**63)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"--seed {2**63}: " in err[0], err
    assert not out.exists()


def test_bad_reproduce_duration_names_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "rep"
    rc = main(["reproduce", "--out", str(out), "--duration", "1.0005", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert "error: --duration 1.0005: " in err[0] and "simulation.dt" in err[0]
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "exp1", "--out", "x", "--duration", "0"], "must be a finite number > 0, got '0'"),
        (["run", "exp1", "--out", "x", "--duration", "abc"], "must be a number > 0, got 'abc'"),
        (
            ["run", "exp1", "--out", "x", "--duration", "inf"],
            "must be a finite number > 0, got 'inf'",
        ),
        (["run", "exp1", "--out", "x", "--seed", "-1"], "must be an integer >= 0, got '-1'"),
        (["run", "exp1", "--out", "x", "--seed", "1.5"], "must be an integer >= 0, got '1.5'"),
        (["reproduce", "--out", "x", "--workers", "0"], "must be an integer >= 1, got '0'"),
        (["synth", "--gamma", "nan"], "must be a finite number > 0, got 'nan'"),
    ],
)
def test_number_options(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(message), err


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ('{"K2": [true, 2]}', "K2 must hold numbers only, got true"),
        ('{"K1": [[1, 2, "3", 4]]}', 'K1 must hold numbers only, got "3"'),
        ('{"K2": [null, 2]}', "K2 must hold numbers only, got null"),
        ('{"K2": [-4, -3], "gamma": false}', "gamma must hold numbers only, got false"),
        ('{"K2": [-4, -3], "gamma": "2"}', 'gamma must hold numbers only, got "2"'),
    ],
)
def test_gain_file_with_non_numbers_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str
) -> None:
    from heliafc.control.gains import GainFileError, load_gains

    path = tmp_path / "g.json"
    path.write_text(text)
    with pytest.raises(GainFileError) as exc:
        load_gains(path)
    assert str(exc.value) == f"{path}: {needle}"
    assert main(["synth", "--verify", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and needle in err[0], err


def test_npz_gain_file_with_booleans_is_refused(tmp_path: Path) -> None:
    import numpy as np

    from heliafc.control.gains import GainFileError, load_gains

    path = tmp_path / "g.npz"
    np.savez(path, K2=np.array([True, False]))
    with pytest.raises(
        GainFileError, match=r"K2 must hold real numbers, got an array of dtype bool"
    ):
        load_gains(path)
    np.savez(path, K2=np.array([-4, -3]), gamma=1.0)  # integers are numbers
    assert load_gains(path).K2.tolist() == [[-4.0, -3.0]]
