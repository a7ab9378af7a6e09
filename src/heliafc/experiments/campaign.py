"""Monte Carlo campaigns: many seeded runs of a scenario, in parallel, resumable.

A campaign runs one scenario ``runs`` times. Run ``i`` gets its own noise seed
and, optionally, helicopter parameters drawn uniformly within relative ranges
(``--vary mass=10%``); every controller of the scenario runs on the same seed
and the same draw, so controllers are compared on common random numbers.

Seeding
-------
Everything derives from one integer ``seed`` through
:class:`numpy.random.SeedSequence` spawn keys, so a run's inputs depend only on
``(seed, run id)``, never on the number of runs, workers or chunking:

* noise seed of run ``i``: ``SeedSequence(seed, spawn_key=(0, i))``, i.e. the
  ``i``-th child of the first child of ``SeedSequence(seed)``, reduced to a
  32-bit integer (recorded in the table);
* parameter draw of run ``i``, parameter ``p``:
  ``SeedSequence(seed, spawn_key=(1, i, crc32(p)))``, one uniform variate
  ``u`` in [-1, 1), value ``nominal * (1 + range * u)``. Adding or removing
  another ``--vary`` leaves the draws of ``p`` unchanged.

Durability and faults
---------------------
Each finished run is one JSON file ``runs/run_NNNNNN.json``, written to a
temporary file, fsynced and renamed into place, so a crash never leaves a
half-written run. A run that diverges is an ordinary row. A worker process that
dies (segfault, ``os._exit``, OOM kill) costs only the runs it was executing:
they are retried once, one at a time in a fresh single-worker pool (so the
culprit is known exactly), and recorded as ``failed`` if they crash again.
``resume=True`` runs only the missing run ids; the final ``runs.csv`` is then
byte-identical to the one of an uninterrupted campaign.

See ``docs/montecarlo.md`` for the user documentation.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import hashlib
import io
import json
import math
import multiprocessing
import os
import re
import signal
import sys
import time
import zlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from heliafc.params import Helicopter, ParameterError, load_helicopter, scalar_parameter_names
from heliafc.sim.config import SimConfig

__all__ = [
    "ALIASES",
    "EXECUTORS",
    "CampaignError",
    "CampaignSummary",
    "RunFn",
    "VarySpec",
    "add_montecarlo_arguments",
    "draw_parameters",
    "load_records",
    "main_montecarlo",
    "parse_vary",
    "run_campaign",
    "run_seed",
]

#: Friendly names accepted by ``--vary`` besides :func:`heliafc.params.scalar_parameter_names`.
ALIASES: dict[str, str] = {"mass": "m"}
EXECUTORS = ("process", "dask", "serial")
STATUSES = ("ok", "diverged", "failed")
#: Metrics summarised in ``summary.json``.
SUMMARY_METRICS = ("E_position_m", "E_yaw_rad")
FORMAT_VERSION = 1
RUNS_DIR = "runs"
INFLIGHT_DIR = ".inflight"
#: Consecutive pool crashes without any finished run after which a campaign gives up.
MAX_FRUITLESS_CRASHES = 10

_VARY_RE = re.compile(
    r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*%\s*$"
)


class CampaignError(ValueError):
    """A campaign cannot be set up or resumed; ``str(exc)`` is one line."""


class RunFn(Protocol):
    """What a campaign calls for one controller of one run (``heliafc.sim.simulate``).

    The returned object has ``.status`` (an enum with ``.value`` in ``{"ok",
    "diverged"}``, or that string), ``.reason`` (str), ``.t_end`` (s) and
    ``.metrics`` (a dict of floats, possibly nested one level). A function used
    with ``executor="process"`` or ``"dask"`` must be picklable (module level).
    """

    def __call__(self, helicopter: Helicopter, config: SimConfig, /) -> Any: ...


# ---------------------------------------------------------------------------
# Parameter ranges and seeds


@dataclass(frozen=True)
class VarySpec:
    """A relative uniform range of one scalar helicopter parameter.

    Parameters
    ----------
    name : str
        Canonical parameter name (an entry of :func:`~heliafc.params.scalar_parameter_names`).
    rel : float
        Half-width relative to the nominal value: the value is drawn uniformly
        in ``nominal * [1 - rel, 1 + rel)``; ``0 < rel < 1``.
    """

    name: str
    rel: float

    def __str__(self) -> str:
        return f"{self.name}={_fmt_pct(self.rel)}%"


def _fmt_pct(rel: float) -> str:
    return f"{rel * 100.0:.12g}"


def parse_vary(text: str) -> VarySpec:
    """Parse one ``--vary`` argument such as ``"mass=10%"``, ``"Ixx=20%"``, ``"S_TM1=5%"``.

    Parameters
    ----------
    text : str
        ``NAME=PCT%`` with ``NAME`` a scalar parameter name (or ``mass``) and
        ``0 < PCT < 100``.

    Returns
    -------
    VarySpec

    Raises
    ------
    CampaignError
        One line naming the argument and what is allowed.
    """
    m = _VARY_RE.match(text)
    if m is None:
        raise CampaignError(
            f"--vary {text!r}: expected NAME=PCT% with 0 < PCT < 100, e.g. mass=10% or Ixx=20%"
        )
    raw, pct = m.group(1), float(m.group(2))
    names = scalar_parameter_names()
    name = ALIASES.get(raw, raw)
    if name not in names:
        allowed = ", ".join([*ALIASES, *names])
        raise CampaignError(f"--vary {text!r}: unknown parameter {raw!r} (allowed: {allowed})")
    if not 0.0 < pct < 100.0:
        raise CampaignError(f"--vary {text!r}: range must satisfy 0 < PCT < 100, got {pct:g}%")
    return VarySpec(name=name, rel=pct / 100.0)


def _as_vary(vary: Iterable[str | VarySpec]) -> tuple[VarySpec, ...]:
    specs = tuple(v if isinstance(v, VarySpec) else parse_vary(v) for v in vary)
    seen: set[str] = set()
    for s in specs:
        if s.name in seen:
            raise CampaignError(f"--vary {s}: parameter {s.name!r} is given more than once")
        seen.add(s.name)
    return specs


def get_parameter(helicopter: Helicopter, name: str) -> float:
    """Nominal value of a scalar parameter, by the names of :meth:`Helicopter.replace`."""
    if name == "g":
        return float(helicopter.g)
    for group, prefix in (("main_rotor", "main_"), ("tail_rotor", "tail_")):
        if name.startswith(prefix) and hasattr(getattr(helicopter, group), name[len(prefix) :]):
            return float(getattr(getattr(helicopter, group), name[len(prefix) :]))
    for group in ("body", "simplified_aero"):
        if hasattr(getattr(helicopter, group), name):
            return float(getattr(getattr(helicopter, group), name))
    raise CampaignError(f"unknown helicopter parameter {name!r}")


def run_seed(seed: int, run_id: int) -> int:
    """Noise seed of run ``run_id`` of a campaign seeded with ``seed`` (32-bit integer).

    ``SeedSequence(seed, spawn_key=(0, run_id))``: the ``run_id``-th child of
    ``SeedSequence(seed).spawn(2)[0]``.
    """
    ss = np.random.SeedSequence(seed, spawn_key=(0, run_id))
    return int(ss.generate_state(1, np.uint32)[0])


def draw_parameters(
    seed: int, run_id: int, vary: Sequence[VarySpec], nominal: Mapping[str, float]
) -> dict[str, float]:
    """Parameter values of run ``run_id``: ``nominal * (1 + rel * u)``, ``u ~ U[-1, 1)``.

    Parameters
    ----------
    seed, run_id : int
        Campaign seed and run id.
    vary : sequence of VarySpec
        The ranges; each parameter has its own stream,
        ``SeedSequence(seed, spawn_key=(1, run_id, crc32(name)))``.
    nominal : mapping
        Nominal value of each varied parameter.

    Returns
    -------
    dict
        ``{name: value}`` in the order of ``vary``.
    """
    out: dict[str, float] = {}
    for spec in vary:
        key = zlib.crc32(spec.name.encode())
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1, run_id, key)))
        u = float(rng.uniform(-1.0, 1.0))
        out[spec.name] = float(nominal[spec.name]) * (1.0 + spec.rel * u)
    return out


# ---------------------------------------------------------------------------
# What a worker executes


@dataclass(frozen=True)
class _Plan:
    """Everything a worker needs; picklable, no scenario object."""

    helicopter: Helicopter
    configs: tuple[tuple[str, SimConfig], ...]
    vary: tuple[VarySpec, ...]
    nominal: tuple[tuple[str, float], ...]
    seed: int
    trace_runs: int
    trace_points: int


def _one_line(text: str) -> str:
    return " ".join(str(text).split())[:500]


def _scalar(value: Any) -> Any:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if value is None:
        return None
    return _one_line(str(value))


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


def _failed_entry(reason: str) -> dict[str, Any]:
    return {"status": "failed", "reason": _one_line(reason), "t_end": None, "metrics": {}}


def _default_run_fn(nominal: Helicopter) -> RunFn:
    """``heliafc.sim.simulate`` with the controller designed on the nominal helicopter, so a
    parameter draw is an error of the plant that the controller does not know about."""
    import functools
    import importlib

    fn: RunFn = functools.partial(importlib.import_module("heliafc.sim").simulate, design=nominal)
    return fn


def _run_one(plan: _Plan, run_id: int, run_fn: RunFn | None) -> dict[str, Any]:
    """One run: every controller on the run's seed and parameter draw."""
    fn = _default_run_fn(plan.helicopter) if run_fn is None else run_fn
    seed = run_seed(plan.seed, run_id)
    params = draw_parameters(plan.seed, run_id, plan.vary, dict(plan.nominal))
    record: dict[str, Any] = {"run": run_id, "seed": seed, "params": params, "controllers": {}}
    traced = run_id < plan.trace_runs
    traces: dict[str, list[float]] = {}
    try:
        heli = plan.helicopter.replace(**params) if params else plan.helicopter
    except ParameterError as exc:
        for ctrl, _ in plan.configs:
            record["controllers"][ctrl] = _failed_entry(f"parameter draw invalid: {exc}")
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
                "reason": _one_line(getattr(result, "reason", "") or ""),
                "t_end": _scalar(getattr(result, "t_end", None)),
                "metrics": _flatten(getattr(result, "metrics", {}) or {}),
            }
            if traced:
                tr = _trace(result, config, plan.trace_points)
                if tr is not None:
                    traces[ctrl] = tr
        except Exception as exc:  # a run that raises is recorded, the campaign goes on
            entry = _failed_entry(f"{type(exc).__name__}: {exc}")
        record["controllers"][ctrl] = entry
    if traces:
        record["trace"] = traces
    return record


def _run_file(runs_dir: Path, run_id: int) -> Path:
    return runs_dir / f"run_{run_id:06d}.json"


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` via a fsynced temporary file and :func:`os.replace`."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _write_record(runs_dir: Path, record: dict[str, Any]) -> None:
    _write_atomic(_run_file(runs_dir, record["run"]), json.dumps(record, sort_keys=True) + "\n")


def _run_chunk(
    plan: _Plan, run_ids: Sequence[int], run_fn: RunFn | None, runs_dir: str | None
) -> list[dict[str, Any]]:
    """Worker task: several runs. With ``runs_dir`` each run is written as it finishes.

    Before a run starts, an empty marker ``.inflight/<id>`` is created next to
    ``runs/`` and removed after its file is written, so the parent knows which
    runs a crashed worker was executing.
    """
    records = []
    rdir = None if runs_dir is None else Path(runs_dir)
    for run_id in run_ids:
        marker = None
        if rdir is not None:
            marker = rdir.parent / INFLIGHT_DIR / str(run_id)
            marker.touch()
        record = _run_one(plan, run_id, run_fn)
        if rdir is not None and marker is not None:
            _write_record(rdir, record)
            marker.unlink(missing_ok=True)
        records.append(record)
    return records


def _worker_init() -> None:
    # Ctrl-C goes to the whole process group: let the parent handle it and stop us.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# ---------------------------------------------------------------------------
# Campaign directory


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
        Runs executed by this call (the others were on disk: ``resume``).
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
        """``{controller: {"ok": n, "diverged": n, "failed": n}}``."""
        return {c: dict(v["counts"]) for c, v in self.summary["controllers"].items()}


def _git_revision() -> str | None:
    try:
        import subprocess

        root = Path(__file__).resolve().parents[3]
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
        return out.stdout.strip() or None
    except (OSError, ValueError, Exception):
        return None


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("heliafc")
    except Exception:
        return "unknown"


def _fingerprint(helicopter: Helicopter, configs: Sequence[tuple[str, SimConfig]]) -> str:
    heli = dataclasses.replace(helicopter, source="")
    text = repr(heli) + repr(tuple(configs))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


_IDENTITY_KEYS = ("scenario", "fingerprint", "controllers", "runs", "seed", "vary", "trace_runs")


def _prepare_dir(out: Path, manifest: dict[str, Any], resume: bool) -> None:
    path = out / "campaign.json"
    if path.exists():
        if not resume:
            raise CampaignError(
                f"--out {out}: already holds a campaign; add --resume to finish it "
                "or choose another directory"
            )
        try:
            old = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise CampaignError(f"--resume: cannot read {path} ({exc})") from None
        for key in _IDENTITY_KEYS:
            if old.get(key) != manifest[key]:
                what = "scenario content" if key == "fingerprint" else key
                raise CampaignError(
                    f"--resume: {out} holds a different campaign ({what}: "
                    f"{json.dumps(old.get(key))} there, {json.dumps(manifest[key])} here); "
                    "use the original arguments or another --out"
                )
    else:
        if out.exists() and any(out.iterdir()):
            raise CampaignError(
                f"--out {out}: directory is not empty and holds no campaign.json; "
                "choose a new or empty directory"
            )
        out.mkdir(parents=True, exist_ok=True)
        _write_atomic(path, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    (out / RUNS_DIR).mkdir(exist_ok=True)
    inflight = out / INFLIGHT_DIR
    inflight.mkdir(exist_ok=True)
    for stale in inflight.iterdir():
        stale.unlink(missing_ok=True)
    for tmp in (out / RUNS_DIR).glob(".*.tmp"):
        tmp.unlink(missing_ok=True)


def load_records(out_dir: str | Path, runs: int | None = None) -> dict[int, dict[str, Any]]:
    """Finished runs of a campaign directory, ``{run id: record}``.

    Unreadable files (which atomic writes should never leave) are ignored and
    their runs count as missing. ``runs`` limits the ids to ``range(runs)``.
    """
    records: dict[int, dict[str, Any]] = {}
    rdir = Path(out_dir) / RUNS_DIR
    if not rdir.is_dir():
        return records
    for path in rdir.glob("run_*.json"):
        try:
            rec = json.loads(path.read_text())
            run_id = int(rec["run"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if path.name == f"run_{run_id:06d}.json" and (runs is None or run_id < runs):
            records[run_id] = rec
    return records


def _done_ids(runs_dir: Path, ids: Iterable[int]) -> set[int]:
    return {i for i in ids if _run_file(runs_dir, i).exists()}


# ---------------------------------------------------------------------------
# Executors


class _Progress:
    """A rich progress bar (runs done, rate, time left), or nothing."""

    def __init__(self, total: int, done: int, enabled: bool, label: str) -> None:
        self._bar: Any = None
        self._task: Any = None
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            ProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.text import Text

        class RateColumn(ProgressColumn):
            def render(self, task: Any) -> Text:
                speed = task.finished_speed or task.speed
                return Text("-- runs/s" if speed is None else f"{speed:.1f} runs/s")

        self._bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("runs"),
            RateColumn(),
            TimeElapsedColumn(),
            TextColumn("elapsed,"),
            TimeRemainingColumn(),
            TextColumn("left"),
            console=Console(stderr=True),
            transient=False,
        )
        self._bar.start()
        self._task = self._bar.add_task(label, total=total, completed=done)

    def advance(self, n: int) -> None:
        if self._bar is not None and n:
            self._bar.advance(self._task, n)

    def update_to(self, completed: int) -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=completed)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def _chunks(ids: Sequence[int], size: int) -> Iterator[list[int]]:
    for k in range(0, len(ids), size):
        yield list(ids[k : k + size])


def _mp_context() -> Any:
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


def _crashed_record(plan: _Plan, run_id: int, reason: str) -> dict[str, Any]:
    return {
        "run": run_id,
        "seed": run_seed(plan.seed, run_id),
        "params": draw_parameters(plan.seed, run_id, plan.vary, dict(plan.nominal)),
        "controllers": {c: _failed_entry(reason) for c, _ in plan.configs},
    }


_CRASH_REASON = "worker process died while running it, twice"


def _execute_process(
    plan: _Plan,
    todo: list[int],
    run_fn: RunFn | None,
    out: Path,
    workers: int,
    chunk_size: int,
    progress: _Progress,
) -> None:
    """Process-pool execution with crash isolation (see the module docstring)."""
    runs_dir = out / RUNS_DIR
    inflight = out / INFLIGHT_DIR
    attempts: dict[int, int] = {}
    normal, retry = list(todo), list[int]()
    fruitless = 0
    while normal or retry:
        first_pass = bool(normal)
        ids = normal if first_pass else retry
        n_workers, size = (min(workers, len(ids)), chunk_size) if first_pass else (1, 1)
        before = len(_done_ids(runs_dir, ids))
        broken = _pool_round(plan, ids, run_fn, runs_dir, n_workers, size, progress)
        done = _done_ids(runs_dir, ids)
        remaining = [i for i in ids if i not in done]
        if not broken:
            if remaining:  # pragma: no cover - a worker returned without writing
                raise CampaignError(f"internal error: runs {remaining[:5]} vanished")
            if first_pass:
                normal = []
            else:
                retry = []
            continue
        progress.update_to(len(list(runs_dir.glob("run_*.json"))))
        fruitless = 0 if len(done) > before else fruitless + 1
        if fruitless >= MAX_FRUITLESS_CRASHES:
            raise CampaignError(
                f"workers crashed {fruitless} times in a row without finishing a run; "
                f"finished runs are kept in {out}"
            )
        started = [i for i in remaining if (inflight / str(i)).exists()]
        unstarted = [i for i in remaining if i not in started]
        again: list[int] = []
        for i in started:
            (inflight / str(i)).unlink(missing_ok=True)
            attempts[i] = attempts.get(i, 0) + 1
            if attempts[i] >= 2:
                _write_record(runs_dir, _crashed_record(plan, i, _CRASH_REASON))
                progress.advance(1)
            else:
                again.append(i)
        if first_pass:
            normal, retry = unstarted, retry + again
        else:
            retry = unstarted + again


def _pool_round(
    plan: _Plan,
    ids: list[int],
    run_fn: RunFn | None,
    runs_dir: Path,
    workers: int,
    size: int,
    progress: _Progress,
) -> bool:
    """Run ``ids`` on a fresh pool; ``True`` if the pool broke (a worker died)."""
    pool = ProcessPoolExecutor(
        max_workers=max(1, workers), mp_context=_mp_context(), initializer=_worker_init
    )
    ok = False
    try:
        futures: set[Future[list[dict[str, Any]]]] = {
            pool.submit(_run_chunk, plan, chunk, run_fn, str(runs_dir))
            for chunk in _chunks(ids, size)
        }
        while futures:
            finished, futures = wait(futures, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in finished:
                try:
                    records = fut.result()
                except BrokenProcessPool:
                    return True
                progress.advance(len(records))
        ok = True
        return False
    finally:
        if ok:
            pool.shutdown(wait=True)
        else:
            _stop_pool(pool)
            # a worker killed while writing leaves its temporary file, never a run file
            for tmp in runs_dir.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)


#: Seconds to wait for a ``--scheduler`` to answer before giving up.
SCHEDULER_TIMEOUT_S = 30.0


def _connect_dask(scheduler: str | None) -> Any:
    """A ``distributed.Client`` of ``scheduler``, or ``None`` without one (a local
    cluster is started later, when there are runs to do).

    Called before anything is written to the campaign directory, so that a
    missing ``distributed`` or an unreachable scheduler leaves ``--out`` untouched.
    """
    try:
        from distributed import Client
    except ImportError:
        raise CampaignError(
            "--executor dask needs dask.distributed: pip install 'heliafc[cluster]'"
        ) from None
    if not scheduler:
        return None
    try:
        return Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise CampaignError(f"--scheduler {scheduler}: cannot connect ({exc})") from None


def _execute_dask(
    plan: _Plan,
    todo: list[int],
    run_fn: RunFn | None,
    out: Path,
    workers: int,
    chunk_size: int,
    client: Any,
    progress: _Progress,
) -> None:
    """Dask execution: chunks as tasks; a chunk lost to dying workers is retried once, run by run.

    Dask itself reschedules a task whose worker died up to
    ``distributed.scheduler.allowed-failures`` times before it reports
    ``KilledWorker``; the campaign then retries the chunk's runs one by one and
    records those that are lost again as ``failed``. Results travel back to
    this process, which writes the run files (workers need no shared disk).

    ``client``: from :func:`_connect_dask` (closed here), or ``None`` to run on
    a local cluster of ``workers`` processes started for the campaign.
    """
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_as_completed
    from distributed.scheduler import KilledWorker

    runs_dir = out / RUNS_DIR
    cluster = None
    if client is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    futures: dict[Any, tuple[list[int], bool]] = {}
    try:
        plan_f = client.scatter(plan, broadcast=True)
        for chunk in _chunks(todo, chunk_size):
            fut = client.submit(_run_chunk, plan_f, chunk, run_fn, None, pure=False)
            futures[fut] = (chunk, False)
        ac = dask_as_completed(list(futures))
        for fut in ac:
            chunk, is_retry = futures.pop(fut)
            try:
                records = fut.result()
            except KilledWorker:
                if is_retry:
                    for i in chunk:
                        _write_record(runs_dir, _crashed_record(plan, i, _CRASH_REASON))
                    progress.advance(len(chunk))
                else:
                    for i in chunk:
                        nf = client.submit(_run_chunk, plan_f, [i], run_fn, None, pure=False)
                        futures[nf] = ([i], True)
                        ac.add(nf)
                continue
            except Exception as exc:
                raise CampaignError(
                    f"dask task failed: {type(exc).__name__}: {_one_line(str(exc))}"
                ) from None
            for rec in records:
                _write_record(runs_dir, rec)
            progress.advance(len(records))
    finally:
        if futures:
            client.cancel(list(futures))
        client.close()
        if cluster is not None:
            cluster.close()


def _execute_serial(
    plan: _Plan, todo: list[int], run_fn: RunFn | None, out: Path, progress: _Progress
) -> None:
    for i in todo:
        _write_record(out / RUNS_DIR, _run_one(plan, i, run_fn))
        progress.advance(1)


# ---------------------------------------------------------------------------
# Tables, summary, figures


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
        entry = rec["controllers"].get(ctrl, _failed_entry("missing"))
        row[f"{ctrl}.status"] = entry["status"]
        row[f"{ctrl}.reason"] = entry["reason"]
        row[f"{ctrl}.t_end"] = entry["t_end"]
        for k, v in entry["metrics"].items():
            row[f"{ctrl}.{k}"] = v
    return row


def _table(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], vary: Sequence[VarySpec]
) -> tuple[list[str], list[dict[str, Any]]]:
    cols = _columns(records, controllers, vary)
    return cols, [_row(r, controllers) for r in records]


def _write_csv(path: Path, cols: list[str], rows: list[dict[str, Any]]) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in rows:
        w.writerow([_fmt_cell(row.get(c)) for c in cols])
    _write_atomic(path, buf.getvalue())


def _write_parquet(path: Path, cols: list[str], rows: list[dict[str, Any]]) -> bool:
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
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(pa.table(data), tmp)
    os.replace(tmp, path)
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


def _metric(rec: dict[str, Any], ctrl: str, name: str) -> float | None:
    entry = rec["controllers"].get(ctrl, {})
    if entry.get("status") != "ok":
        return None
    v = entry.get("metrics", {}).get(name)
    return float(v) if isinstance(v, int | float) else None


def _summary(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], manifest: dict[str, Any]
) -> dict[str, Any]:
    per: dict[str, Any] = {}
    for ctrl in controllers:
        counts = dict.fromkeys(STATUSES, 0)
        for rec in records:
            st = rec["controllers"].get(ctrl, {}).get("status", "failed")
            counts[st if st in counts else "failed"] += 1
        entry: dict[str, Any] = {"counts": counts}
        for name in SUMMARY_METRICS:
            vals = [_metric(r, ctrl, name) for r in records]
            entry[name] = _stats([v for v in vals if v is not None])
        per[ctrl] = entry
    paired: dict[str, Any] = {}
    for a in controllers:
        for b in controllers:
            if a >= b:
                continue
            for name in SUMMARY_METRICS:
                pairs = [(_metric(r, a, name), _metric(r, b, name)) for r in records]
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


def _envelope(
    records: Sequence[dict[str, Any]], controllers: Sequence[str], duration: float, points: int
) -> dict[str, np.ndarray] | None:
    data: dict[str, np.ndarray] = {"t": np.linspace(0.0, duration, points)}
    found = False
    for ctrl in controllers:
        tr = [r["trace"][ctrl] for r in records if ctrl in r.get("trace", {})]
        tr = [t for t in tr if len(t) == points]
        if not tr:
            continue
        found = True
        a = np.asarray(tr, dtype=float)
        with np.errstate(all="ignore"), _quiet_warnings():
            data[f"{ctrl}.n"] = np.asarray(len(tr))
            data[f"{ctrl}.min"] = np.nanmin(a, axis=0)
            data[f"{ctrl}.p05"] = np.nanpercentile(a, 5.0, axis=0)
            data[f"{ctrl}.median"] = np.nanmedian(a, axis=0)
            data[f"{ctrl}.p95"] = np.nanpercentile(a, 95.0, axis=0)
            data[f"{ctrl}.max"] = np.nanmax(a, axis=0)
    return data if found else None


@contextmanager
def _quiet_warnings() -> Iterator[None]:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _figures(
    out: Path,
    records: Sequence[dict[str, Any]],
    controllers: Sequence[str],
    envelope: dict[str, np.ndarray] | None,
) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files: dict[str, Path] = {}
    fig, axes = plt.subplots(1, len(SUMMARY_METRICS), figsize=(10, 4))
    for ax, name in zip(axes, SUMMARY_METRICS, strict=True):
        data = [[v for r in records if (v := _metric(r, c, name)) is not None] for c in controllers]
        labels = [f"{c}\n(n={len(d)})" for c, d in zip(controllers, data, strict=True)]
        if any(data):
            ax.boxplot([d if d else [np.nan] for d in data], showfliers=True)
            ax.set_xticks(range(1, len(controllers) + 1), labels)
            flat = [v for d in data for v in d if math.isfinite(v)]
            if flat and min(flat) > 0.0 and max(flat) > 30.0 * min(flat):
                ax.set_yscale("log")  # controllers orders of magnitude apart
        ax.set_title(name)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{len(records)} runs, ok runs only")
    fig.tight_layout()
    files["boxplot"] = out / "E_boxplot.png"
    fig.savefig(files["boxplot"], dpi=110)
    plt.close(fig)
    if envelope is not None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        t = envelope["t"]
        for k, ctrl in enumerate(controllers):
            if f"{ctrl}.median" not in envelope:
                continue
            color = f"C{k}"
            n = int(envelope[f"{ctrl}.n"])
            ax.fill_between(t, envelope[f"{ctrl}.min"], envelope[f"{ctrl}.max"], color=color,
                            alpha=0.12, lw=0)  # fmt: skip
            ax.fill_between(t, envelope[f"{ctrl}.p05"], envelope[f"{ctrl}.p95"], color=color,
                            alpha=0.3, lw=0)  # fmt: skip
            ax.plot(t, envelope[f"{ctrl}.median"], color=color, label=f"{ctrl} (n={n})")
        ax.set_yscale("log")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|position error| [m]")
        ax.set_title("position error: median, 5-95 % band, min-max")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        files["envelope"] = out / "position_error_envelope.png"
        fig.savefig(files["envelope"], dpi=110)
        plt.close(fig)
    return files


def _finalize(
    out: Path, plan: _Plan, manifest: dict[str, Any], figures: bool
) -> tuple[dict[str, Any], dict[str, Path]]:
    runs = int(manifest["runs"])
    by_id = load_records(out, runs)
    missing = [i for i in range(runs) if i not in by_id]
    if missing:  # pragma: no cover - guarded by the executors
        raise CampaignError(f"runs {missing[:5]} are missing in {out}; rerun with --resume")
    records = [by_id[i] for i in range(runs)]
    controllers = [c for c, _ in plan.configs]
    cols, rows = _table(records, controllers, plan.vary)
    files: dict[str, Path] = {"csv": out / "runs.csv"}
    _write_csv(files["csv"], cols, rows)
    if _write_parquet(out / "runs.parquet", cols, rows):
        files["parquet"] = out / "runs.parquet"
    summary = _summary(records, controllers, manifest)
    files["summary"] = out / "summary.json"
    _write_atomic(files["summary"], json.dumps(summary, indent=2, allow_nan=False) + "\n")
    duration = plan.configs[0][1].duration if plan.configs else 0.0
    env = _envelope(records, controllers, duration, plan.trace_points)
    if env is not None:
        files["envelope_data"] = out / "envelope.npz"
        arrays: dict[str, Any] = dict(env)
        np.savez_compressed(files["envelope_data"], **arrays)
    if figures:
        files.update(_figures(out, records, controllers, env))
    return summary, files


# ---------------------------------------------------------------------------
# The campaign


def _load(scenario: Any) -> Any:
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
    sc = _load(scenario)
    if sc.plant == "design" or sc.rotor == "linear":
        return []
    return [v.name for v in vary if v.name.startswith("S_")]


def _helicopter_of(scenario: Any) -> Helicopter:
    if hasattr(scenario, "load_helicopter"):
        heli: Helicopter = scenario.load_helicopter()
        return heli
    return load_helicopter(getattr(scenario, "helicopter", "paper"))


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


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
        ``process``: a local :class:`~concurrent.futures.ProcessPoolExecutor`;
        ``dask``: a ``dask.distributed`` cluster at ``scheduler`` (or a local
        one); ``serial``: in this process, for debugging (no crash isolation).
    scheduler : str, optional
        Dask scheduler address, e.g. ``"tcp://10.0.0.5:8786"``.
    resume : bool
        Finish an interrupted campaign in ``out_dir``: only missing runs are run.
    progress : bool
        Show a progress bar on stderr.
    run_fn : callable, optional
        ``run_fn(helicopter, config) -> Result``; default
        :func:`heliafc.sim.simulate`. Must be picklable for process and dask.
    chunk_size : int, optional
        Runs per task (default: about a quarter of the runs per worker, 1 to 8).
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
        Bad arguments, a directory that holds another campaign, a Dask problem.
    KeyboardInterrupt
        After stopping the workers; every finished run is on disk.
    """
    t0 = time.perf_counter()
    if isinstance(runs, bool) or not isinstance(runs, int | np.integer) or runs < 1:
        raise CampaignError(f"--runs must be an integer >= 1, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise CampaignError(f"--seed must be an integer >= 0, got {seed!r}")
    if executor not in EXECUTORS:
        raise CampaignError(f"--executor: allowed {', '.join(EXECUTORS)}, got {executor!r}")
    if scheduler and executor != "dask":
        raise CampaignError("--scheduler needs --executor dask")
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise CampaignError(f"--workers must be an integer >= 1, got {workers!r}")
    if chunk_size is not None and chunk_size < 1:
        raise CampaignError(f"chunk_size must be >= 1, got {chunk_size!r}")
    if trace_runs < 0 or trace_points < 2:
        raise CampaignError("trace_runs must be >= 0 and trace_points >= 2")
    specs = _as_vary(vary)
    scen = _load(scenario)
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
    plan = _Plan(
        helicopter=heli,
        configs=configs,
        vary=specs,
        nominal=tuple(nominal.items()),
        seed=int(seed),
        trace_runs=min(int(trace_runs), int(runs)),
        trace_points=int(trace_points),
    )
    manifest = {
        "format": FORMAT_VERSION,
        "scenario": scen.name,
        "scenario_source": str(getattr(scen, "source", "")),
        "fingerprint": _fingerprint(heli, configs),
        "controllers": list(controllers),
        "runs": int(runs),
        "seed": int(seed),
        "vary": [str(s) for s in specs],
        "trace_runs": plan.trace_runs,
        "heliafc_version": _version(),
        "git_revision": _git_revision(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    out = Path(out_dir)
    client = _connect_dask(scheduler) if executor == "dask" else None  # before touching out
    try:
        _prepare_dir(out, manifest, resume)
        done = set(load_records(out, runs))
        todo = [i for i in range(runs) if i not in done]
        n_workers = workers or _default_workers()
        size = chunk_size or max(1, min(8, math.ceil(len(todo) / (4 * n_workers))))
        bar = _Progress(runs, len(done), progress and bool(todo), scen.name)
        try:
            if todo:
                if executor == "serial":
                    _execute_serial(plan, todo, run_fn, out, bar)
                elif executor == "dask":
                    dask_client, client = client, None  # _execute_dask closes it
                    _execute_dask(plan, todo, run_fn, out, n_workers, size, dask_client, bar)
                else:
                    _execute_process(plan, todo, run_fn, out, n_workers, size, bar)
        finally:
            bar.close()
    finally:
        if client is not None:
            client.close()
    summary, files = _finalize(out, plan, manifest, figures)
    return CampaignSummary(
        out_dir=out,
        runs=int(runs),
        new_runs=len(todo),
        elapsed=time.perf_counter() - t0,
        summary=summary,
        files=files,
    )


# ---------------------------------------------------------------------------
# Command line


def add_montecarlo_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Register the options of ``heliafc montecarlo`` on ``parser``; returns it."""
    parser.add_argument("scenario", help="shipped scenario name (e.g. exp1) or TOML path")
    parser.add_argument("--runs", type=int, required=True, help="number of runs (>= 1)")
    parser.add_argument("--out", required=True, help="campaign directory (new, or with --resume)")
    parser.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: usable cores)"
    )
    parser.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="NAME=PCT%",
        help="uniform relative range of a parameter, e.g. mass=10%%, Ixx=20%%, S_TM1=5%% "
        "(repeatable; names: mass and heliafc.params.scalar_parameter_names())",
    )
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default=None,
        help="process (default), dask (needs heliafc[cluster]) or serial (debugging)",
    )
    parser.add_argument("--scheduler", default=None, help="Dask scheduler address (implies dask)")
    parser.add_argument(
        "--resume", action="store_true", help="finish the campaign in --out: run missing runs only"
    )
    parser.add_argument(
        "--trace-runs",
        type=int,
        default=50,
        help="runs that record a position-error trace for the envelope figure (default 50)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def _print_summary(cs: CampaignSummary) -> None:
    lines = [
        f"{cs.runs} runs ({cs.new_runs} new) in {cs.elapsed:.1f} s -> {cs.out_dir}",
        f"{'controller':<12} {'ok':>5} {'div':>5} {'fail':>5} "
        f"{'E_pos mean':>11} {'median':>9} {'p95':>9} {'max':>9} {'E_yaw mean':>11} {'p95':>9}",
    ]

    def f(x: float | None) -> str:
        return "-" if x is None else f"{x:.4g}"

    for ctrl, e in cs.summary["controllers"].items():
        c, p, y = e["counts"], e["E_position_m"], e["E_yaw_rad"]
        lines.append(
            f"{ctrl:<12} {c['ok']:>5} {c['diverged']:>5} {c['failed']:>5} "
            f"{f(p['mean']):>11} {f(p['median']):>9} {f(p['p95']):>9} {f(p['max']):>9} "
            f"{f(y['mean']):>11} {f(y['p95']):>9}"
        )
    lines.append("files: " + ", ".join(p.name for p in cs.files.values()))
    print("\n".join(lines))


def _sigterm(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def main_montecarlo(args: argparse.Namespace, run_fn: RunFn | None = None) -> int:
    """``heliafc montecarlo``: run a campaign; 0 on success, 2 on bad input, 130 on interrupt.

    Bad input prints one line ``heliafc montecarlo: error: ...`` to stderr.
    """
    prog = "heliafc montecarlo"
    scheduler = getattr(args, "scheduler", None)
    executor = getattr(args, "executor", None) or ("dask" if scheduler else "process")
    runs = getattr(args, "runs", None)
    out = getattr(args, "out", None)
    try:
        if runs is None or runs < 1:
            raise CampaignError(f"--runs must be an integer >= 1, got {runs}")
        if not out:
            raise CampaignError("--out DIR is required")
        vary = _as_vary(getattr(args, "vary", None) or [])
    except CampaignError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    try:
        inert = inert_parameters(args.scenario, vary)
    except (ValueError, ParameterError) as exc:
        print(f"{prog}: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    if inert:
        print(
            f"{prog}: warning: --vary {', '.join(inert)} has no effect: the truth model of this "
            "scenario uses no S constant (only rotor 'linear' or plant 'design' do)",
            file=sys.stderr,
        )
    old = None
    try:
        old = signal.signal(signal.SIGTERM, _sigterm)
    except ValueError:  # not the main thread
        pass
    try:
        cs = run_campaign(
            args.scenario,
            runs,
            out,
            vary=vary,
            seed=getattr(args, "seed", 0) or 0,
            workers=getattr(args, "workers", None),
            executor=executor,
            scheduler=scheduler,
            resume=bool(getattr(args, "resume", False)),
            progress=not getattr(args, "no_progress", False),
            run_fn=run_fn,
            trace_runs=getattr(args, "trace_runs", 50),
        )
    except KeyboardInterrupt:
        n = len(load_records(out, runs))
        print(
            f"{prog}: interrupted; {n} of {runs} runs are saved in {out}; "
            "run the same command with --resume to finish",
            file=sys.stderr,
        )
        return 130
    except (CampaignError, ParameterError) as exc:
        print(f"{prog}: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except ValueError as exc:  # ScenarioError and friends: one line, no traceback
        print(f"{prog}: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    _print_summary(cs)
    return 0
