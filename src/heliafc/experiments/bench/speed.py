"""Speed stages of heliafc itself: the paper scenario, each controller, a batch, compilation,
and ``heliafc reproduce`` from a cold start."""

from __future__ import annotations

import dataclasses
import functools
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from typing import Any

from heliafc.experiments.bench.configs import headline_config
from heliafc.experiments.bench.measure import PROBE_ENV, Context, run_probe, stats, timed
from heliafc.params import load_helicopter
from heliafc.sim.config import CONTROLLERS
from heliafc.sim.simulate import simulate
from heliafc.support.processes import process_pool

__all__ = ["batch_stage", "compile_stage", "controllers_stage", "headline_stage", "reproduce_stage"]


def headline_stage(ctx: Context) -> dict[str, Any]:
    """The 100 s paper scenario exp3 (afc_hinf, bemt, 1 ms, 1 kHz, noise), warm, one core."""
    h, duration = ctx.helicopter, ctx.plan.headline_s
    cfg = headline_config(duration)
    simulate(h, dataclasses.replace(cfg, duration=0.01))  # warm (compile or load the cache)
    walls, res = timed(lambda: simulate(h, cfg), ctx.plan.repeat)
    best = min(walls)
    n_steps = round(duration / cfg.dt)
    return {
        "scenario": "exp3 (Eq. 71 sine force), afc_hinf, bemt, dt 1 ms, 1 kHz, noise on",
        "duration_s": duration,
        **stats(walls),
        "wall_per_100_sim_s": best * 100.0 / duration,
        "sim_s_per_wall_s": duration / best,
        "steps_per_s": n_steps / best,
        "status": res.status.value,
        "E_position_m": res.metrics["E_position_m"],
    }


def controllers_stage(ctx: Context) -> dict[str, Any]:
    """The same scenario with each controller, and one simulated second of ``trim``."""
    h, duration, repeat = ctx.helicopter, ctx.plan.headline_s, ctx.plan.repeat
    out: dict[str, Any] = {}
    for c in CONTROLLERS:
        cfg = headline_config(duration, controller=c)
        simulate(h, dataclasses.replace(cfg, duration=0.01))
        walls, res = timed(functools.partial(simulate, h, cfg), repeat)
        out[c] = {
            "duration_s": duration,
            **stats(walls),
            "status": res.status.value,
            "wall_per_100_sim_s": min(walls) * 100.0 / duration,
        }
    cfg1 = headline_config(1.0, controller="trim")
    walls, _ = timed(lambda: simulate(h, cfg1), max(repeat, 5))
    out["trim_1_sim_s"] = stats(walls)
    return out


def _batch_runs(seeds: Sequence[int], duration: float) -> list[tuple[int, str, float]]:
    """Worker: run the headline scenario once per seed; (seed, status, wall)."""
    h = load_helicopter("paper")
    out = []
    for s in seeds:
        t0 = time.perf_counter()
        r = simulate(h, headline_config(duration, seed=int(s)))
        out.append((int(s), r.status.value, time.perf_counter() - t0))
    return out


def _warm_worker() -> None:
    _batch_runs([0], 0.01)


def _occupy_worker(_: int) -> int:
    time.sleep(0.2)  # keep one worker busy so that the next task starts another
    return os.getpid()


def batch_stage(ctx: Context) -> dict[str, Any]:
    """Runs of the headline scenario over seeds, sequentially and in a warm process pool."""
    n_runs, duration, workers = ctx.plan.batch_runs, ctx.plan.batch_s, ctx.plan.workers
    seeds = list(range(n_runs))
    _warm_worker()
    t0 = time.perf_counter()
    seq = _batch_runs(seeds, duration)
    wall_seq = time.perf_counter() - t0
    t_pool0 = time.perf_counter()
    with process_pool(workers, initializer=_warm_worker) as ex:
        list(ex.map(_occupy_worker, range(workers)))  # start and warm every worker
        t_start = time.perf_counter() - t_pool0
        chunks = [seeds[i::workers] for i in range(workers)]
        t0 = time.perf_counter()
        par = [r for chunk in ex.map(_batch_runs, chunks, [duration] * workers) for r in chunk]
        wall_par = time.perf_counter() - t0
    sim_total = n_runs * duration
    return {
        "runs": n_runs,
        "duration_s": duration,
        "sequential": {
            "wall_s": wall_seq,
            "sim_s_per_wall_s": sim_total / wall_seq,
            "diverged": sum(r[1] != "ok" for r in seq),
        },
        "pool": {
            "workers": workers,
            "wall_s": wall_par,
            "pool_start_s": t_start,
            "sim_s_per_wall_s": sim_total / wall_par,
            "diverged": sum(r[1] != "ok" for r in par),
        },
        "speedup": wall_seq / wall_par,
    }


_COMPILE_PROBE = """
import json, time
t0 = time.perf_counter()
from heliafc.params import load_helicopter
from heliafc.sim.config import SimConfig
from heliafc.sim.simulate import simulate
from heliafc.model.disturbance import DisturbanceSpec
t1 = time.perf_counter()
h = load_helicopter("paper")
cfg = SimConfig(duration=0.1, record_every=0,
                disturbances=(DisturbanceSpec("force_sine", 20.0, (10.0, 10.0, 10.0), omega=0.2),))
simulate(h, cfg)
t2 = time.perf_counter()
simulate(h, cfg)
t3 = time.perf_counter()
simulate(h, SimConfig(duration=0.1, record_every=0, controller="hinf"))
t4 = time.perf_counter()
simulate(h, SimConfig(duration=0.1, record_every=0, control_rate=None))
t5 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "second_call_s": t3 - t2,
                  "next_controller_s": t4 - t3, "continuous_s": t5 - t4}))
"""


def compile_stage(ctx: Context) -> dict[str, Any]:
    """First-call time in a fresh process with an empty numba cache, then with that cache;
    then the first call of a second controller (``hinf``) and of the continuous loop."""
    with tempfile.TemporaryDirectory(prefix="heliafc-numba-") as cache:
        env = {"NUMBA_CACHE_DIR": cache, PROBE_ENV: "0"}
        cold = run_probe(_COMPILE_PROBE, env)
        warm = run_probe(_COMPILE_PROBE, env)
    for d in (cold, warm):
        d["compile_or_load_s"] = d["first_call_s"] - d["second_call_s"]
    return {"clean_cache": cold, "cached": warm}


def _reproduce_wall(out: str, cache: str, args: Sequence[str]) -> float:
    cmd = [sys.executable, "-m", "heliafc.cli", "reproduce", "--out", out, "--no-progress"]
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, **{PROBE_ENV: "0"})
    t0 = time.perf_counter()
    proc = subprocess.run(
        [*cmd, *args], env=env, capture_output=True, text=True, timeout=1800, check=False
    )
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"heliafc reproduce failed: {proc.stderr.strip()[-2000:]}")
    return wall


def reproduce_stage(ctx: Context) -> dict[str, Any]:
    """``heliafc reproduce`` in a fresh process with an empty numba cache, then again with it."""
    args = list(ctx.plan.reproduce_args)
    with tempfile.TemporaryDirectory(prefix="heliafc-reproduce-") as tmp:
        cache = os.path.join(tmp, "numba-cache")
        ctx.progress("cold start (empty numba cache)")
        cold = _reproduce_wall(os.path.join(tmp, "cold"), cache, args)
        ctx.progress("second run (same cache)")
        warm = _reproduce_wall(os.path.join(tmp, "warm"), cache, args)
    return {
        "command": " ".join(["heliafc reproduce --out DIR --no-progress", *args]),
        "cold_wall_s": cold,
        "cached_wall_s": warm,
    }
