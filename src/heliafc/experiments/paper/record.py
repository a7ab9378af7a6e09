"""Regenerate the measured part of docs/reproduction.md from a ``heliafc reproduce`` run.

Usage::

    heliafc reproduce --out results
    python -m heliafc.experiments.paper.record results docs/reproduction.md

The generated block ``reproduction`` of the page (see
:func:`heliafc.support.text.update_block`) is rewritten from
``results/tables.json``; the text around it is kept. The machine-readable
values at its end are what the slow regression test compares a fresh run with.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from heliafc.experiments.paper.report import setup_text
from heliafc.experiments.paper.tables import claims_md
from heliafc.support.text import read_block, stamp_line, update_block

__all__ = ["BLOCK", "COMMAND", "recorded_values", "render", "update"]

#: Name of the generated block in docs/reproduction.md.
BLOCK = "reproduction"
#: The command that writes the block (named in its stamp line).
COMMAND = "python -m heliafc.experiments.paper.record results docs/reproduction.md"
_JSON_TAG = "```json reproduction-values"
_ROTORS = ["bemt", "printed", "linear"]


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.4f}"


def _rotor_tables(rows: list[dict[str, Any]], paper: dict, rotor: str) -> list[str]:
    out = [f"### Rotor model `{rotor}`", ""]
    for exp, title in (("exp3", "Table 3, sine forces"), ("exp5", "Table 4, sine moments")):
        out += [
            f"{title} (experiment {exp[-1]}):",
            "",
            "| | H-inf measured | H-inf paper | AFC measured | AFC paper |",
            "|---|---|---|---|---|",
        ]
        got = {
            r["controller"]: r
            for r in rows
            if r["rotor"] == rotor and r["scenario"] == exp and not r["saturated"]
        }
        for key, label in (("E_position_m", "Position, m"), ("E_yaw_rad", "Yaw angle, rad")):
            out.append(
                f"| {label} | {_fmt(got['hinf'][key])} | {_fmt(paper[(exp, 'hinf')][key])} "
                f"| {_fmt(got['afc_hinf'][key])} | {_fmt(paper[(exp, 'afc_hinf')][key])} |"
            )
        out.append("")
    out += [
        "All experiments (E over the whole run; steady = mean over the last 10 s):",
        "",
        "| scenario | controller | status | E position m | E yaw rad | steady position m "
        "| steady yaw rad |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["rotor"] == rotor:
            s = r["steady"]
            out.append(
                f"| {r['scenario']} | {r['controller']} | {r['status']} | "
                f"{_fmt(r['E_position_m'])} | {_fmt(r['E_yaw_rad'])} | "
                f"{_fmt(s['ss_position_m'])} | {_fmt(s['ss_yaw_rad'])} |"
            )
    out.append("")
    return out


def render(tables: dict[str, Any]) -> str:
    """The block: stamp line, set-up, measured tables, claims with rules, recorded values."""
    meta = tables["meta"]
    rows = tables["rows"]
    paper = {(p["experiment"], p["controller"]): p for p in tables["paper_reference"]}
    out = [
        stamp_line(COMMAND, f"heliafc {meta['version']}, git {meta['git_revision']}"),
        "",
        f"From `{meta['command']}`: {meta['runs']} runs. Set-up as run: "
        f"{setup_text(meta['setup'])}.",
        "",
    ]
    rotors = sorted({r["rotor"] for r in rows}, key=_ROTORS.index)
    for rotor in rotors:
        out += _rotor_tables(rows, paper, rotor)
    out += [claims_md(tables["claims"], lambda anchor: f"#{anchor}", level=3)]
    values = {
        f"{r['rotor']}/{r['scenario']}/{r['controller']}": {
            "E_position_m": r["E_position_m"],
            "E_yaw_rad": r["E_yaw_rad"],
        }
        for r in rows
    }
    out += [
        "",
        "Recorded values (read by `tests/test_runs.py`, the slow regression test):",
        "",
        _JSON_TAG,
        json.dumps(values, indent=1, sort_keys=True),
        "```",
    ]
    return "\n".join(out)


def update(tables_json: Path, doc: Path) -> None:
    """Rewrite the generated block of ``doc`` from ``tables_json``."""
    update_block(doc, BLOCK, render(json.loads(tables_json.read_text(encoding="utf-8"))))


def recorded_values(doc: Path) -> dict[str, dict[str, float]]:
    """The E values recorded in ``doc`` by :func:`render`, keyed rotor/scenario/controller."""
    block = read_block(doc, BLOCK)
    if block is None or _JSON_TAG not in block:
        raise ValueError(f"{doc}: no recorded values (generated block {BLOCK!r})")
    values: dict[str, dict[str, float]] = json.loads(
        block.split(_JSON_TAG, 1)[1].split("```", 1)[0]
    )
    return values


if __name__ == "__main__":
    results = Path(sys.argv[1] if len(sys.argv) > 1 else "results")
    update(
        results / "tables.json", Path(sys.argv[2] if len(sys.argv) > 2 else "docs/reproduction.md")
    )
