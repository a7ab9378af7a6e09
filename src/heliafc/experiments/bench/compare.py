"""The continuous closed loop against the alternatives, and heliafc as plain Python.

Stage ``alternatives``: the tolerance sweep of ``solve_ivp`` to equal accuracy
and python-control at the chosen tolerances. Stage ``plain``: the kernel and
the alternatives with the blocks as plain Python (``NUMBA_DISABLE_JIT=1``, in a
subprocess).
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from heliafc.experiments.bench.configs import (
    REFERENCE_TOL,
    TOLERANCES,
    comparison_config,
    headline_config,
)
from heliafc.experiments.bench.loops import ClosedLoop
from heliafc.experiments.bench.measure import (
    PROBE_ENV,
    Context,
    heliafc_final,
    run_probe,
    state_error,
    timed,
)
from heliafc.experiments.bench.responses import (
    python_control_response,
    python_control_system,
    solve_ivp_response,
)
from heliafc.params import load_helicopter
from heliafc.sim.simulate import simulate

__all__ = ["alternatives_stage", "continuous_sweep", "plain_probe", "plain_stage", "sweep"]


def sweep(
    run: Callable[[float], tuple[np.ndarray, int]],
    horizon: float,
    ref: np.ndarray,
    target: float,
    progress: Callable[[str], None],
    label: str,
) -> list[dict[str, Any]]:
    """Tolerances from :data:`TOLERANCES`, loosest first, until the error is <= ``target``.

    ``run(tol)`` returns (final state, rhs evaluations) at ``horizon``.
    """
    rows = []
    for tol in TOLERANCES:
        progress(f"{label} rtol {tol:.0e}")
        t0 = time.perf_counter()
        final, nfev = run(tol)
        wall = time.perf_counter() - t0
        err = state_error(final, ref)
        rows.append(
            {
                "rtol": tol,
                "error": err,
                "nfev": nfev,
                "wall_s": wall,
                "wall_per_sim_s": wall / horizon,
            }
        )
        if err <= target:
            break
    return rows


def continuous_sweep(
    loop: ClosedLoop,
    horizon: float,
    method: str,
    ref: np.ndarray,
    target: float,
    progress: Callable[[str], None],
) -> list[dict[str, Any]]:
    """The equal-accuracy sweep of ``solve_ivp`` on the continuous closed loop."""

    def run(tol: float) -> tuple[np.ndarray, int]:
        _, X, nfev = solve_ivp_response(loop, horizon, method, tol)
        return X[:, -1], nfev

    return sweep(run, horizon, ref, target, progress, f"solve_ivp {method}")


def alternatives_stage(ctx: Context) -> dict[str, Any]:
    """The continuous loop: solve_ivp swept to equal accuracy, python-control at that tolerance."""
    h, plan, progress = ctx.helicopter, ctx.plan, ctx.progress
    acc_horizon, pc_horizon, hel_per_s = plan.acc_horizon, plan.pc_horizon, ctx.continuous_per_s
    cfg = comparison_config(acc_horizon)
    loop = ClosedLoop(h, cfg)
    progress("reference (DOP853, rtol 1e-12)")
    _, Xref, nref = solve_ivp_response(loop, acc_horizon, "DOP853", REFERENCE_TOL)
    ref = Xref[:, -1]
    e_hel = state_error(heliafc_final(h, cfg), ref)
    out: dict[str, Any] = {
        "horizon_s": acc_horizon,
        "closed_loop": "afc_hinf, bemt truth model, continuous controller, no noise, "
        "Eq. (71) sine force from t = 0",
        "error_metric": "max abs final-state difference over the 13 plant states vs "
        "solve_ivp DOP853 rtol = atol = 1e-12",
        "reference_nfev": nref,
        "heliafc": {
            "method": "RK4, dt 1 ms (continuous mode)",
            "error": e_hel,
            "wall_per_sim_s": hel_per_s,
        },
        "solve_ivp": {},
    }
    chosen: dict[str, float] = {}
    for method in ("RK45", "DOP853"):
        rows = continuous_sweep(loop, acc_horizon, method, ref, e_hel, progress)
        match = rows[-1]
        if match["error"] <= e_hel:
            chosen[method] = match["rtol"]
        out["solve_ivp"][method] = {
            "sweep": rows,
            "equal_accuracy": {
                **match,
                "meets": match["error"] <= e_hel,
                "ratio_vs_heliafc": match["wall_per_sim_s"] / hel_per_s,
            },
        }
    pc: dict[str, Any] = {"horizon_s": pc_horizon, "connection": "plant + law + afc, interconnect"}
    sys_ = python_control_system(loop)
    pc_ref = solve_ivp_response(loop, pc_horizon, "DOP853", REFERENCE_TOL)[1][:, -1]
    pc["heliafc_error"] = state_error(heliafc_final(h, comparison_config(pc_horizon)), pc_ref)
    for method in ("RK45", "DOP853"):
        tol = chosen.get(method, TOLERANCES[-1])
        progress(f"python-control {method} rtol {tol:.0e}")
        loop.n_rhs = 0
        t0 = time.perf_counter()
        _, X = python_control_response(loop, pc_horizon, method, tol, system=sys_)
        wall = time.perf_counter() - t0
        pc[method] = {
            "rtol": tol,
            "error": state_error(X[:, -1], pc_ref),
            "plant_updates": loop.n_rhs,
            "wall_s": wall,
            "wall_per_sim_s": wall / pc_horizon,
            "ratio_vs_heliafc": wall / pc_horizon / hel_per_s,
        }
    out["python_control"] = pc
    out["chosen"] = chosen
    return out


def plain_probe(spec: str) -> None:
    """Subprocess entry point (run with ``NUMBA_DISABLE_JIT=1``): print timings as JSON.

    ``spec`` is JSON: ``{"kernel_s": float, "alt_s": float, "alts": [[way, method, rtol]]}``.
    """
    opts = json.loads(spec)
    h = load_helicopter("paper")
    out: dict[str, Any] = {"jit_disabled": os.environ.get(PROBE_ENV) == "1"}
    dur = float(opts["kernel_s"])
    for name, cfg in (("sampled", headline_config(dur)), ("continuous", comparison_config(dur))):
        t0 = time.perf_counter()
        r = simulate(h, dataclasses.replace(cfg, record_every=round(dur / cfg.dt)))
        out[name] = {"wall_s": time.perf_counter() - t0, "final": r.state[-1].tolist()}
    T = float(opts["alt_s"])
    for way, method, tol in opts["alts"]:
        loop = ClosedLoop(h, comparison_config(T))
        t0 = time.perf_counter()
        if way == "solve_ivp":
            X = solve_ivp_response(loop, T, method, tol)[1]
        else:
            X = python_control_response(loop, T, method, tol)[1]
        out[f"{way}/{method}"] = {
            "wall_s": time.perf_counter() - t0,
            "rtol": tol,
            "final": X[:, -1].tolist(),
        }
    print(json.dumps(out))


def _sampled_wall_per_s(ctx: Context) -> float:
    """heliafc's wall per simulated second on the headline scenario (from that stage or timed)."""
    plan = ctx.plan
    if "headline" in ctx.results:
        return float(ctx.results["headline"]["best_s"]) / plan.headline_s
    w, _ = timed(lambda: simulate(ctx.helicopter, headline_config(plan.headline_s)), 1)
    return w[0] / plan.headline_s


def plain_stage(ctx: Context) -> dict[str, Any]:
    """heliafc and the alternatives with plain-Python blocks, in a subprocess."""
    h, duration, alt_s = ctx.helicopter, ctx.plan.plain_s, ctx.plan.plain_alt_s
    hel_sampled_per_s, hel_cont_per_s = _sampled_wall_per_s(ctx), ctx.continuous_per_s
    chosen = ctx.chosen()
    alts = [
        [w, m, chosen.get(m, 1e-9)]
        for w in ("solve_ivp", "python_control")
        for m in ("RK45", "DOP853")
    ]
    spec = json.dumps({"kernel_s": duration, "alt_s": alt_s, "alts": alts})
    code = f"from heliafc.experiments.bench.compare import plain_probe; plain_probe({spec!r})"
    ctx.progress("plain-Python blocks (subprocess)")
    data = run_probe(code, {PROBE_ENV: "1"})
    out: dict[str, Any] = {
        "duration_s": duration,
        "alt_duration_s": alt_s,
        "jit_disabled": data["jit_disabled"],
    }
    for name, cfg, hel in (
        ("sampled", headline_config(duration), hel_sampled_per_s),
        ("continuous", comparison_config(duration), hel_cont_per_s),
    ):
        compiled = heliafc_final(h, dataclasses.replace(cfg, record_every=round(duration / cfg.dt)))
        per_s = data[name]["wall_s"] / duration
        out[name] = {
            "wall_s": data[name]["wall_s"],
            "wall_per_sim_s": per_s,
            "ratio_vs_heliafc": per_s / hel,
            "final_state_diff_vs_compiled": state_error(np.array(data[name]["final"]), compiled),
        }
    ref_loop = ClosedLoop(h, comparison_config(alt_s))
    ref = solve_ivp_response(ref_loop, alt_s, "DOP853", REFERENCE_TOL)[1][:, -1]
    out["heliafc_error"] = state_error(heliafc_final(h, comparison_config(alt_s)), ref)
    for way, method, tol in alts:
        d = data[f"{way}/{method}"]
        per_s = d["wall_s"] / alt_s
        out[f"{way}/{method}"] = {
            "rtol": tol,
            "wall_s": d["wall_s"],
            "wall_per_sim_s": per_s,
            "error": state_error(np.array(d["final"]), ref),
            "ratio_vs_heliafc": per_s / hel_cont_per_s,
        }
    return out
