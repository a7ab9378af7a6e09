"""The study and hypothesis tables are built from real runs (reduced grids here)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import heliafc.experiments.hypotheses as hyp
import heliafc.experiments.studies as st
from heliafc.params import load_helicopter
from heliafc.sim import simulate


def test_bandwidth_table_cells_are_simulations(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(st, "CUTOFFS", (5.0,))
    monkeypatch.setattr(st, "NOISE", (0.0,))
    table = st.bandwidth_table().splitlines()
    assert len(table) == 4  # header, rule, one cutoff, H-inf row
    cfg = dataclasses.replace(
        st._base("afc_hinf"), afc_cutoffs=(5.0, 10.0, 10.0), accel_noise_variance=0.0
    )
    e = simulate(load_helicopter("paper"), cfg).metrics["E_position_m"]
    assert f"{e:.4f} m" in table[2]


def test_hypotheses_score_and_block_update(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    paper = [hyp.PAPER_E[(e, c)][k] for e, c, k in hyp.CELLS]
    assert hyp.score(paper) == 0.0
    assert hyp.score([2.0 * p for p in paper]) == pytest.approx(0.30103, rel=1e-4)
    monkeypatch.setattr(hyp, "VARIANTS", (hyp.Variant("linear rotor", {"rotor": "linear"}),))
    doc = tmp_path / "r.md"
    doc.write_text(f"intro\n{hyp.BEGIN}\nold\n{hyp.END}\noutro\n")
    hyp.update(doc)
    text = doc.read_text()
    assert text.startswith("intro\n") and text.endswith("outro\n") and "old" not in text
    assert "| linear rotor |" in text and "| **paper, Tables 3-4** |" in text


def test_run_variant_keeps_the_nominal_design_model() -> None:
    """A truth-only change (a 19 N thrust offset) must be invisible to the controller: the
    H-infinity DC error appears; with the controller told, it would not."""
    nominal = load_helicopter("paper")
    v = hyp.Variant("t", {"rotor": "linear", "plant": "design"}, {"S_TM2": 39.8 + 19.0})
    e_pos = hyp.run_variant(v, nominal)[0]  # exp3 H-inf position
    told = hyp.Variant("t", {"rotor": "linear", "plant": "design"})
    assert e_pos > 2.0 * hyp.run_variant(told, nominal)[0]
