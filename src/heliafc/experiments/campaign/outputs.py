"""The outputs of a campaign, rebuilt from its run files: table, summary, envelope.

``runs.csv`` holds one row per run sorted by run id, floats as Python's
shortest round-trip ``repr``; it depends only on the run files, so a resumed
or extended campaign gives the same bytes as an uninterrupted one. Every file
is written atomically (:mod:`heliafc.support.files`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.seeding import VarySpec
from heliafc.experiments.campaign.store import load_records
from heliafc.experiments.campaign.worker import Plan, failed_entry
from heliafc.support.files import atomic_write, write_text

__all__ = ["STATUSES", "SUMMARY_METRICS", "envelope", "finalize", "metric", "summarize", "table"]

STATUSES = ("ok", "heading_lost", "diverged", "failed")
#: The statuses of a completed run, whose metrics are statistics of the campaign.
COMPLETED = ("ok", "heading_lost")
#: Metrics summarised in ``summary.json`` and drawn in ``E_boxplot.png``.
SUMMARY_METRICS = ("E_position_m", "E_yaw_rad")


def _fmt_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _columns(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], vary: Sequence[VarySpec]
) -> list[str]:
    cols = ["run", "seed", *[s.name for s in vary]]
    for ctrl in controllers:
        keys: set[str] = set()
        for rec in records:
            keys.update(rec["controllers"].get(ctrl, {}).get("metrics", {}))
        first = [k for k in SUMMARY_METRICS if k in keys]
        cols += [f"{ctrl}.status", f"{ctrl}.reason", f"{ctrl}.t_end"]
        cols += [f"{ctrl}.{k}" for k in first + sorted(keys - set(first))]
    return cols


def _row(rec: dict[str, Any], controllers: Sequence[str]) -> dict[str, Any]:
    row: dict[str, Any] = {"run": rec["run"], "seed": rec["seed"], **rec["params"]}
    for ctrl in controllers:
        entry = rec["controllers"].get(ctrl, failed_entry("missing"))
        row[f"{ctrl}.status"] = entry["status"]
        row[f"{ctrl}.reason"] = entry["reason"]
        row[f"{ctrl}.t_end"] = entry["t_end"]
        for k, v in entry["metrics"].items():
            row[f"{ctrl}.{k}"] = v
    return row


def table(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], vary: Sequence[VarySpec]
) -> tuple[list[str], list[dict[str, Any]]]:
    """Column names and one row (``{column: value}``) per record, in the records' order."""
    cols = _columns(records, controllers, vary)
    return cols, [_row(r, controllers) for r in records]


def _write_csv(path: Path, cols: list[str], rows: list[dict[str, Any]]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in rows:
        w.writerow([_fmt_cell(row.get(c)) for c in cols])
    write_text(path, buf.getvalue())


def _write_parquet(path: Path, cols: list[str], rows: list[dict[str, Any]]) -> bool:
    """Write the table as Parquet when ``pyarrow`` is installed; ``False`` when it is not."""
    try:
        import pyarrow as pa  # type: ignore[import-not-found, unused-ignore]
        import pyarrow.parquet as pq  # type: ignore[import-not-found, unused-ignore]
    except ImportError:
        return False
    data: dict[str, list[Any]] = {c: [row.get(c) for row in rows] for c in cols}
    for c, values in data.items():  # one type per column: numbers as float64
        if any(isinstance(v, float) for v in values) and all(
            v is None or isinstance(v, int | float) for v in values
        ):
            data[c] = [None if v is None else float(v) for v in values]
    arrow = pa.table(data)
    atomic_write(path, lambda fh: pq.write_table(arrow, fh), binary=True)
    return True


def _stats(values: Sequence[float]) -> dict[str, float | None]:
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if x.size == 0:
        return {"mean": None, "median": None, "p95": None, "max": None}
    return {
        "mean": float(np.mean(x)),
        "median": float(np.median(x)),
        "p95": float(np.percentile(x, 95.0)),
        "max": float(np.max(x)),
    }


def metric(rec: dict[str, Any], ctrl: str, name: str) -> float | None:
    """Metric ``name`` of controller ``ctrl`` in a run record; ``None`` unless the run
    completed (``ok`` or ``heading_lost``)."""
    entry = rec["controllers"].get(ctrl, {})
    if entry.get("status") not in COMPLETED:
        return None
    v = entry.get("metrics", {}).get(name)
    return float(v) if isinstance(v, int | float) else None


def summarize(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], manifest: dict[str, Any]
) -> dict[str, Any]:
    """The content of ``summary.json``: counts and statistics per controller, paired wins."""
    per: dict[str, Any] = {}
    for ctrl in controllers:
        counts = dict.fromkeys(STATUSES, 0)
        for rec in records:
            st = rec["controllers"].get(ctrl, {}).get("status", "failed")
            counts[st if st in counts else "failed"] += 1
        entry: dict[str, Any] = {"counts": counts}
        for name in SUMMARY_METRICS:
            vals = [metric(r, ctrl, name) for r in records]
            entry[name] = _stats([v for v in vals if v is not None])
        per[ctrl] = entry
    paired: dict[str, Any] = {}
    for a in controllers:
        for b in controllers:
            if a >= b:
                continue
            for name in SUMMARY_METRICS:
                pairs = [(metric(r, a, name), metric(r, b, name)) for r in records]
                both = [(x, y) for x, y in pairs if x is not None and y is not None]
                if both:
                    paired.setdefault(f"{a} vs {b}", {})[name] = {
                        "runs": len(both),
                        f"{a}_better": sum(x < y for x, y in both) / len(both),
                        f"{b}_better": sum(y < x for x, y in both) / len(both),
                    }
    return {
        "scenario": manifest["scenario"],
        "runs": manifest["runs"],
        "seed": manifest["seed"],
        "vary": manifest["vary"],
        "statistics_over": "runs with status ok",
        "controllers": per,
        "paired": paired,
    }


def envelope(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], duration: float, points: int
) -> dict[str, np.ndarray] | None:
    """Per controller min, 5 %, median, 95 % and max of the traced position-error norms
    over time (``t``: ``points`` samples of ``[0, duration]``); ``None`` without traces."""
    data: dict[str, np.ndarray] = {"t": np.linspace(0.0, duration, points)}
    found = False
    for ctrl in controllers:
        tr = [r["trace"][ctrl] for r in records if ctrl in r.get("trace", {})]
        tr = [t for t in tr if len(t) == points]
        if not tr:
            continue
        found = True
        a = np.asarray(tr, dtype=float)
        # all-NaN columns (every traced run ended before t) stay NaN, silently
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            data[f"{ctrl}.n"] = np.asarray(len(tr))
            data[f"{ctrl}.min"] = np.nanmin(a, axis=0)
            data[f"{ctrl}.p05"] = np.nanpercentile(a, 5.0, axis=0)
            data[f"{ctrl}.median"] = np.nanmedian(a, axis=0)
            data[f"{ctrl}.p95"] = np.nanpercentile(a, 95.0, axis=0)
            data[f"{ctrl}.max"] = np.nanmax(a, axis=0)
    return data if found else None


def finalize(
    out: Path, plan: Plan, manifest: dict[str, Any]
) -> tuple[dict[str, Any], dict[str, Path], list[dict[str, Any]], dict[str, Any] | None]:
    """Write the tables of the campaign in ``out`` from its run files.

    Returns
    -------
    summary : dict
        The content of ``summary.json``.
    files : dict
        Output name (``csv``, ``parquet``, ``summary``, ``envelope_data``) -> path.
    records : list of dict
        The run records, by run id (what the figures draw).
    envelope : dict or None
        The error envelope arrays (None when no run was traced).
    """
    runs = int(manifest["runs"])
    by_id = load_records(out, runs)
    missing = [i for i in range(runs) if i not in by_id]
    if missing:  # pragma: no cover - guarded by the executors
        raise CampaignError(f"runs {missing[:5]} are missing in {out}; rerun with --resume")
    records = [by_id[i] for i in range(runs)]
    controllers = [c for c, _ in plan.configs]
    cols, rows = table(records, controllers, plan.vary)
    files: dict[str, Path] = {"csv": out / "runs.csv"}
    _write_csv(files["csv"], cols, rows)
    if _write_parquet(out / "runs.parquet", cols, rows):
        files["parquet"] = out / "runs.parquet"
    summary = summarize(records, controllers, manifest)
    files["summary"] = out / "summary.json"
    write_text(files["summary"], json.dumps(summary, indent=2, allow_nan=False) + "\n")
    duration = plan.configs[0][1].duration if plan.configs else 0.0
    env = envelope(records, controllers, duration, plan.trace_points)
    if env is not None:
        files["envelope_data"] = out / "envelope.npz"
        arrays: dict[str, Any] = dict(env)

        def save(fh: IO[Any]) -> None:
            np.savez_compressed(fh, **arrays)

        atomic_write(files["envelope_data"], save, binary=True)
    return summary, files, records, env
