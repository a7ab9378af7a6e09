"""What a worker executes: one run (every controller on one seed and draw), or a list of runs.

:func:`run_chunk` is the unit of work of every executor: a list of run ids in,
their records out. It runs them one by one today; a batched kernel can take
over its body without changing the executors.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import signal
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from heliafc.experiments.campaign.seeding import VarySpec, draw_parameters, run_seed
from heliafc.experiments.campaign.store import INFLIGHT_DIR, write_record
from heliafc.params import Helicopter, ParameterError
from heliafc.sim.config import SimConfig
from heliafc.support.text import one_line

__all__ = [
    "CRASH_REASON",
    "Plan",
    "RunFn",
    "crashed_record",
    "failed_entry",
    "ignore_sigint",
    "run_chunk",
    "run_one",
]

#: Reason recorded for a run whose worker process died under it on both attempts.
CRASH_REASON = "worker process died while running it, twice"


class RunFn(Protocol):
    """What a campaign calls for one controller of one run (``heliafc.sim.simulate``).

    The returned object has ``.status`` (an enum with ``.value`` in ``{"ok",
    "heading_lost", "diverged"}``, or that string), ``.reason`` (str), ``.t_end`` (s) and
    ``.metrics`` (a dict of floats, possibly nested one level). A function used
    with ``executor="process"`` or ``"dask"`` must be picklable (module level).
    """

    def __call__(self, helicopter: Helicopter, config: SimConfig, /) -> Any: ...


@dataclass(frozen=True)
class Plan:
    """Everything a worker needs to run any run of a campaign; picklable, no scenario object.

    Attributes
    ----------
    helicopter : Helicopter
        The nominal helicopter (the plant before a draw).
    configs : tuple of (str, SimConfig)
        Each controller and its configuration (``record_every = 0``).
    vary : tuple of VarySpec
        The parameter ranges.
    nominal : tuple of (str, float)
        Nominal value of each varied parameter.
    seed : int
        Campaign seed.
    trace_runs : int
        Runs ``0 .. trace_runs-1`` record a position-error trace.
    trace_points : int
        Samples of each trace over ``[0, duration]``.
    design : Helicopter or None
        The controllers' design model (the scenario's ``[controllers] design``);
        None: the nominal helicopter.
    """

    helicopter: Helicopter
    configs: tuple[tuple[str, SimConfig], ...]
    vary: tuple[VarySpec, ...]
    nominal: tuple[tuple[str, float], ...]
    seed: int
    trace_runs: int
    trace_points: int
    design: Helicopter | None = None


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


def crashed_record(plan: Plan, run_id: int, reason: str = CRASH_REASON) -> dict[str, Any]:
    """The record of a run lost to dying workers: its seed and draw, every controller failed."""
    return {
        "run": run_id,
        "seed": run_seed(plan.seed, run_id),
        "params": draw_parameters(plan.seed, run_id, plan.vary, dict(plan.nominal)),
        "controllers": {c: failed_entry(reason) for c, _ in plan.configs},
    }


def _default_run_fn(nominal: Helicopter) -> RunFn:
    """``heliafc.sim.simulate`` with the controller designed on ``nominal`` (the nominal
    helicopter or the scenario's design model), so a parameter draw is an error of the plant
    that the controller does not know about."""
    fn: RunFn = functools.partial(importlib.import_module("heliafc.sim").simulate, design=nominal)
    return fn


def run_one(plan: Plan, run_id: int, run_fn: RunFn | None) -> dict[str, Any]:
    """One run: every controller on the run's seed and parameter draw; its record."""
    design = plan.helicopter if plan.design is None else plan.design
    fn = _default_run_fn(design) if run_fn is None else run_fn
    seed = run_seed(plan.seed, run_id)
    params = draw_parameters(plan.seed, run_id, plan.vary, dict(plan.nominal))
    record: dict[str, Any] = {"run": run_id, "seed": seed, "params": params, "controllers": {}}
    traced = run_id < plan.trace_runs
    traces: dict[str, list[float]] = {}
    try:
        heli = plan.helicopter.replace(**params) if params else plan.helicopter
    except ParameterError as exc:
        for ctrl, _ in plan.configs:
            record["controllers"][ctrl] = failed_entry(f"parameter draw invalid: {exc}")
        return record
    for ctrl, base in plan.configs:
        every = 0
        if traced:
            steps = max(1, round(base.duration / base.dt))
            every = max(1, steps // (4 * plan.trace_points))
        config = dataclasses.replace(base, seed=seed, record_every=every)
        try:
            result = fn(heli, config)
            entry = {
                "status": _status(result),
                "reason": one_line(getattr(result, "reason", "") or ""),
                "t_end": _scalar(getattr(result, "t_end", None)),
                "metrics": _flatten(getattr(result, "metrics", {}) or {}),
            }
            if traced:
                tr = _trace(result, config, plan.trace_points)
                if tr is not None:
                    traces[ctrl] = tr
        except Exception as exc:  # a run that raises is recorded, the campaign goes on
            entry = failed_entry(f"{type(exc).__name__}: {exc}")
        record["controllers"][ctrl] = entry
    if traces:
        record["trace"] = traces
    return record


def run_chunk(
    plan: Plan, run_ids: Sequence[int], run_fn: RunFn | None, runs_dir: str | None
) -> list[dict[str, Any]]:
    """The unit of work: the runs ``run_ids``, their records in order.

    With ``runs_dir`` each run is written there as it finishes, and an empty
    marker ``.inflight/<id>`` beside ``runs/`` exists while it runs, so the
    parent knows which runs a crashed worker was executing. Without it (Dask),
    the caller writes the records.
    """
    records = []
    rdir = None if runs_dir is None else Path(runs_dir)
    for run_id in run_ids:
        marker = None if rdir is None else rdir.parent / INFLIGHT_DIR / str(run_id)
        if marker is not None:
            marker.touch()
        record = run_one(plan, run_id, run_fn)
        if rdir is not None and marker is not None:
            write_record(rdir, record)
            marker.unlink(missing_ok=True)
        records.append(record)
    return records


def ignore_sigint() -> None:
    """Initializer of a worker process: Ctrl-C goes to the whole process group, the parent
    handles it and stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
