"""The files of a comparison: ``compare.json``, ``compare.md``, ``compare.png``, ``manifest.json``.

All are written atomically, after every run has finished.
"""

from __future__ import annotations

import datetime as _dt
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.experiments.compare.metrics import DEFINITIONS
from heliafc.experiments.compare.runner import AFC, SEED_RULE
from heliafc.experiments.compare.stats import STATUSES
from heliafc.experiments.compare.verdict import RULE, verdict_text
from heliafc.experiments.scenario import Scenario
from heliafc.support.files import write_json, write_text
from heliafc.support.provenance import fast_mode_entry, git_revision, machine, package_version

__all__ = [
    "COMPARE_FILES",
    "compare_document",
    "compare_md",
    "fmt_ci",
    "scenario_title",
    "write_compare",
]

#: Every file a comparison writes, in the order written (the manifest last).
COMPARE_FILES = ("compare.json", "compare.md", "compare.png", "manifest.json")

#: Columns of the tables of compare.md: (field, sub-key or None, header).
_COLUMNS: tuple[tuple[str, str | None, str], ...] = (
    ("E_position_m", None, "E pos m"),
    ("E_yaw_rad", None, "E yaw rad"),
    ("peak_position_error_m", None, "peak pos m"),
    ("settling_time_s", None, "settling s"),
    ("final_position_error_m", None, "final pos m"),
    ("final_yaw_error_rad", None, "final yaw rad"),
    ("max_abs_roll_rad", None, "max roll rad"),
    ("max_abs_pitch_rad", None, "max pitch rad"),
    ("input_rate_rms", "overall", "input rate rms rad/s"),
    ("time_saturated_s", None, "saturated s"),
)
_STATUS_SHORT = {"ok": "ok", "heading_lost": "heading lost", "diverged": "diverged"}


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def fmt_ci(agg: dict[str, Any], of: int) -> str:
    """``"0.1234 ± 0.0056"`` (mean ± 95 % half-width), ``"-"`` without a mean, with
    ``" (n=k)"`` when only k of ``of`` runs gave a value."""
    mean, half, n = agg["mean"], agg["ci95"], agg["n"]
    if mean is None:
        return "-"
    text = f"{mean:.4g}" if half is None else f"{mean:.4g} ± {half:.2g}"
    return text if n == of else f"{text} (n={n})"


def _statuses(counts: dict[str, int]) -> str:
    return ", ".join(f"{counts[s]} {_STATUS_SHORT[s]}" for s in STATUSES if counts[s])


def scenario_title(entry: dict[str, Any]) -> str:
    """``"exp3-sine-force (bemt rotor, 100 s, limits on)"``."""
    limits = ", limits (75) on" if entry["saturate"] else ""
    rotor = "design plant" if entry["plant"] == "design" else f"{entry['rotor']} rotor"
    return f"{entry['name']} ({rotor}, {entry['duration']:g} s{limits})"


def _table(entry: dict[str, Any]) -> list[str]:
    seeds = len(entry["seeds"])
    verdicts = entry.get("verdicts")
    headers = ["controller", "runs", *(h for _, _, h in _COLUMNS)]
    if verdicts:
        headers += ["vs AFC: E pos", "vs AFC: E yaw"]
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for name, data in entry["controllers"].items():
        agg = data["aggregate"]
        cells = [f"`{name}`", _statuses(agg["status_counts"])]
        for key, sub, _ in _COLUMNS:
            cells.append(fmt_ci(agg[key] if sub is None else agg[key][sub], seeds))
        if verdicts:
            v = verdicts.get(name)
            cells += ["(AFC)"] * 2 if v is None else [verdict_text(v[k]) for k in v]
        out.append("| " + " | ".join(cells) + " |")
    return out


def compare_md(doc: dict[str, Any]) -> str:
    """The Markdown report of a comparison document (:func:`compare_document`)."""
    seeds = doc["seeds"]
    interval = (
        "mean ± half-width of the 95 % Student-t interval over the seeds"
        if seeds > 1
        else "one seed per run: values, no interval"
    )
    out = [
        "# Controller comparison",
        "",
        f"`{doc['command']}` on {doc['created_utc']} ({doc['machine']}; heliafc "
        f"{doc['version']}, git {doc['git_revision']}).",
        "",
        f"{seeds} seed{'s' if seeds != 1 else ''} per controller and scenario: {SEED_RULE}. "
        f"Cells: {interval}, over the completed runs (ok or heading lost); (n=k): only k "
        "runs gave a value (a diverged run is left out, an unsettled run has no settling "
        "time). Figure: compare.png.",
        "",
    ]
    for entry in doc["scenarios"]:
        out += [f"## {scenario_title(entry)}", "", *_table(entry), ""]
    if any("verdicts" in e for e in doc["scenarios"]):
        out += ["## Verdict rule", "", RULE, ""]
    out += ["## Definitions", ""]
    out += [f"- `{k}`: {v}" for k, v in DEFINITIONS.items()]
    return "\n".join(out) + "\n"


def compare_document(
    entries: Sequence[dict[str, Any]], controllers: Sequence[str], seeds: int, command: str
) -> dict[str, Any]:
    """The content of ``compare.json``: provenance, the rules, and the scenario entries
    of :func:`heliafc.experiments.compare.runner.run_compare`."""
    return {
        "command": command,
        "created_utc": _now(),
        "version": package_version(),
        "git_revision": git_revision(),
        "machine": machine(),
        **fast_mode_entry(),
        "controllers": list(controllers),
        "seeds": seeds,
        "seed_rule": SEED_RULE,
        "aggregate_rule": "mean and 95 % Student-t half-width (ci95, None with n < 2) over the "
        "n completed runs (ok or heading_lost) with a value; status_counts over every run",
        "verdicts_against": AFC if AFC in controllers else None,
        "verdict_rule": RULE,
        "definitions": DEFINITIONS,
        "scenarios": list(entries),
    }


def write_compare(
    doc: dict[str, Any], scenarios: Sequence[Scenario], out_dir: str | Path
) -> list[Path]:
    """Write every file of :data:`COMPARE_FILES` into ``out_dir``; return their paths."""
    from heliafc.experiments.compare.figure import compare_figure

    out = Path(out_dir)
    paths = [out / name for name in COMPARE_FILES]
    write_json(paths[0], doc)
    write_text(paths[1], compare_md(doc))
    compare_figure(doc["scenarios"], paths[2], doc["seeds"])
    write_json(
        paths[3],
        {
            "package": "heliafc",
            "version": doc["version"],
            "git_revision": doc["git_revision"],
            "python": platform.python_version(),
            "numpy": np.__version__,
            "machine": doc["machine"],
            "created_utc": _now(),
            "command": doc["command"],
            "controllers": doc["controllers"],
            "seeds": doc["seeds"],
            "scenarios": [s.to_dict() for s in scenarios],
            "scenario_sources": [s.source for s in scenarios],
            "files": list(COMPARE_FILES),
        },
    )
    return paths
