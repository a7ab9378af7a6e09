"""`heliafc synth --save/--verify` and scenarios that name a gains file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from heliafc.cli.main import main
from heliafc.control.gains import PAPER_K1, load_gains
from heliafc.experiments.scenario import load_scenario
from heliafc.params import load_helicopter
from heliafc.sim import simulate

SCENARIO = """
name = "own-gains"
duration = 2.0
[initial]
position = [0.5, 0.0, 0.0]
[controllers]
names = ["hinf"]
gains = "{gains}"
"""


def test_synth_saves_gains_that_a_scenario_runs_with(tmp_path: Path, capsys) -> None:
    gains = tmp_path / "mine.json"
    assert main(["synth", "--save", str(gains)]) == 0
    out = capsys.readouterr().out
    assert "paper Eq. (66)-(67)" in out and "Theorem 1: PASS" in out
    saved = load_gains(gains)
    assert saved.K1.shape == (3, 12) and not np.allclose(saved.K1, PAPER_K1)
    # verifying a file prints its own section
    assert main(["synth", "--verify", str(gains)]) == 0
    assert f"== {gains}: synthesized" in capsys.readouterr().out
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(gains="mine.json"))  # relative to the scenario file
    sc = load_scenario(path)
    cfg = sc.sim_config("hinf")
    assert Path(cfg.gains) == gains.resolve()
    own = simulate(load_helicopter("paper"), cfg).metrics
    paper = simulate(load_helicopter("paper"), sc.replace(gains="paper").sim_config("hinf")).metrics
    assert own["E_position_m"] != pytest.approx(paper["E_position_m"], rel=1e-3)


def test_bad_gains_file_is_a_one_line_error(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"K1": [1, 2]}))
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(gains="bad.json"))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "controllers.gains" in err and len(err.splitlines()) == 1
    assert not out.exists()
    assert main(["synth", "--verify", str(bad)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
