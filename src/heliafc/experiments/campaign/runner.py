""":func:`run_campaign`: check the arguments, prepare the directory, execute, write outputs."""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.executors import (
    EXECUTORS,
    Work,
    connect_dask,
    execute_dask,
    execute_process,
    execute_serial,
)
from heliafc.experiments.campaign.outputs import finalize
from heliafc.experiments.campaign.seeding import VarySpec, as_vary, get_parameter
from heliafc.experiments.campaign.store import fingerprint, load_records, new_manifest, prepare_dir
from heliafc.experiments.campaign.worker import BatchFn, Plan, RunFn
from heliafc.params import Helicopter, load_helicopter
from heliafc.support.progress import progress_bar
from heliafc.support.provenance import fast_mode_entry

__all__ = [
    "BATCH_CHUNK",
    "RUN_CHUNK",
    "CampaignSummary",
    "as_scenario",
    "campaign_plan",
    "default_chunk_size",
    "default_workers",
    "inert_parameters",
    "run_campaign",
]

#: Most runs in a unit of work when they execute as batches (docs/montecarlo.md, Speed).
BATCH_CHUNK = 64
#: Most runs in a unit of work when they execute one by one (a custom ``run_fn``).
RUN_CHUNK = 8


@dataclass(frozen=True)
class CampaignSummary:
    """What :func:`run_campaign` did.

    Attributes
    ----------
    out_dir : Path
        Campaign directory.
    runs : int
        Runs in the campaign.
    new_runs : int
        Runs executed by this call (the others were on disk: resume or extension).
    elapsed : float
        Wall time of this call, s.
    summary : dict
        The content of ``summary.json``.
    files : dict
        Output name -> path (``csv``, ``summary``, ``parquet``, figures).
    """

    out_dir: Path
    runs: int
    new_runs: int
    elapsed: float
    summary: dict[str, Any]
    files: dict[str, Path]

    @property
    def counts(self) -> dict[str, dict[str, int]]:
        """``{controller: {"ok": n, "heading_lost": n, "diverged": n, "failed": n}}``."""
        return {c: dict(v["counts"]) for c, v in self.summary["controllers"].items()}


def as_scenario(scenario: Any) -> Any:
    """``scenario`` itself, or the scenario loaded from a shipped name or TOML path."""
    if isinstance(scenario, str | Path):
        from heliafc.experiments.scenario import load_scenario

        return load_scenario(scenario)
    return scenario


def inert_parameters(scenario: Any, vary: Sequence[VarySpec]) -> list[str]:
    """Varied names that cannot change this scenario's runs.

    Draws change the plant only (the controller keeps the nominal design model),
    and the truth model uses the S constants of Eq. (30) only with the ``linear``
    rotor or the ``design`` plant; with ``bemt`` or ``printed`` an ``S_*`` draw
    changes nothing.
    """
    sc = as_scenario(scenario)
    if sc.plant == "design" or sc.rotor == "linear":
        return []
    return [v.name for v in vary if v.name.startswith("S_")]


def _helicopter_of(scenario: Any) -> Helicopter:
    if hasattr(scenario, "load_helicopter"):
        heli: Helicopter = scenario.load_helicopter()
        return heli
    return load_helicopter(getattr(scenario, "helicopter", "paper"))


def default_workers() -> int:
    """The worker processes a campaign uses by default: the usable cores."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def default_chunk_size(todo: int, workers: int, batched: bool) -> int:
    """Runs per unit of work: batched, at most :data:`BATCH_CHUNK` and at least two chunks
    per worker; one by one, at most :data:`RUN_CHUNK` and at least four chunks per worker
    (so every worker stays busy to the end)."""
    cap, per_worker = (BATCH_CHUNK, 2) if batched else (RUN_CHUNK, 4)
    return max(1, min(cap, math.ceil(todo / (per_worker * workers))))


def _is_int(x: Any, minimum: int) -> bool:
    return not isinstance(x, bool) and isinstance(x, int | np.integer) and bool(x >= minimum)


def _check_arguments(
    runs: Any,
    seed: Any,
    executor: str,
    scheduler: str | None,
    workers: Any,
    chunk_size: Any,
    trace: tuple[Any, Any],
) -> None:
    """Refuse bad arguments of :func:`run_campaign` with a one-line message."""
    if not _is_int(runs, 1):
        raise CampaignError(f"--runs must be an integer >= 1, got {runs!r}")
    if not _is_int(seed, 0):
        raise CampaignError(f"--seed must be an integer >= 0, got {seed!r}")
    if executor not in EXECUTORS:
        raise CampaignError(f"--executor: allowed {', '.join(EXECUTORS)}, got {executor!r}")
    if scheduler and executor != "dask":
        raise CampaignError("--scheduler needs --executor dask")
    if workers is not None and not _is_int(workers, 1):
        raise CampaignError(f"--workers must be an integer >= 1, got {workers!r}")
    if chunk_size is not None and not _is_int(chunk_size, 1):
        raise CampaignError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    if not _is_int(trace[0], 0):
        raise CampaignError(f"--trace-runs must be an integer >= 0, got {trace[0]!r}")
    if not _is_int(trace[1], 2):
        raise CampaignError(f"trace_points must be an integer >= 2, got {trace[1]!r}")


def campaign_plan(
    scen: Any, specs: tuple[VarySpec, ...], seed: int, runs: int, trace: tuple[int, int]
) -> Plan:
    """The :class:`Plan` of a campaign of ``runs`` runs of the scenario ``scen`` with the
    ranges ``specs`` and the campaign seed ``seed``; ``trace``: (trace runs, trace points).

    Raises
    ------
    CampaignError
        A range of a parameter that is 0, a scenario without controllers.
    """
    heli = _helicopter_of(scen)
    nominal = {s.name: get_parameter(heli, s.name) for s in specs}
    for s in specs:
        if nominal[s.name] == 0.0:
            raise CampaignError(
                f"--vary {s}: parameter {s.name!r} is 0 in this helicopter; "
                "a relative range has no effect"
            )
    controllers = tuple(scen.controllers)
    if not controllers:
        raise CampaignError(f"scenario {scen.name!r} lists no controllers")
    configs = tuple(
        (c, dataclasses.replace(scen.sim_config(c), record_every=0)) for c in controllers
    )
    return Plan(
        helicopter=heli,
        configs=configs,
        vary=specs,
        nominal=tuple(nominal.items()),
        seed=int(seed),
        trace_runs=min(trace[0], int(runs)),
        trace_points=trace[1],
        design=scen.load_design() if hasattr(scen, "load_design") else None,
        fast_mode=bool(fast_mode_entry()),
    )


def run_campaign(
    scenario: Any,
    runs: int,
    out_dir: str | Path,
    *,
    vary: Iterable[str | VarySpec] = (),
    seed: int = 0,
    workers: int | None = None,
    executor: str = "process",
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    run_fn: RunFn | None = None,
    batch_fn: BatchFn | None = None,
    chunk_size: int | None = None,
    trace_runs: int = 50,
    trace_points: int = 201,
    figures: bool = True,
) -> CampaignSummary:
    """Run a Monte Carlo campaign of a scenario and write its tables and figures.

    Parameters
    ----------
    scenario : Scenario, str or Path
        A :class:`~heliafc.experiments.scenario.Scenario` (anything with
        ``name``, ``controllers`` and ``sim_config(controller)``), a shipped
        scenario name or a TOML path.
    runs : int
        Number of runs, >= 1. Run ids are ``0 .. runs-1``.
    out_dir : str or Path
        Campaign directory: new or empty, or (with ``resume``) the directory
        of the same campaign.
    vary : iterable of str or VarySpec
        Relative uniform parameter ranges, e.g. ``["mass=10%", "Ixx=20%"]``.
    seed : int
        Campaign seed (>= 0); all noise seeds and draws derive from it.
    workers : int, optional
        Worker processes (default: the usable cores). For ``"dask"`` without
        ``scheduler``: workers of the local cluster started for the campaign.
    executor : {"process", "dask", "serial"}
        ``process``: local worker processes with crash isolation; ``dask``: a
        ``dask.distributed`` cluster at ``scheduler`` (or a local one);
        ``serial``: in this process, for debugging (no crash isolation).
    scheduler : str, optional
        Dask scheduler address, e.g. ``"tcp://10.0.0.5:8786"``.
    resume : bool
        Finish an interrupted campaign in ``out_dir`` (only missing runs are
        run), or extend a campaign to more ``runs`` (runs on disk are kept).
    progress : bool
        Show a progress bar on stderr.
    run_fn : callable, optional
        ``run_fn(helicopter, config) -> Result``, called once per run and
        controller. Must be picklable for process and dask. Default: the runs of
        a unit of work execute as batches of ``batch_fn``.
    batch_fn : callable, optional
        ``batch_fn(helicopters, configs) -> [Result]``, called once per unit of
        work and controller when ``run_fn`` is not given; default
        :func:`heliafc.sim.batch.simulate_batch` with the design model. Must be
        picklable for process and dask.
    chunk_size : int, optional
        Runs per unit of work (default :func:`default_chunk_size`).
    trace_runs : int
        Runs ``0 .. trace_runs-1`` also record a decimated position-error trace
        (``trace_points`` samples) for the envelope figure; 0 disables it.
    trace_points : int
        Samples of each trace over ``[0, duration]``.
    figures : bool
        Write the PNG figures.

    Returns
    -------
    CampaignSummary

    Raises
    ------
    CampaignError
        Bad arguments, a directory that holds another campaign (or this one
        with more runs), a Dask problem.
    KeyboardInterrupt
        After stopping the workers; every finished run is on disk.
    """
    t0 = time.perf_counter()
    if run_fn is not None and batch_fn is not None:
        raise CampaignError("give run_fn or batch_fn, not both")
    _check_arguments(
        runs, seed, executor, scheduler, workers, chunk_size, (trace_runs, trace_points)
    )
    specs = as_vary(vary)
    scen = as_scenario(scenario)
    plan = campaign_plan(scen, specs, int(seed), int(runs), (int(trace_runs), int(trace_points)))
    identity = {
        "scenario": scen.name,
        "scenario_source": str(getattr(scen, "source", "")),
        "fingerprint": fingerprint(plan.helicopter, plan.configs),
        "controllers": [c for c, _ in plan.configs],
        "seed": int(seed),
        "vary": [str(s) for s in specs],
        **fast_mode_entry(),
    }
    manifest = new_manifest(identity, int(runs), int(trace_runs))
    out = Path(out_dir)
    client = connect_dask(scheduler) if executor == "dask" else None  # before touching out
    try:
        prepare_dir(out, manifest, resume, int(trace_runs))
        done = set(load_records(out, runs))
        todo = [i for i in range(runs) if i not in done]
        n_workers = workers or default_workers()
        size = chunk_size or default_chunk_size(len(todo), n_workers, run_fn is None)
        if todo:
            bar = progress_bar(scen.name, runs, progress, completed=len(done), remaining=True)
            with bar as advance:
                work = Work(plan, run_fn, out, n_workers, size, advance, batch_fn)
                if executor == "serial":
                    execute_serial(work, todo)
                elif executor == "dask":
                    dask_client, client = client, None  # execute_dask closes it
                    execute_dask(work, todo, dask_client)
                else:
                    execute_process(work, todo)
    finally:
        if client is not None:
            client.close()
    summary, files, records, env = finalize(out, plan, manifest)
    if figures:
        from heliafc.experiments.campaign.figures import draw_figures

        files.update(draw_figures(out, records, [c for c, _ in plan.configs], env))
    return CampaignSummary(
        out_dir=out,
        runs=int(runs),
        new_runs=len(todo),
        elapsed=time.perf_counter() - t0,
        summary=summary,
        files=files,
    )
