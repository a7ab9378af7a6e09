"""Stage ``sampled``: the sampled (1 kHz, zero-order hold) closed loop against the alternatives.

heliafc's default mode and the paper's setting, done with ``solve_ivp``
restarted at every sample and with python-control (one
``input_output_response`` of the plant per sample), each with the compiled
and with the plain-Python blocks; errors against ``solve_ivp`` DOP853 at
rtol = atol = 1e-12 restarted at every sample.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from typing import Any

import numpy as np

from heliafc.experiments.bench.compare import continuous_sweep, sweep
from heliafc.experiments.bench.configs import (
    REFERENCE_TOL,
    TOLERANCES,
    comparison_config,
    sampled_config,
)
from heliafc.experiments.bench.loops import ClosedLoop, SampledLoop
from heliafc.experiments.bench.measure import (
    PROBE_ENV,
    Context,
    heliafc_final,
    run_probe,
    state_error,
    stats,
    timed,
)
from heliafc.experiments.bench.report import fmt
from heliafc.experiments.bench.responses import (
    python_control_plant,
    sampled_python_control_response,
    sampled_solve_ivp_response,
    solve_ivp_response,
)
from heliafc.params import load_helicopter
from heliafc.sim.simulate import simulate

__all__ = ["sampled_plain_probe", "sampled_stage"]


def sampled_plain_probe(spec: str) -> None:
    """Subprocess entry point (run with ``NUMBA_DISABLE_JIT=1``) for the sampled stage.

    ``spec`` is JSON: ``{"T": float, "rows": [[way, method, rtol]]}``; prints the
    wall times and final states as JSON.
    """
    opts = json.loads(spec)
    h = load_helicopter("paper")
    T = float(opts["T"])
    out: dict[str, Any] = {"jit_disabled": os.environ.get(PROBE_ENV) == "1"}
    warm = 0.002  # two samples of each way first: imports and first-call costs are not timed
    simulate(h, sampled_config(warm))
    sampled_solve_ivp_response(SampledLoop(h, sampled_config(warm)), warm)
    sampled_python_control_response(SampledLoop(h, sampled_config(warm)), warm)
    t0 = time.perf_counter()
    r = simulate(h, sampled_config(T))
    out["heliafc"] = {"wall_s": time.perf_counter() - t0, "final": r.state[-1].tolist()}
    for i, (way, method, tol) in enumerate(opts["rows"]):
        loop = SampledLoop(h, sampled_config(T))
        t0 = time.perf_counter()
        if way == "solve_ivp":
            X = sampled_solve_ivp_response(loop, T, method, tol)[1]
        else:
            X = sampled_python_control_response(loop, T, method, tol)[1]
        out[str(i)] = {"wall_s": time.perf_counter() - t0, "final": X[:, -1].tolist()}
    print(json.dumps(out))


def _continuous_rtol(ctx: Context) -> tuple[float, str]:
    """The continuous-loop equal-accuracy RK45 tolerance and where it comes from."""
    chosen = ctx.chosen()
    if "RK45" in chosen:
        return chosen["RK45"], "alternatives stage"
    h, T = ctx.helicopter, ctx.plan.acc_horizon
    ctx.progress("continuous reference for the RK45 equal-accuracy tolerance")
    cloop = ClosedLoop(h, comparison_config(T))
    cref = solve_ivp_response(cloop, T, "DOP853", REFERENCE_TOL)[1][:, -1]
    e_cont = state_error(heliafc_final(h, comparison_config(T)), cref)
    csweep = continuous_sweep(cloop, T, "RK45", cref, e_cont, ctx.progress)
    return csweep[-1]["rtol"], f"continuous RK45 sweep over {fmt(T)} s rerun in this stage"


def sampled_stage(ctx: Context) -> dict[str, Any]:
    """The sampled (1 kHz, ZOH) closed loop: heliafc's default mode against the alternatives."""
    h, plan, progress = ctx.helicopter, ctx.plan, ctx.progress
    H, Hpc, Hp = plan.samp_s, plan.samp_pc_s, plan.samp_plain_s
    loop = SampledLoop(h, sampled_config(H))
    n = loop.n_samples(H)
    idx = {H: n, Hpc: loop.n_samples(Hpc), Hp: loop.n_samples(Hp)}

    progress("heliafc sampled, timing")
    cfg_t = sampled_config(plan.cont_s)
    simulate(h, sampled_config(0.01))
    walls, _ = timed(lambda: simulate(h, cfg_t), plan.repeat)
    hel_per_s = min(walls) / plan.cont_s

    progress("reference (DOP853, rtol 1e-12, restarted every sample)")
    _, Xref, nref = sampled_solve_ivp_response(loop, H, "DOP853", REFERENCE_TOL)
    fine = simulate(h, dataclasses.replace(sampled_config(H, dt=1e-4), record_every=10))
    hel = simulate(h, dataclasses.replace(sampled_config(H), record_every=1))
    cont = simulate(h, dataclasses.replace(comparison_config(H), record_every=n))
    for r in (fine, hel, cont):
        if r.status.value != "ok":
            raise RuntimeError(f"heliafc run diverged: {r.exit}")
    Xh = np.asarray(hel.state)

    def ref_at(T: float) -> np.ndarray:
        return np.asarray(Xref[:, idx[T]])

    def e_hel(T: float) -> float:
        return state_error(Xh[idx[T]], ref_at(T))

    out: dict[str, Any] = {
        "closed_loop": "afc_hinf, bemt truth model, controller sampled at 1 kHz with "
        "zero-order hold, RK4 at 1 ms, no noise, Eq. (71) sine force from t = 0",
        "error_metric": "max abs final-state difference over the 13 plant states vs "
        "solve_ivp DOP853 rtol = atol = 1e-12 restarted at every sample",
        "sample_period_s": loop.h,
        "horizon_s": H,
        "python_control_horizon_s": Hpc,
        "plain_horizon_s": Hp,
        "reference": {
            "nfev": nref,
            "heliafc_dt_1e-4_max_diff": float(np.max(np.abs(np.asarray(fine.state) - Xref.T))),
        },
        "sampled_vs_continuous_loop_final_diff": state_error(Xh[n], cont.state[-1]),
        "heliafc": {
            "method": "RK4, dt 1 ms, controller at 1 kHz (ZOH)",
            "timing_duration_s": plan.cont_s,
            **stats(walls),
            "wall_per_sim_s": hel_per_s,
            "error": e_hel(H),
        },
    }
    tol_cont, source = _continuous_rtol(ctx)
    out["continuous_rtol"] = {"rtol": tol_cont, "source": source}

    def run(tol: float) -> tuple[np.ndarray, int]:
        _, X, nfev = sampled_solve_ivp_response(loop, H, "RK45", tol)
        return X[:, -1], nfev

    rows_sweep = sweep(run, H, ref_at(H), e_hel(H), progress, "sampled solve_ivp RK45")
    out["sweep"] = rows_sweep
    tol_samp = rows_sweep[-1]["rtol"]
    out["sampled_rtol"] = {
        "rtol": tol_samp,
        "meets": rows_sweep[-1]["error"] <= e_hel(H),
        "loosest_tried": tol_samp == TOLERANCES[0],
    }
    settings = [(tol_cont, "continuous equal accuracy"), (tol_samp, "sampled equal accuracy")]
    rows: list[dict[str, Any]] = [
        {
            "way": "heliafc",
            "blocks": "compiled",
            "setting": out["heliafc"]["method"],
            "horizon_s": H,
            "error": e_hel(H),
            "heliafc_error": e_hel(H),
            "wall_per_sim_s": hel_per_s,
            "ratio_vs_heliafc": 1.0,
        }
    ]

    def add(
        way: str,
        blocks: str,
        tol: float,
        basis: str,
        T: float,
        final: np.ndarray,
        wall: float,
        nfev: int | None,
    ) -> None:
        rows.append(
            {
                "way": way,
                "blocks": blocks,
                "method": "RK45",
                "rtol": tol,
                "setting": f"RK45, rtol = atol = {tol:.0e} ({basis})",
                "horizon_s": T,
                "error": state_error(final, ref_at(T)),
                "heliafc_error": e_hel(T),
                "nfev": nfev,
                "wall_s": wall,
                "wall_per_sim_s": wall / T,
                "ratio_vs_heliafc": wall / T / hel_per_s,
            }
        )

    for tol, basis in settings:
        progress(f"sampled solve_ivp RK45 rtol {tol:.0e}")
        t0 = time.perf_counter()
        _, X, nfev = sampled_solve_ivp_response(loop, H, "RK45", tol)
        add("solve_ivp", "compiled", tol, basis, H, X[:, -1], time.perf_counter() - t0, nfev)
    plant = python_control_plant(loop)
    sampled_python_control_response(loop, 2 * loop.h, plant=plant)  # warm (first-call costs)
    for tol, basis in settings:
        progress(f"sampled python-control RK45 rtol {tol:.0e}")
        loop.n_rhs = 0
        t0 = time.perf_counter()
        _, X = sampled_python_control_response(loop, Hpc, "RK45", tol, plant=plant)
        wall = time.perf_counter() - t0
        add("python_control", "compiled", tol, basis, Hpc, X[:, -1], wall, loop.n_rhs)

    progress("sampled, plain-Python blocks (subprocess)")
    plain_rows: list[tuple[str, str, float]] = [
        (w, "RK45", tol) for w in ("solve_ivp", "python_control") for tol, _ in settings
    ]
    spec = json.dumps({"T": Hp, "rows": plain_rows})
    code = (
        "from heliafc.experiments.bench.sampled import sampled_plain_probe; "
        f"sampled_plain_probe({spec!r})"
    )
    data = run_probe(code, {PROBE_ENV: "1"})
    out["plain_jit_disabled"] = data["jit_disabled"]
    d = data["heliafc"]
    final = np.array(d["final"])
    rows.append(
        {
            "way": "heliafc",
            "blocks": "plain",
            "setting": out["heliafc"]["method"],
            "horizon_s": Hp,
            "error": state_error(final, ref_at(Hp)),
            "heliafc_error": e_hel(Hp),
            "wall_s": d["wall_s"],
            "wall_per_sim_s": d["wall_s"] / Hp,
            "ratio_vs_heliafc": d["wall_s"] / Hp / hel_per_s,
            "final_state_diff_vs_compiled": state_error(final, Xh[idx[Hp]]),
        }
    )
    for i, (way, _, tol) in enumerate(plain_rows):
        d = data[str(i)]
        add(way, "plain", tol, settings[i % 2][1], Hp, np.array(d["final"]), d["wall_s"], None)
    out["rows"] = rows
    return out
