"""Tables of a reproduction: the rows of every run, the index E beside Tables 3-4, the claims.

The Markdown written here goes into ``tables.md``, ``report.md`` and (through
:mod:`heliafc.experiments.paper.record`) docs/reproduction.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from heliafc.experiments.paper.claims import fmt, ratio
from heliafc.experiments.paper.experiments import PAPER_E, Job
from heliafc.experiments.runs import Trace, summary_entry

__all__ = ["claims_md", "paper_json", "rows_of", "tables_md"]

_TABLES = (("exp3", "Table 3 (sine forces, exp. 3)"), ("exp5", "Table 4 (sine moments, exp. 5)"))


def rows_of(results: dict[Job, tuple[Trace, dict]]) -> list[dict[str, Any]]:
    """One JSON-ready row per run: job, status, E (Eq. 72), the paper's E, statistics."""
    rows = []
    for job, (trace, stats) in results.items():
        entry = summary_entry(trace)
        paper = None if job.saturated else PAPER_E.get((job.experiment, job.controller))
        rows.append(
            {
                "experiment": job.experiment,
                "scenario": job.scenario,
                "controller": job.controller,
                "saturated": job.saturated,
                "rotor": job.rotor,
                "status": trace.status,
                "reason": trace.reason if trace.status == "diverged" else "",
                "time": trace.t_end,
                "E_position_m": entry["E_position_m"],
                "E_yaw_rad": entry["E_yaw_rad"],
                "paper_E_position_m": paper[0] if paper else None,
                "paper_E_yaw_rad": paper[1] if paper else None,
                "steady": stats,
                "summary": entry,
            }
        )
    return rows


def _get(rows: Sequence[dict], rotor: str, scenario: str, controller: str) -> dict | None:
    return next(
        (
            r
            for r in rows
            if r["rotor"] == rotor and r["scenario"] == scenario and r["controller"] == controller
        ),
        None,
    )


def tables_md(rows: Sequence[dict], rotors: Sequence[str]) -> str:
    """The index E of every run per rotor model, Tables 3-4 beside the paper's."""
    lines = ["# Tracking performance index E (Eq. 72), measured and paper", ""]
    for rotor in rotors:
        lines += [f"## Rotor model `{rotor}`", ""]
        for exp, table in _TABLES:
            lines += [
                f"### {table}",
                "",
                "| | H-inf measured | H-inf paper | measured/paper | AFC measured | AFC paper "
                "| measured/paper |",
                "|---|---|---|---|---|---|---|",
            ]
            h, a = _get(rows, rotor, exp, "hinf"), _get(rows, rotor, exp, "afc_hinf")
            for key, label in (("E_position_m", "Position, m"), ("E_yaw_rad", "Yaw angle, rad")):
                cells = []
                for r in (h, a):
                    m, p = (r[key], r["paper_" + key]) if r else (None, None)
                    cells.append(f"{fmt(m)} | {fmt(p)} | {fmt(ratio(m, p), 2)}")
                lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
            lines.append("")
        lines += [
            "### All experiments",
            "",
            "| experiment | controller | limits (75) | status | E position m | E yaw rad "
            "| steady pos m (last 10 s) | steady yaw rad |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            if r["rotor"] != rotor:
                continue
            status = (
                r["status"] if r["status"] != "diverged" else f"diverged at {fmt(r['time'], 2)} s"
            )
            lines.append(
                f"| {r['experiment']} | {r['controller']} | {'yes' if r['saturated'] else 'no'} "
                f"| {status} | {fmt(r['E_position_m'])} | {fmt(r['E_yaw_rad'])} "
                f"| {fmt(r['steady']['ss_position_m'])} | {fmt(r['steady']['ss_yaw_rad'])} |"
            )
        lines.append("")
    return "\n".join(lines)


def _cell(text: str) -> str:
    """``text`` safe inside a Markdown table cell (``|`` escaped)."""
    return text.replace("|", "\\|")


def _verdict_cell(c: dict[str, Any], link: Callable[[str], str]) -> str:
    if c["verdict"] == "reproduced":
        return "reproduced"
    if c["verdict"] == "not reproduced":
        return f"**not reproduced** ([why]({link(c['anchor'])}))"
    return f"**{c['verdict']}**"


def claims_md(claims: Sequence[dict[str, Any]], link: Callable[[str], str], level: int = 2) -> str:
    """The claims: verdict per rotor model beside the rule that gave it, then the
    measured numbers. ``link(anchor)``: where a "not reproduced" verdict's
    explanation is (a section of docs/reproduction.md)."""
    rotors = list(dict.fromkeys(c["rotor"] for c in claims))
    keys = list(dict.fromkeys(c["key"] for c in claims))
    by = {(c["key"], c["rotor"]): c for c in claims}
    h = "#" * level
    lines = [
        f"{h} Claims of the paper's text",
        "",
        "Each claim is judged on each rotor model by the rule beside it.",
        "",
        "| claim | rule | " + " | ".join(f"`{r}`" for r in rotors) + " |",
        "|---|---|" + "---|" * len(rotors),
    ]
    for key in keys:
        first = next(c for c in claims if c["key"] == key)
        cells = [_verdict_cell(by[(key, r)], link) if (key, r) in by else "-" for r in rotors]
        lines.append(
            f"| {_cell(first['claim'])} | {_cell(first['rule'])} | " + " | ".join(cells) + " |"
        )
    lines += ["", "Measured:", "", "| rotor | claim | verdict | measured |", "|---|---|---|---|"]
    for c in claims:
        lines.append(
            f"| {c['rotor']} | {_cell(c['claim'])} | {c['verdict']} | {_cell(c['measured'])} |"
        )
    return "\n".join(lines)


def paper_json() -> list[dict[str, Any]]:
    """The paper's Tables 3-4 as JSON rows (reference, not results)."""
    return [
        {"experiment": e, "controller": c, "E_position_m": p, "E_yaw_rad": y}
        for (e, c), (p, y) in PAPER_E.items()
    ]
