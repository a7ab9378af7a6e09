"""The verdict rules of the paper's claims, on constructed rows: pass, fail, not
applicable and at the boundary; the run statistics they read; the rule text."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from heliafc.experiments.paper import claims as cl
from heliafc.experiments.paper.stats import steady_stats, tilt_stats
from heliafc.experiments.paper.tables import claims_md

DOC = Path(__file__).parents[1] / "docs" / "reproduction.md"
BY_KEY = {c.key: c for c in cl.CLAIMS}


def row(
    scenario: str,
    controller: str,
    *,
    status: str = "ok",
    E: tuple[float, float] = (1.0, 1.0),
    rotor: str = "r",
    **steady: float,
) -> dict[str, Any]:
    return {
        "rotor": rotor,
        "scenario": scenario,
        "controller": controller,
        "status": status,
        "time": 12.5,
        "E_position_m": E[0],
        "E_yaw_rad": E[1],
        "steady": steady,
    }


def verdict(key: str, rows: list[dict]) -> dict[str, Any]:
    return BY_KEY[key].check(rows, "r")


# ---------------------------------------------------------------------------
# Steady-error claims (experiments 1, 2, 4)


def _steady(h: tuple[float, float], a: tuple[float, float], **kw: Any) -> dict[str, Any]:
    rows = [
        row("exp1", "hinf", ss_position_m=h[0], ss_yaw_rad=h[1]),
        row("exp1", "afc_hinf", ss_position_m=a[0], ss_yaw_rad=a[1], **kw),
    ]
    return verdict("steady-exp1", rows)


def test_steady_pass_fail_and_boundary() -> None:
    assert _steady((0.5, 0.5), (0.05, 0.05))["verdict"] == "reproduced"
    assert _steady((0.5, 0.5), (0.05, 0.2))["verdict"] == "not reproduced"  # yaw kept
    # AFC must be strictly below 20 % of H-inf's: exactly 20 % fails.
    assert _steady((0.5, 0.5), (0.2 * 0.5, 0.0))["verdict"] == "not reproduced"
    assert _steady((0.5, 0.5), (np.nextafter(0.1, 0.0), 0.0))["verdict"] == "reproduced"


def test_steady_only_where_hinf_leaves_an_error() -> None:
    # Yaw at exactly 0.01 rad is not a steady error (strict >): only position is judged.
    assert _steady((0.5, 0.01), (0.05, 0.009))["verdict"] == "reproduced"
    v = _steady((0.01, 0.01), (0.05, 0.05))
    assert v["verdict"] == "not reproduced" and "leaves no steady error" in v["measured"]


def test_steady_not_applicable_when_a_run_diverged_or_is_missing() -> None:
    rows = [row("exp1", "hinf", status="diverged"), row("exp1", "afc_hinf")]
    assert verdict("steady-exp1", rows)["verdict"] == "n/a"
    assert verdict("steady-exp1", rows[1:])["verdict"] == "n/a"


# ---------------------------------------------------------------------------
# Ratio claims (Tables 3 and 4)


def _ratio(key: str, exp: str, pos: float, yaw: float) -> str:
    rows = [row(exp, "hinf", E=(pos, yaw)), row(exp, "afc_hinf", E=(1.0, 1.0))]
    return str(verdict(key, rows)["verdict"])


def test_exp3_bounds_inclusive() -> None:
    assert _ratio("exp3", "exp3", 3.0, 0.5) == "reproduced"
    assert _ratio("exp3", "exp3", 3.0, 2.0) == "reproduced"
    assert _ratio("exp3", "exp3", np.nextafter(3.0, 0.0), 1.0) == "not reproduced"
    assert _ratio("exp3", "exp3", 6.8, np.nextafter(2.0, 3.0)) == "not reproduced"
    assert _ratio("exp3", "exp3", 6.8, np.nextafter(0.5, 0.0)) == "not reproduced"


def test_exp5_passes_at_half_the_papers_ratios() -> None:
    claim = BY_KEY["exp5"]
    assert isinstance(claim, cl.RatioClaim)
    assert (claim.position.lo, claim.yaw.lo) == (2.25, 8.9)
    assert _ratio("exp5", "exp5", 2.25, 8.9) == "reproduced"
    assert _ratio("exp5", "exp5", np.nextafter(2.25, 0.0), 17.8) == "not reproduced"
    assert _ratio("exp5", "exp5", 4.5, np.nextafter(8.9, 0.0)) == "not reproduced"
    assert "at least 50 % of the paper's 4.5x and 17.8x" in claim.rule()


def test_ratio_not_finite_and_not_applicable() -> None:
    rows = [row("exp3", "hinf", E=(3.0, 1.0)), row("exp3", "afc_hinf", E=(1.0, 0.0))]
    assert verdict("exp3", rows)["verdict"] == "not reproduced"  # yaw ratio x/0 is nan
    rows[1]["status"] = "diverged"
    assert verdict("exp3", rows)["verdict"] == "n/a"


# ---------------------------------------------------------------------------
# Tilt claim (experiment 2) and saturation claim (Figs. 11-14)


def _tilt(roll: float, pitch: float, status: str = "ok") -> str:
    rows = [
        row("exp2", c, status=status, tilt_abs_roll_rad=roll, tilt_abs_pitch_rad=pitch)
        for c in ("hinf", "afc_hinf")
    ]
    return str(verdict("tilt", rows)["verdict"])


def test_tilt_bounds() -> None:
    assert _tilt(0.35, 0.65) == "reproduced"
    assert _tilt(np.nextafter(0.35, 0.0), 0.5) == "not reproduced"
    assert _tilt(0.5, np.nextafter(0.65, 1.0)) == "not reproduced"
    assert _tilt(math.nan, 0.5) == "not reproduced"  # the run does not cover the window
    assert _tilt(0.5, 0.5, status="diverged") == "n/a"


def _sat_rows(sp: float, up: float = 0.5, sy: float = 0.0, uy: float = 0.0) -> list[dict]:
    stats = {"at_limit_fraction": 0.0, "at_limit_fraction_run": 0.001}
    rows = []
    for exp in ("exp2", "exp3", "exp4", "exp5"):
        rows.append(row(exp, "afc_hinf", ss_position_m=up, ss_yaw_rad=uy, **stats))
        rows.append(row(f"{exp}-sat", "afc_hinf", ss_position_m=sp, ss_yaw_rad=sy, **stats))
    return rows


def test_saturation_boundary_and_fail() -> None:
    assert verdict("saturation", _sat_rows(2.0 * 0.5 + 0.01))["verdict"] == "reproduced"
    over = np.nextafter(2.0 * 0.5 + 0.01, 2.0)
    assert verdict("saturation", _sat_rows(over))["verdict"] == "not reproduced"
    yaw_over = np.nextafter(0.01, 1.0)
    assert verdict("saturation", _sat_rows(0.5, sy=yaw_over))["verdict"] == "not reproduced"


def test_saturation_diverged_and_missing() -> None:
    rows = _sat_rows(0.5)
    rows[1]["status"] = "diverged"  # exp2-sat
    v = verdict("saturation", rows)
    assert v["verdict"] == "not reproduced" and "exp2: diverged at 12.50 s" in v["measured"]
    rows = [r for r in _sat_rows(0.5) if r["scenario"] != "exp4"]
    assert verdict("saturation", rows)["verdict"] == "n/a"  # unsaturated exp4 missing
    rows = _sat_rows(0.5)
    rows[0]["status"] = "diverged"  # unsaturated exp2
    assert verdict("saturation", rows)["verdict"] == "n/a"


# ---------------------------------------------------------------------------
# Statistics of a run


def _trace(n: int = 2001, duration: float = 20.0) -> SimpleNamespace:
    t = np.linspace(0.0, duration, n)
    state = np.zeros((n, 13))
    state[:, 0:3] = [0.3, 0.4, 0.0]  # |position error| 0.5 m
    euler = np.zeros((n, 3))
    euler[:, 0], euler[:, 1], euler[:, 2] = 0.2, -0.4, math.pi - 0.05
    reference = np.zeros((n, 4))
    reference[:, 3] = -math.pi + 0.05  # yaw error wraps to -0.1 rad
    inputs = np.zeros((n, 4))
    inputs[:100, 0] = 0.26  # at the upper a1s limit for the first 100 samples
    return SimpleNamespace(
        status="ok", t=t, state=state, euler=euler, inputs=inputs, reference=reference
    )


def test_steady_stats_on_a_constructed_trace() -> None:
    lo, hi = np.full(4, -0.26), np.full(4, 0.26)
    s = steady_stats(_trace(), 10.0, (lo, hi))
    assert s["ss_position_m"] == pytest.approx(0.5)
    assert s["ss_yaw_rad"] == pytest.approx(0.1)
    assert s["ss_abs_roll_rad"] == pytest.approx(0.2)
    assert s["ss_abs_pitch_rad"] == pytest.approx(0.4)
    assert s["at_limit_fraction"] == 0.0
    assert s["at_limit_fraction_run"] == pytest.approx(100 / 2001)
    diverged = _trace()
    diverged.status = "diverged"
    assert all(math.isnan(v) for v in steady_stats(diverged, 10.0, (lo, hi)).values())


def test_tilt_stats_window() -> None:
    tr = _trace(n=7001, duration=70.0)
    tr.euler[(tr.t >= 50.0) & (tr.t < 60.0), 0] = 0.45
    s = tilt_stats(tr, (50.0, 60.0))
    assert s == {"tilt_abs_roll_rad": pytest.approx(0.45), "tilt_abs_pitch_rad": pytest.approx(0.4)}
    assert all(math.isnan(v) for v in tilt_stats(_trace(), (50.0, 60.0)).values())


# ---------------------------------------------------------------------------
# Rule text: from the same object the verdict came from


def test_rule_text_follows_the_numbers_evaluated() -> None:
    strict = dataclasses.replace(BY_KEY["exp5"], position=cl.Bound(lo=4.5))
    assert "E_pos(H-inf)/E_pos(AFC) >= 4.5 " in strict.rule()
    rows = [row("exp5", "hinf", E=(3.0, 20.0)), row("exp5", "afc_hinf")]
    assert strict.check(rows, "r")["verdict"] == "not reproduced"
    assert BY_KEY["exp5"].check(rows, "r")["verdict"] == "reproduced"
    loose = dataclasses.replace(BY_KEY["steady-exp1"], removed=0.5)
    assert "below 50 % of H-inf's" in loose.rule()
    assert cl.TILT.rule().startswith("mean |roll| and mean |pitch| over 50-60 s")


def test_claims_table_shows_rule_beside_verdict_and_links_failures() -> None:
    rows = [row("exp3", "hinf", E=(1.0, 1.0)), row("exp3", "afc_hinf")]
    verdicts = [BY_KEY["exp3"].check(rows, "r")]
    text = claims_md(verdicts, lambda anchor: f"doc.md#{anchor}")
    line = next(ln for ln in text.splitlines() if ln.startswith("| Exp. 3"))
    assert BY_KEY["exp3"].rule() in line
    assert f"**not reproduced** ([why](doc.md#{BY_KEY['exp3'].anchor}))" in line


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_every_claim_anchor_is_a_section_of_reproduction_md() -> None:
    headings = {
        _slug(line.lstrip("#")) for line in DOC.read_text().splitlines() if line.startswith("#")
    }
    for claim in cl.CLAIMS:
        assert claim.anchor in headings, claim.key
