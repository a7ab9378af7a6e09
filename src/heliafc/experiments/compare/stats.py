"""Statistics over seeds: mean and 95 % Student-t interval, status counts.

A metric is averaged over the seeds whose run completed (status ``ok`` or
``heading_lost``) and gave a finite value; ``n`` says how many. A diverged
run stopped early, so its indices cover another time span and are left
out; its count is reported instead.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from scipy import stats

__all__ = ["COMPLETED", "STATUSES", "aggregate", "mean_ci", "t_half_width"]

#: Every status a run can end with, in the order tables show them.
STATUSES = ("ok", "heading_lost", "diverged")
#: Statuses of a completed run (its indices cover the whole run).
COMPLETED = ("ok", "heading_lost")
#: Confidence level of the intervals.
LEVEL = 0.95


def t_half_width(values: Sequence[float], level: float = LEVEL) -> float | None:
    """Half-width of the ``level`` Student-t interval of the mean of ``values``
    (``t_{(1+level)/2, n-1} s / sqrt(n)``, ``s`` with ``n - 1`` degrees of freedom);
    ``None`` with fewer than two values."""
    n = len(values)
    if n < 2:
        return None
    x = np.asarray(values, dtype=float)
    if np.all(x == x[0]):  # exactly zero, not the rounding error of the mean
        return 0.0
    s = float(np.std(x, ddof=1))
    return float(stats.t.ppf(0.5 + level / 2.0, n - 1)) * s / math.sqrt(n)


def mean_ci(values: Iterable[float | None]) -> dict[str, Any]:
    """``{"mean", "ci95", "n"}`` of the finite values (None and nan skipped);
    mean ``None`` when none is finite, ``ci95`` ``None`` with fewer than two."""
    kept = [float(v) for v in values if v is not None and math.isfinite(v)]
    return {
        "mean": float(np.mean(kept)) if kept else None,
        "ci95": t_half_width(kept),
        "n": len(kept),
    }


def aggregate(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The aggregate of one controller's runs on one scenario (one entry per seed).

    ``status_counts``: runs of each status of :data:`STATUSES`; for every
    numeric field of the runs :func:`mean_ci` over the completed runs, for a
    field holding a dict of numbers (per input) one such entry per key.
    """
    counts = {s: sum(r["status"] == s for r in runs) for s in STATUSES}
    done = [r for r in runs if r["status"] in COMPLETED]
    out: dict[str, Any] = {"status_counts": counts}
    for key in _numeric_keys(runs):
        sample = runs[0][key]
        if isinstance(sample, dict):
            out[key] = {k: mean_ci(r[key][k] for r in done) for k in sample}
        else:
            out[key] = mean_ci(r[key] for r in done)
    return out


def _numeric_keys(runs: Sequence[dict[str, Any]]) -> list[str]:
    """Fields of the runs that hold a number or a dict of numbers (``None`` counts as a
    missing number), in the order of the first run; identifiers (``seed``) and the
    per-status fields (``time``, ``heading_lost_time_s``) excluded."""
    skip = {"seed", "status", "reason", "time", "heading_lost_time_s"}
    keys: list[str] = []
    for key, value in runs[0].items() if runs else ():
        if key in skip or isinstance(value, str | bool):
            continue
        keys.append(key)
    return keys
