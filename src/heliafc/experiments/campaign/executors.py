"""Executors: where the runs of a campaign execute (this process, local processes, Dask).

Every executor takes a :class:`Work` and the run ids to do, groups the ids into
lists of at most ``chunk_size`` and hands each list to
:func:`~heliafc.experiments.campaign.worker.run_chunk`, the unit of work. A
finished run is on disk (``runs/``) before it is counted.

Crash isolation. A process pool breaks as a whole when one of its workers
dies (segfault, ``os._exit``, OOM kill). The runs it had not started are
resubmitted on a fresh pool; the runs that were in flight (their
``.inflight/<id>`` markers) are retried once, one at a time on a fresh
single-worker pool, so a second crash identifies its run exactly, and a run
that crashes again is recorded as failed. Dask reschedules a task whose worker
died itself, then reports ``KilledWorker``; its runs are retried once, one per
task, and recorded as failed if they are lost again.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.store import (
    INFLIGHT_DIR,
    RUNS_DIR,
    done_ids,
    remove_temporary,
    write_record,
)
from heliafc.experiments.campaign.worker import (
    BatchFn,
    Plan,
    RunFn,
    crashed_record,
    ignore_sigint,
    run_chunk,
)
from heliafc.support.processes import process_pool
from heliafc.support.text import one_line

__all__ = [
    "EXECUTORS",
    "MAX_FRUITLESS_CRASHES",
    "SCHEDULER_TIMEOUT_S",
    "Work",
    "connect_dask",
    "execute_dask",
    "execute_process",
    "execute_serial",
]

EXECUTORS = ("process", "dask", "serial")
#: Consecutive pool crashes without any finished run after which a campaign gives up.
MAX_FRUITLESS_CRASHES = 10
#: Seconds to wait for a ``--scheduler`` to answer before giving up.
SCHEDULER_TIMEOUT_S = 30.0


@dataclass
class Work:
    """What an executor runs and where it reports.

    Attributes
    ----------
    plan : Plan
        The campaign's runs.
    run_fn : RunFn or None
        ``run_fn(helicopter, config)``, one run at a time; ``None``: the runs of a
        chunk as batches of ``batch_fn``.
    out : Path
        Campaign directory.
    workers : int
        Worker processes.
    chunk_size : int
        Run ids per unit of work.
    advance : callable
        ``advance(label)`` of a progress bar, called once per finished run.
    batch_fn : BatchFn or None
        ``batch_fn(helicopters, configs)`` when ``run_fn`` is ``None``; ``None``:
        :func:`heliafc.sim.batch.simulate_batch`.
    """

    plan: Plan
    run_fn: RunFn | None
    out: Path
    workers: int
    chunk_size: int
    advance: Callable[[str], None]
    batch_fn: BatchFn | None = None
    _counted: set[int] = field(default_factory=set, init=False, repr=False)

    @property
    def runs_dir(self) -> Path:
        """The directory of the run files."""
        return self.out / RUNS_DIR

    def chunks(self, ids: Sequence[int], size: int | None = None) -> Iterator[list[int]]:
        """``ids`` in lists of ``size`` (default ``chunk_size``), in order."""
        n = size or self.chunk_size
        for k in range(0, len(ids), n):
            yield list(ids[k : k + n])

    def count(self, ids: Iterable[int]) -> None:
        """Count finished runs on the progress bar, each once however it was learned."""
        for i in ids:
            if i not in self._counted:
                self._counted.add(i)
                self.advance(f"run {i}")


def execute_serial(work: Work, todo: Sequence[int]) -> None:
    """Run ``todo`` in this process (debuggers, profilers; no crash isolation)."""
    for chunk in work.chunks(todo):
        records = run_chunk(work.plan, chunk, work.run_fn, str(work.runs_dir), work.batch_fn)
        work.count(r["run"] for r in records)


def execute_process(work: Work, todo: Sequence[int]) -> None:
    """Run ``todo`` on local worker processes, with crash isolation (module docstring)."""
    inflight = work.out / INFLIGHT_DIR
    attempts: dict[int, int] = {}
    normal, retry = list(todo), list[int]()
    fruitless = 0
    while normal or retry:
        first_pass = bool(normal)
        ids = normal if first_pass else retry
        n_workers, size = (min(work.workers, len(ids)), work.chunk_size) if first_pass else (1, 1)
        before = len(done_ids(work.runs_dir, ids))
        broken = _pool_round(work, ids, n_workers, size)
        done = done_ids(work.runs_dir, ids)
        remaining = [i for i in ids if i not in done]
        if not broken:
            if remaining:  # pragma: no cover - a worker returned without writing
                raise CampaignError(f"internal error: runs {remaining[:5]} vanished")
            if first_pass:
                normal = []
            else:
                retry = []
            continue
        work.count(sorted(done))  # runs the broken pool finished but could not report
        fruitless = 0 if len(done) > before else fruitless + 1
        if fruitless >= MAX_FRUITLESS_CRASHES:
            raise CampaignError(
                f"workers crashed {fruitless} times in a row without finishing a run; "
                f"finished runs are kept in {work.out}"
            )
        started = [i for i in remaining if (inflight / str(i)).exists()]
        unstarted = [i for i in remaining if i not in started]
        again: list[int] = []
        for i in started:
            (inflight / str(i)).unlink(missing_ok=True)
            attempts[i] = attempts.get(i, 0) + 1
            if attempts[i] >= 2:
                write_record(work.runs_dir, crashed_record(work.plan, i))
                work.count([i])
            else:
                again.append(i)
        if first_pass:
            normal, retry = unstarted, retry + again
        else:
            retry = unstarted + again


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


def _pool_round(work: Work, ids: list[int], workers: int, size: int) -> bool:
    """Run ``ids`` on a fresh pool; ``True`` if the pool broke (a worker died)."""
    pool = process_pool(max(1, workers), initializer=ignore_sigint)
    ok = False
    try:
        futures: set[Future[list[dict[str, Any]]]] = {
            pool.submit(run_chunk, work.plan, chunk, work.run_fn, str(work.runs_dir), work.batch_fn)
            for chunk in work.chunks(ids, size)
        }
        while futures:
            finished, futures = wait(futures, timeout=0.5, return_when=FIRST_COMPLETED)
            for fut in finished:
                try:
                    records = fut.result()
                except BrokenProcessPool:
                    return True
                work.count(r["run"] for r in records)
        ok = True
        return False
    finally:
        if ok:
            pool.shutdown(wait=True)
        else:
            _stop_pool(pool)
            # a worker killed while writing leaves its temporary file, never a run file
            remove_temporary(work.runs_dir)


def connect_dask(scheduler: str | None) -> Any:
    """A ``distributed.Client`` of ``scheduler``, or ``None`` without one (a local
    cluster is started later, when there are runs to do).

    Called before anything is written to the campaign directory, so that a
    missing ``distributed`` or an unreachable scheduler leaves ``--out`` untouched.

    Raises
    ------
    CampaignError
        ``distributed`` is not installed, or the scheduler does not answer
        within :data:`SCHEDULER_TIMEOUT_S`.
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


def execute_dask(work: Work, todo: Sequence[int], client: Any) -> None:
    """Run ``todo`` on a Dask cluster: each list of run ids is a task.

    Results travel back to this process, which writes the run files (the
    workers need no shared disk). ``client``: from :func:`connect_dask` (closed
    here), or ``None`` to run on a local cluster of ``work.workers`` processes
    started for the campaign.
    """
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_as_completed
    from distributed.scheduler import KilledWorker

    cluster = None
    if client is None:
        cluster = LocalCluster(n_workers=work.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    futures: dict[Any, tuple[list[int], bool]] = {}
    try:
        plan_f = client.scatter(work.plan, broadcast=True)
        for chunk in work.chunks(todo):
            fut = client.submit(
                run_chunk, plan_f, chunk, work.run_fn, None, work.batch_fn, pure=False
            )
            futures[fut] = (chunk, False)
        ac = dask_as_completed(list(futures))
        for fut in ac:
            chunk, is_retry = futures.pop(fut)
            try:
                records = fut.result()
            except KilledWorker:
                if is_retry:
                    for i in chunk:
                        write_record(work.runs_dir, crashed_record(work.plan, i))
                    work.count(chunk)
                else:
                    for i in chunk:
                        nf = client.submit(
                            run_chunk, plan_f, [i], work.run_fn, None, work.batch_fn, pure=False
                        )
                        futures[nf] = ([i], True)
                        ac.add(nf)
                continue
            except Exception as exc:
                raise CampaignError(
                    f"dask task failed: {type(exc).__name__}: {one_line(str(exc))}"
                ) from None
            for rec in records:
                write_record(work.runs_dir, rec)
            work.count(r["run"] for r in records)
    finally:
        if futures:
            client.cancel(list(futures))
        client.close()
        if cluster is not None:
            cluster.close()
