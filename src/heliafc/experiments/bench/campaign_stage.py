"""The ``campaign`` stage: simulations per minute of a Monte Carlo campaign of exp1.

The runs of ``heliafc montecarlo exp1 --vary mass=10% --vary Ixx=20%`` (both
controllers, each run its own seed and draw, no traces) go through the
campaign's own unit of work (:func:`~heliafc.experiments.campaign.worker.run_chunk`)
on warm worker processes, in the chunks of a large campaign (at most a
worker's share of the runs), two ways: one ``simulate`` per run and controller (a custom run function), and
batched (one :func:`heliafc.sim.batch.simulate_batch` call per chunk and
controller, the default path). Everything a run costs in a campaign is timed:
its noise and disturbance draws, its set-up (``RunInputs``, the controller
design), the simulation and its record; not timed are the pool start and the
writing of files, which a campaign does once or in the parent. The stage also
measures, on one core, how much of a run the set-up is (``prepare``) and the
noise draw alone (the compiled draw runs use, beside NumPy's
``default_rng(seed).normal``), and asks the
batched kernel whether it vectorized (``heliafc.sim.batch.vectorization_report``,
where it exists).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import math
import os
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from heliafc.experiments.bench.measure import Context, stats, timed
from heliafc.experiments.bench.report import fmt
from heliafc.experiments.campaign.runner import campaign_plan, default_chunk_size, run_campaign
from heliafc.experiments.campaign.seeding import as_vary
from heliafc.experiments.campaign.worker import Plan, run_chunk
from heliafc.experiments.scenario import load_scenario
from heliafc.model.streams import normal_table
from heliafc.sim.run_inputs import clear_noise_tables
from heliafc.sim.simulate import prepare, simulate, steps
from heliafc.support.processes import process_pool

__all__ = ["TEN_THOUSAND", "campaign_section", "campaign_stage", "vectorization"]

SCENARIO = "exp1"
VARY = ("mass=10%", "Ixx=20%")
#: The campaign size of the project's goal; the stage projects its wall time.
TEN_THOUSAND = 10000
_PATHS = ("per_run", "batched")


def _plan(duration: float, runs: int) -> Plan:
    scen = load_scenario(SCENARIO).replace(duration=duration)
    return campaign_plan(scen, as_vary(VARY), 1, runs, (0, 2))


def _design(plan: Plan) -> Any:
    return plan.helicopter if plan.design is None else plan.design


def _chunk(plan: Plan, ids: Sequence[int], batched: bool) -> int:
    """Worker: the runs ``ids`` as a campaign runs them; the number of failed entries."""
    run_fn = None if batched else functools.partial(simulate, design=_design(plan))
    records = run_chunk(plan, ids, run_fn, None)
    return sum(e["status"] == "failed" for r in records for e in r["controllers"].values())


def _warm(plan: Plan) -> None:
    """Worker initializer: compile or load both paths before any timing."""
    short = dataclasses.replace(
        plan,
        configs=tuple(
            (c, dataclasses.replace(cfg, duration=cfg.dt * 10)) for c, cfg in plan.configs
        ),
    )
    _chunk(short, [0, 1], True)  # two runs: a batch of one would take the per-run path
    _chunk(short, [0], False)


def _occupy(_: int) -> int:
    time.sleep(0.2)  # keep one worker busy so that the next task starts another
    return os.getpid()


def _pooled(plan: Plan, runs: int, workers: int, batched: bool) -> dict[str, Any]:
    """One campaign's runs on a fresh warm pool of ``workers`` processes."""
    # the chunks of a large campaign, at most a worker's share of the runs
    size = min(default_chunk_size(TEN_THOUSAND, workers, batched), math.ceil(runs / workers))
    ids = list(range(runs))
    chunks = [ids[k : k + size] for k in range(0, runs, size)]
    t0 = time.perf_counter()
    with process_pool(workers, initializer=functools.partial(_warm, plan)) as pool:
        list(pool.map(_occupy, range(workers)))
        start = time.perf_counter() - t0
        t1 = time.perf_counter()
        failed = sum(pool.map(_chunk, [plan] * len(chunks), chunks, [batched] * len(chunks)))
        wall = time.perf_counter() - t1
    sims = runs * len(plan.configs)
    return {
        "path": "batched" if batched else "per_run",
        "workers": workers,
        "chunk": size,
        "wall_s": wall,
        "pool_start_s": start,
        "simulations": sims,
        "sims_per_min": sims / wall * 60.0,
        "runs_per_min": runs / wall * 60.0,
        "failed": failed,
    }


@dataclasses.dataclass(frozen=True)
class _Replay:
    """A batch function that simulates nothing: every run of a controller gets the result
    of one real run of it (status, reason, end time, metrics), so that a campaign's own
    cost is what is left."""

    results: tuple[tuple[str, SimpleNamespace], ...]

    def __call__(self, helicopters: Sequence[Any], configs: Sequence[Any]) -> list[Any]:
        table = dict(self.results)
        return [table[c.controller] for c in configs]


def _machinery(plan: Plan, runs: int, workers: int) -> dict[str, Any]:
    """``run_campaign`` of ``runs`` runs on ``workers`` processes with :class:`_Replay`:
    seeds, draws, records, run files, table, summary and figures, pool start included."""
    design, heli = _design(plan), plan.helicopter
    replay = []
    for ctrl, cfg in plan.configs:
        r = simulate(heli, cfg, design)
        status, metrics = r.status.value, r.metrics
        replay.append(
            (ctrl, SimpleNamespace(status=status, reason=r.reason, t_end=r.t_end, metrics=metrics))
        )
    scen = load_scenario(SCENARIO).replace(duration=plan.configs[0][1].duration)
    with tempfile.TemporaryDirectory(prefix="heliafc-bench-campaign-") as tmp:
        t0 = time.perf_counter()
        run_campaign(
            scen,
            runs,
            Path(tmp) / "camp",
            vary=VARY,
            seed=1,
            workers=workers,
            progress=False,
            batch_fn=_Replay(tuple(replay)),
            trace_runs=0,
        )
        wall = time.perf_counter() - t0
    return {"runs": runs, "workers": workers, "wall_s": wall, "per_run_ms": wall / runs * 1e3}


def _drawing(fn: Any, *args: Any) -> Any:
    """``fn(*args)`` with the kept noise tables forgotten first, so each call draws its noise
    (as the first controller of a seed does; the next one takes the kept table)."""

    def call() -> Any:
        clear_noise_tables()
        return fn(*args)

    return call


def _setup_share(plan: Plan, repeat: int) -> dict[str, Any]:
    """Per controller, on one core: a whole run, its set-up alone, its noise draw alone."""
    design, heli = _design(plan), plan.helicopter
    out: dict[str, Any] = {}
    for ctrl, base in plan.configs:
        cfg = dataclasses.replace(base, seed=12345)
        simulate(heli, dataclasses.replace(cfg, duration=cfg.dt * 10), design)  # warm
        run_w, _ = timed(_drawing(simulate, heli, cfg, design), repeat)
        prep_w, _ = timed(_drawing(prepare, heli, cfg, design), repeat)
        n, sps = steps(cfg)
        n_meas = n + 1 if sps == 0 else (n + sps - 1) // sps
        std = math.sqrt(cfg.accel_noise_variance)

        def numpy_noise(seed: int = cfg.seed, size: int = n_meas, s: float = std) -> np.ndarray:
            return np.random.default_rng(seed).normal(0.0, s, size=(size, 6))

        def noise(seed: int = cfg.seed, size: int = n_meas, s: float = std) -> np.ndarray:
            return normal_table(np.random.default_rng(seed), 0.0, s, size, 6)

        noise(size=1)  # warm
        numpy_w, _ = timed(numpy_noise, repeat)
        noise_w, _ = timed(noise, repeat)
        out[ctrl] = {
            "simulate": stats(run_w),
            "prepare": stats(prep_w),
            "noise": stats(noise_w),
            "noise_numpy": stats(numpy_w),
            "noise_rows": n_meas,
            "prepare_share": min(prep_w) / min(run_w),
            "noise_share": min(noise_w) / min(run_w),
        }
    return out


def vectorization() -> dict[str, Any]:
    """``heliafc.sim.batch.vectorization_report()`` with ``available: True``, or
    ``available: False`` and the reason when the batched kernel has no such report."""
    batch = importlib.import_module("heliafc.sim.batch")
    report = getattr(batch, "vectorization_report", None)
    if not callable(report):
        return {"available": False, "reason": "heliafc.sim.batch has no vectorization_report"}
    return {"available": True, **dict(report())}


def campaign_stage(ctx: Context) -> dict[str, Any]:
    """Simulations per minute, per run and batched, on 1 and ``workers`` processes."""
    runs, duration, repeat = ctx.plan.campaign_runs, ctx.plan.campaign_s, ctx.plan.campaign_repeat
    plan = _plan(duration, runs)
    rows = []
    for workers in sorted({1, ctx.plan.workers}):
        for path in _PATHS:
            ctx.progress(f"{path}, {workers} worker(s)")
            tries = [_pooled(plan, runs, workers, path == "batched") for _ in range(repeat)]
            rows.append({**min(tries, key=lambda r: r["wall_s"]), "repeats": repeat})
    ctx.progress("set-up share")
    setup = _setup_share(plan, ctx.plan.repeat)
    ctx.progress("campaign machinery alone")
    machinery = _machinery(plan, ctx.plan.campaign_machinery_runs, ctx.plan.workers)
    out: dict[str, Any] = {
        "scenario": SCENARIO,
        "vary": list(VARY),
        "controllers": [c for c, _ in plan.configs],
        "runs": runs,
        "duration_s": duration,
        "rows": rows,
        "setup": setup,
        "machinery": machinery,
        "vectorization": vectorization(),
    }
    best = max((r for r in rows if r["path"] == "batched"), key=lambda r: r["workers"])
    if math.isclose(duration, load_scenario(SCENARIO).duration):
        sims = TEN_THOUSAND * len(plan.configs) / best["sims_per_min"] * 60.0
        rest = machinery["per_run_ms"] * 1e-3 * TEN_THOUSAND
        out["projected_10000"] = {
            "workers": best["workers"],
            "simulations_s": sims,
            "machinery_s": rest,
            "wall_s": sims + rest,
        }
    return out


def campaign_section(res: dict[str, Any]) -> list[str]:
    """The campaign table, the set-up share and the vectorization report."""
    c = res["campaign"]
    ctrls = ", ".join(c["controllers"])
    lines = [
        f"### Campaign of {c['scenario']} ({c['runs']} runs of {fmt(c['duration_s'])} s, "
        f"{ctrls}, --vary {' '.join(c['vary'])})",
        "",
        "| path | workers | runs per chunk | wall, fastest of the tries | simulations per min "
        "| runs per min "
        "| failed | pool start (not counted) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    names = {"per_run": "one `simulate` per run", "batched": "`simulate_batch` per chunk"}
    for r in c["rows"]:
        lines.append(
            f"| {names[r['path']]} | {r['workers']} | {r['chunk']} "
            f"| {fmt(r['wall_s'])} s ({r.get('repeats', 1)}) "
            f"| {fmt(r['sims_per_min'])} | {fmt(r['runs_per_min'])} | {r['failed']} "
            f"| {fmt(r['pool_start_s'])} s |"
        )
    m = c["machinery"]
    lines += [
        "",
        f"The campaign's own cost, measured with a batch function that returns a stored result "
        f"at once (seeds, draws, records, run files, table, summary, figures and the pool "
        f"start): {m['runs']} runs on {m['workers']} workers in {fmt(m['wall_s'])} s, "
        f"{fmt(m['per_run_ms'])} ms per run.",
    ]
    if "projected_10000" in c:
        p = c["projected_10000"]
        lines += [
            "",
            f"Projected from these two measurements (not a timed campaign): {TEN_THOUSAND} runs "
            f"on {p['workers']} workers would take {fmt(p['simulations_s'])} s of batched "
            f"simulations plus {fmt(p['machinery_s'])} s of the campaign's own cost, "
            f"{fmt(p['wall_s'])} s ({fmt(p['wall_s'] / 60.0)} min; the records are counted in "
            "both, so this errs long).",
        ]
    lines += [
        "",
        "Set-up of one run, one core, best of the repeats: `prepare` (the run's inputs, noise "
        "and disturbance draws included, and the controller design) and the noise draw alone, "
        "one row of 6 per measurement: heliafc's compiled draw "
        "(`heliafc.model.streams.normal_table`, the one runs use) beside NumPy's "
        "`default_rng(seed).normal`, which gives the same numbers. Each whole "
        "run and set-up draws its noise, as the first controller of a seed does; the next "
        "controller of that seed takes the kept table and pays the set-up less the draw:",
        "",
        "| controller | whole run | set-up | share | noise draw | share | NumPy's draw |",
        "|---|---|---|---|---|---|---|",
    ]
    for ctrl, s in c["setup"].items():
        numpy_draw = s.get("noise_numpy")
        lines.append(
            f"| {ctrl} | {fmt(s['simulate']['best_s'])} s | {fmt(s['prepare']['best_s'])} s "
            f"| {fmt(100 * s['prepare_share'])} % | {fmt(s['noise']['best_s'])} s "
            f"({s['noise_rows']} rows) | {fmt(100 * s['noise_share'])} % "
            f"| {fmt(numpy_draw['best_s']) + ' s' if numpy_draw else 'not measured'} |"
        )
    v = c["vectorization"]
    lines += ["", "Vectorization of the batched kernel (`heliafc.sim.batch.vectorization_report`):"]
    if not v["available"]:
        lines += ["", f"not available: {v['reason']}."]
    else:
        lines += ["", f"Runs per batch: {v['lanes']}; every loop vectorized: {v['vectorized']}."]
        lines += ["", "| loop over the runs | packed | scalar | vectorized |", "|---|---|---|---|"]
        lines += [
            f"| {f['function']} | {f['packed']} | {f['scalar']} | {f['vectorized']} |"
            for f in v["functions"]
        ]
    return [*lines, ""]
