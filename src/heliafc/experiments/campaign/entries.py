"""The record entry of one controller of one run, made from what the simulation returned.

Shared by the per-run and the batched paths of :mod:`.worker`, so that both
write the same record for the same result.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from heliafc.sim.config import SimConfig
from heliafc.support.text import one_line

__all__ = ["failed_entry", "put_entry"]


def _scalar(value: Any) -> Any:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if value is None:
        return None
    return one_line(str(value))


def _flatten(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, name + "."))
        elif isinstance(value, list | tuple | np.ndarray):
            for j, v in enumerate(value):
                out[f"{name}.{j}"] = _scalar(v)
        else:
            out[name] = _scalar(value)
    return out


def _status(result: Any) -> str:
    status = getattr(result, "status", "ok")
    return str(getattr(status, "value", status))


def _trace(result: Any, config: SimConfig, points: int) -> list[float] | None:
    """Position-error norm on ``points`` equally spaced times in [0, duration], m.

    NaN after the end of a run that stopped early. ``None`` if the result has
    no time series.
    """
    t = getattr(result, "t", None)
    if t is None:
        return None
    t = np.asarray(t, dtype=float)
    perr = getattr(result, "position_error", None)
    if perr is None:
        pos = getattr(result, "position", None)
        if pos is None:
            return None
        perr = np.asarray(pos, dtype=float) - np.asarray(config.reference_position, dtype=float)
    perr = np.asarray(perr, dtype=float)
    if t.ndim != 1 or t.size < 2 or perr.shape != (t.size, 3):
        return None
    err = np.linalg.norm(perr, axis=1)
    grid = np.linspace(0.0, config.duration, points)
    e = np.interp(grid, t, err)
    e[grid > t[-1] + 1e-12] = np.nan
    return [float(x) for x in e]


def failed_entry(reason: str) -> dict[str, Any]:
    """The record entry of a controller whose run could not produce a result."""
    return {"status": "failed", "reason": one_line(reason), "t_end": None, "metrics": {}}


def put_entry(
    record: dict[str, Any],
    controller: str,
    result_of: Callable[[], Any],
    config: SimConfig,
    trace_points: int,
) -> None:
    """Set ``record["controllers"][controller]`` from ``result_of()`` (and its trace in
    ``record["trace"]`` when ``config.record_every`` > 0).

    An exception of ``result_of`` or of reading its result is recorded as a failed
    entry: a run that raises is recorded, the campaign goes on.
    """
    trace = None
    try:
        result = result_of()
        entry = {
            "status": _status(result),
            "reason": one_line(getattr(result, "reason", "") or ""),
            "t_end": _scalar(getattr(result, "t_end", None)),
            "metrics": _flatten(getattr(result, "metrics", {}) or {}),
        }
        if config.record_every:
            trace = _trace(result, config, trace_points)
    except Exception as exc:
        entry = failed_entry(f"{type(exc).__name__}: {exc}")
    record["controllers"][controller] = entry
    if trace is not None:
        record.setdefault("trace", {})[controller] = trace
