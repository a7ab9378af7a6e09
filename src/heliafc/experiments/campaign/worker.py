"""What a worker executes: one run (every controller on one seed and draw), or a list of runs.

:func:`run_chunk` is the unit of work of every executor: a list of run ids in,
their records out. By default it simulates them as batches, one
:func:`heliafc.sim.batch.simulate_batch` call per controller
(:func:`run_batched`); with a custom run function, one run at a time
(:func:`run_one`). Both give the same records.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import signal
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from heliafc.experiments.campaign.entries import failed_entry, put_entry
from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.seeding import VarySpec, draw_parameters, run_seed
from heliafc.experiments.campaign.store import INFLIGHT_DIR, write_record
from heliafc.params import Helicopter, ParameterError
from heliafc.sim.config import SimConfig

__all__ = [
    "CRASH_REASON",
    "BatchFn",
    "Plan",
    "RunFn",
    "check_mode",
    "crashed_record",
    "failed_entry",
    "ignore_sigint",
    "run_batched",
    "run_chunk",
    "run_one",
]

#: Reason recorded for a run whose worker process died under it on both attempts.
CRASH_REASON = "worker process died while running it, twice"
#: Threads that write the run files of a batched chunk at once: concurrent fsyncs share
#: the file system's journal commits, many times faster than one after another.
WRITERS = 16


class RunFn(Protocol):
    """What a campaign calls for one controller of one run (``heliafc.sim.simulate``).

    The returned object has ``.status`` (an enum with ``.value`` in ``{"ok",
    "heading_lost", "diverged"}``, or that string), ``.reason`` (str), ``.t_end`` (s) and
    ``.metrics`` (a dict of floats, possibly nested one level). A function used
    with ``executor="process"`` or ``"dask"`` must be picklable (module level).
    """

    def __call__(self, helicopter: Helicopter, config: SimConfig, /) -> Any: ...


class BatchFn(Protocol):
    """What a campaign calls for one controller of many runs
    (``heliafc.sim.batch.simulate_batch`` with the design model bound).

    ``batch_fn(helicopters, configs)`` returns one result per run, in order, each
    as :class:`RunFn`'s. Must be picklable (module level) for ``"process"`` and
    ``"dask"``.
    """

    def __call__(
        self, helicopters: Sequence[Helicopter], configs: Sequence[SimConfig], /
    ) -> Sequence[Any]: ...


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
    fast_mode : bool
        Whether the campaign runs in the fast mode (:data:`heliafc._jit.FAST`); a worker
        of the other mode refuses its runs.
    """

    helicopter: Helicopter
    configs: tuple[tuple[str, SimConfig], ...]
    vary: tuple[VarySpec, ...]
    nominal: tuple[tuple[str, float], ...]
    seed: int
    trace_runs: int
    trace_points: int
    design: Helicopter | None = None
    fast_mode: bool = False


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


def _default_batch_fn(nominal: Helicopter) -> BatchFn:
    """``heliafc.sim.batch.simulate_batch`` with the design model ``nominal`` (as
    :func:`_default_run_fn`)."""
    batch = importlib.import_module("heliafc.sim.batch").simulate_batch
    fn: BatchFn = functools.partial(batch, design=nominal)
    return fn


def _design(plan: Plan) -> Helicopter:
    return plan.helicopter if plan.design is None else plan.design


def _start(plan: Plan, run_id: int) -> tuple[dict[str, Any], Helicopter | None]:
    """The record of a run without its controllers, and the run's plant; with an invalid
    parameter draw, every controller failed and no plant."""
    seed = run_seed(plan.seed, run_id)
    params = draw_parameters(plan.seed, run_id, plan.vary, dict(plan.nominal))
    record: dict[str, Any] = {"run": run_id, "seed": seed, "params": params, "controllers": {}}
    try:
        heli = plan.helicopter.replace(**params) if params else plan.helicopter
    except ParameterError as exc:
        for ctrl, _ in plan.configs:
            record["controllers"][ctrl] = failed_entry(f"parameter draw invalid: {exc}")
        return record, None
    return record, heli


def _run_config(plan: Plan, base: SimConfig, run_id: int) -> SimConfig:
    """A controller's configuration for run ``run_id``: its seed, and about
    ``4 * trace_points`` recorded samples when the run is traced (none otherwise)."""
    every = 0
    if run_id < plan.trace_runs:
        steps = max(1, round(base.duration / base.dt))
        every = max(1, steps // (4 * plan.trace_points))
    return dataclasses.replace(base, seed=run_seed(plan.seed, run_id), record_every=every)


def run_one(plan: Plan, run_id: int, run_fn: RunFn | None) -> dict[str, Any]:
    """One run: every controller on the run's seed and parameter draw; its record."""
    fn = _default_run_fn(_design(plan)) if run_fn is None else run_fn
    record, heli = _start(plan, run_id)
    if heli is None:
        return record
    for ctrl, base in plan.configs:
        config = _run_config(plan, base, run_id)
        put_entry(record, ctrl, functools.partial(fn, heli, config), config, plan.trace_points)
    return record


def run_batched(
    plan: Plan, run_ids: Sequence[int], batch_fn: BatchFn | None = None
) -> list[dict[str, Any]]:
    """The runs ``run_ids``, :data:`~heliafc.sim.batch.LANES` at a time, with one ``batch_fn``
    call per controller (and per recording setting: traced runs form their own batch);
    their records, in order, equal to :func:`run_one`'s.

    ``batch_fn``: default :func:`heliafc.sim.batch.simulate_batch` with the plan's design
    model. A run with an invalid parameter draw is left out of the batches. A batch that
    raises is run again one run at a time (``simulate``, or ``batch_fn`` on one run), so
    that one bad run costs only its own entry.
    """
    fn = _default_batch_fn(_design(plan)) if batch_fn is None else batch_fn
    alone: RunFn = _default_run_fn(_design(plan)) if batch_fn is None else _OneOf(batch_fn)
    starts = [(_start(plan, i), i) for i in run_ids]
    # a batch's worth of runs through every controller before the next: their noise
    # tables, drawn by the first controller, are still kept for the others
    lanes: int = importlib.import_module("heliafc.sim.batch").LANES
    for lo in range(0, len(starts), lanes):
        for ctrl, base in plan.configs:
            _batch_controller(plan, starts[lo : lo + lanes], ctrl, base, fn, alone)
    return [record for (record, _), _ in starts]


def _batch_controller(
    plan: Plan,
    starts: Sequence[tuple[tuple[dict[str, Any], Helicopter | None], int]],
    ctrl: str,
    base: SimConfig,
    fn: BatchFn,
    alone: RunFn,
) -> None:
    """The entries of controller ``ctrl`` for the runs ``starts`` (their records and
    plants): one ``fn`` call per recording setting, each run alone where it raises."""
    groups: dict[int, list[tuple[dict[str, Any], Helicopter, SimConfig]]] = {}
    for (record, heli), run_id in starts:
        if heli is not None:
            config = _run_config(plan, base, run_id)
            groups.setdefault(config.record_every, []).append((record, heli, config))
    for members in groups.values():
        results = _try_batch(fn, [m[1] for m in members], [m[2] for m in members])
        for k, (record, heli, config) in enumerate(members):
            if results is None:
                result_of = functools.partial(alone, heli, config)
            else:
                result_of = functools.partial(results.__getitem__, k)
            put_entry(record, ctrl, result_of, config, plan.trace_points)


def _try_batch(
    fn: BatchFn, helicopters: list[Helicopter], configs: list[SimConfig]
) -> list[Any] | None:
    """``fn(helicopters, configs)`` as a list, or ``None`` when it raises or returns the
    wrong number of results."""
    try:
        results = list(fn(helicopters, configs))
    except Exception:  # every run is retried alone, each records its own failure
        return None
    return results if len(results) == len(configs) else None


@dataclass(frozen=True)
class _OneOf:
    """A :class:`BatchFn` called on one run: the fallback of a custom batch function."""

    batch_fn: BatchFn

    def __call__(self, helicopter: Helicopter, config: SimConfig, /) -> Any:
        return self.batch_fn([helicopter], [config])[0]


def check_mode(plan: Plan) -> None:
    """Refuse to run ``plan`` in a process of the other arithmetic mode (a worker started
    with or without ``HELIAFC_FAST=1`` unlike the campaign)."""
    from heliafc._jit import FAST

    if plan.fast_mode != FAST:
        want, have = ("fast", "default") if plan.fast_mode else ("default", "fast")
        raise CampaignError(
            f"this campaign runs in the {want} mode and this worker process in the {have} "
            "mode: start the workers with HELIAFC_FAST=1 exactly when the campaign has --fast"
        )


def run_chunk(
    plan: Plan,
    run_ids: Sequence[int],
    run_fn: RunFn | None,
    runs_dir: str | None,
    batch_fn: BatchFn | None = None,
) -> list[dict[str, Any]]:
    """The unit of work: the runs ``run_ids``, their records in order.

    With ``run_fn`` the runs execute one by one (:func:`run_one`); without it,
    as batches (:func:`run_batched`, with ``batch_fn`` or ``simulate_batch``).
    With ``runs_dir`` each record is written there as soon as it is known (the
    records of a batched chunk by :data:`WRITERS` threads at once), and an empty
    marker ``.inflight/<id>`` beside ``runs/`` exists while the run is executing
    (for a batch: every run of the chunk, until its record is written), so the
    parent knows which runs a crashed worker was executing.
    Without it (Dask), the caller writes the records.
    """
    check_mode(plan)
    rdir = None if runs_dir is None else Path(runs_dir)
    markers = {i: None if rdir is None else rdir.parent / INFLIGHT_DIR / str(i) for i in run_ids}

    def done(record: dict[str, Any]) -> dict[str, Any]:
        marker = markers[record["run"]]
        if rdir is not None and marker is not None:
            write_record(rdir, record)
            marker.unlink(missing_ok=True)
        return record

    if run_fn is not None:
        records = []
        for run_id in run_ids:
            marker = markers[run_id]
            if marker is not None:
                marker.touch()
            records.append(done(run_one(plan, run_id, run_fn)))
        return records
    for marker in markers.values():
        if marker is not None:
            marker.touch()
    records = run_batched(plan, run_ids, batch_fn)
    if rdir is None or len(records) < 2:
        return [done(record) for record in records]
    with ThreadPoolExecutor(max_workers=min(WRITERS, len(records))) as writers:
        return list(writers.map(done, records))


def ignore_sigint() -> None:
    """Initializer of a worker process: Ctrl-C goes to the whole process group, the parent
    handles it and stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
