"""Markdown and one-line summaries of a benchmark result: one section per stage."""

from __future__ import annotations

import math
from typing import Any

from heliafc.sim.config import CONTROLLERS

__all__ = [
    "alternatives_section",
    "batch_section",
    "compile_section",
    "controllers_section",
    "fmt",
    "header_lines",
    "headline_section",
    "plain_section",
    "reproduce_section",
    "sampled_section",
    "summary",
]

_SAMPLED_LABELS = {
    ("heliafc", "compiled"): "heliafc `simulate` (compiled), default sampled mode",
    ("heliafc", "plain"): "heliafc `simulate` as plain Python (NUMBA_DISABLE_JIT=1)",
    ("solve_ivp", "compiled"): "solve_ivp restarted every sample, Python rhs",
    ("solve_ivp", "plain"): "solve_ivp restarted every sample, plain-Python rhs",
    ("python_control", "compiled"): "python-control `input_output_response` per sample",
    ("python_control", "plain"): "python-control per sample, plain-Python blocks",
}


def fmt(x: float, digits: int = 3) -> str:
    """``x`` with ``digits`` significant digits (exponent form below 1e-3 and from 1000)."""
    if x == 0 or not math.isfinite(x):
        return str(x)
    if abs(x) >= 1000 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def header_lines(res: dict[str, Any]) -> list[str]:
    """Date, machine and library versions of a run."""
    m = res["machine"]
    return [
        f"Date: {res['date']}{' (quick mode)' if res['quick'] else ''}  ",
        f"Machine: {m['nproc']} CPUs, {m['cpu']}, {m['platform']}  ",
        f"Python {m['python']}, numba {m['numba']}, numpy {m['numpy']}, scipy {m['scipy']}, "
        f"python-control {m['control']}",
        "",
    ]


def headline_section(res: dict[str, Any]) -> list[str]:
    """The paper scenario on one core."""
    hd, hc = res["headline"], res["heliafc_continuous"]
    return [
        f"### Full closed loop, one core ({hd['scenario']})",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| {fmt(hd['duration_s'])} s run, best of {hd['repeats']} | {fmt(hd['best_s'])} s "
        f"(median {fmt(hd['median_s'])} s) |",
        f"| wall time per 100 simulated s | {fmt(hd['wall_per_100_sim_s'])} s |",
        f"| simulated s per wall s | {fmt(hd['sim_s_per_wall_s'])} |",
        f"| RK4 steps per s | {fmt(hd['steps_per_s'])} |",
        f"| continuous controller (every RK4 stage), no noise, per 100 simulated s "
        f"| {fmt(hc['wall_per_sim_s'] * 100)} s |",
        "",
    ]


def controllers_section(res: dict[str, Any]) -> list[str]:
    """Each controller on the paper scenario."""
    c = res["controllers"]
    lines = [
        "### Each controller (exp3, bemt, 1 ms, 1 kHz), warm, one core",
        "",
        "| controller | best | median | status |",
        "|---|---|---|---|",
    ]
    for name in CONTROLLERS:
        e = c[name]
        lines.append(
            f"| {name}, {fmt(e['duration_s'])} s | {fmt(e['best_s'])} s "
            f"| {fmt(e['median_s'])} s | {e['status']} |"
        )
    t1 = c["trim_1_sim_s"]
    return [*lines, f"| trim, 1 s | {fmt(t1['best_s'])} s | {fmt(t1['median_s'])} s | |", ""]


def batch_section(res: dict[str, Any]) -> list[str]:
    """A batch of runs, sequential and pooled."""
    b = res["batch"]
    seq, pool = b["sequential"], b["pool"]
    return [
        f"### Batch of {b['runs']} runs of {fmt(b['duration_s'])} s (seeds 0..{b['runs'] - 1})",
        "",
        "| mode | wall | simulated s per wall s | diverged |",
        "|---|---|---|---|",
        f"| sequential, one process | {fmt(seq['wall_s'])} s "
        f"| {fmt(seq['sim_s_per_wall_s'])} | {seq['diverged']} |",
        f"| process pool, {pool['workers']} workers (warm; start "
        f"{fmt(pool['pool_start_s'])} s not counted) | {fmt(pool['wall_s'])} s "
        f"| {fmt(pool['sim_s_per_wall_s'])} | {pool['diverged']} |",
        f"| speedup | {fmt(b['speedup'])}x | | |",
        "",
    ]


def compile_section(res: dict[str, Any]) -> list[str]:
    """First-call times in fresh processes."""
    cc, cw = res["compile"]["clean_cache"], res["compile"]["cached"]
    return [
        "### Compilation (fresh process, 0.1 s run)",
        "",
        "| | import | first call (afc_hinf) | of which compile/load | then hinf "
        "| then continuous afc_hinf | whole process |",
        "|---|---|---|---|---|---|---|",
        *(
            f"| {label} | {fmt(d['import_s'])} s | {fmt(d['first_call_s'])} s "
            f"| {fmt(d['compile_or_load_s'])} s | {_opt_s(d, 'next_controller_s')} "
            f"| {_opt_s(d, 'continuous_s')} | {fmt(d['process_wall_s'])} s |"
            for label, d in (("empty NUMBA_CACHE_DIR", cc), ("same cache, second process", cw))
        ),
        "",
    ]


def _opt_s(d: dict[str, Any], key: str) -> str:
    """``d[key]`` in seconds, or a dash for a result recorded before it was measured."""
    return f"{fmt(d[key])} s" if key in d else "-"


def _plain_rows(res: dict[str, Any]) -> list[str]:
    """The plain-Python rows of the continuous comparison table."""
    pp = res["plain_python"]
    p = pp["continuous"]
    lines = [
        f"| heliafc as plain Python (NUMBA_DISABLE_JIT=1) | RK4, dt 1 ms, "
        f"{fmt(pp['duration_s'])} s run | = compiled "
        f"(diff {fmt(p['final_state_diff_vs_compiled'])}) | {fmt(p['wall_per_sim_s'])} s "
        f"| {fmt(p['ratio_vs_heliafc'])} |"
    ]
    for key, label in (
        ("solve_ivp", "solve_ivp, plain-Python rhs"),
        ("python_control", "python-control, plain-Python blocks"),
    ):
        for method in ("RK45", "DOP853"):
            e = pp[f"{key}/{method}"]
            lines.append(
                f"| {label} ({fmt(pp['alt_duration_s'])} s run) | {method}, rtol = atol = "
                f"{e['rtol']:.0e} | {fmt(e['error'])} (heliafc {fmt(pp['heliafc_error'])}) "
                f"| {fmt(e['wall_per_sim_s'])} s | {fmt(e['ratio_vs_heliafc'])} |"
            )
    return lines


def alternatives_section(res: dict[str, Any]) -> list[str]:
    """The continuous loop against the alternatives (with the plain rows when measured)."""
    a = res["alternatives"]
    hel = a["heliafc"]
    lines = [
        f"### Same closed loop, other ways ({a['closed_loop']})",
        "",
        f"Error: {a['error_metric']}, at t = {fmt(a['horizon_s'])} s "
        f"(python-control: t = {fmt(a['python_control']['horizon_s'])} s). "
        "Ratio: wall time per simulated second / heliafc's (continuous mode, same loop).",
        "",
        "| way | setting | final-state error | wall per simulated s | ratio |",
        "|---|---|---|---|---|",
        f"| heliafc (compiled) | {hel['method']} | {fmt(hel['error'])} "
        f"| {fmt(hel['wall_per_sim_s'])} s | 1 |",
    ]
    for method, e in a["solve_ivp"].items():
        q = e["equal_accuracy"]
        lines.append(
            f"| solve_ivp, Python rhs | {method}, rtol = atol = {q['rtol']:.0e}"
            f"{'' if q['meets'] else ' (tightest tried; error above heliafc)'} "
            f"| {fmt(q['error'])} | {fmt(q['wall_per_sim_s'])} s | {fmt(q['ratio_vs_heliafc'])} |"
        )
    pc = a["python_control"]
    for method in ("RK45", "DOP853"):
        e = pc[method]
        lines.append(
            f"| python-control interconnect + input_output_response | {method}, "
            f"rtol = atol = {e['rtol']:.0e} | {fmt(e['error'])} (heliafc "
            f"{fmt(pc['heliafc_error'])}) | {fmt(e['wall_per_sim_s'])} s "
            f"| {fmt(e['ratio_vs_heliafc'])} |"
        )
    if "plain_python" in res:
        lines += _plain_rows(res)
    lines += [
        "",
        "Tolerance sweeps (solve_ivp, loosest first, stopped at equal accuracy):",
        "",
        "| method | rtol | error | rhs evaluations | wall per simulated s |",
        "|---|---|---|---|---|",
    ]
    for method, e in a["solve_ivp"].items():
        for s in e["sweep"]:
            lines.append(
                f"| {method} | {s['rtol']:.0e} | {fmt(s['error'])} | {s['nfev']} "
                f"| {fmt(s['wall_per_sim_s'])} s |"
            )
    return [*lines, ""]


def plain_section(res: dict[str, Any]) -> list[str]:
    """heliafc's kernel as plain Python."""
    p = res["plain_python"]
    s, c = p["sampled"], p["continuous"]
    return [
        f"### Plain Python (NUMBA_DISABLE_JIT=1, {fmt(p['duration_s'])} s run, extrapolated)",
        "",
        "| loop | wall per simulated s | ratio vs compiled | final state vs compiled |",
        "|---|---|---|---|",
        f"| exp3, 1 kHz sampled, noise | {fmt(s['wall_per_sim_s'])} s "
        f"| {fmt(s['ratio_vs_heliafc'])} | {fmt(s['final_state_diff_vs_compiled'])} |",
        f"| continuous, no noise | {fmt(c['wall_per_sim_s'])} s "
        f"| {fmt(c['ratio_vs_heliafc'])} | {fmt(c['final_state_diff_vs_compiled'])} |",
        "",
    ]


def sampled_section(res: dict[str, Any]) -> list[str]:
    """The sampled loop against the alternatives."""
    sm = res["sampled"]
    ref = sm["reference"]
    lines = [
        f"### Sampled closed loop (heliafc's default), other ways ({sm['closed_loop']})",
        "",
        f"Error: {sm['error_metric']} (heliafc with dt = 0.1 ms and the same 1 kHz controller "
        f"agrees with that reference to {fmt(ref['heliafc_dt_1e-4_max_diff'])} over "
        f"{fmt(sm['horizon_s'])} s), at the end of each row's run. Ratio: wall time per "
        "simulated second / heliafc's (compiled, sampled mode, same loop, "
        f"{fmt(sm['heliafc']['timing_duration_s'])} s run). RK45 tolerances: "
        f"{sm['continuous_rtol']['rtol']:.0e} is the continuous-loop equal-accuracy choice "
        f"({sm['continuous_rtol']['source']}); {sm['sampled_rtol']['rtol']:.0e} is the loosest "
        "tolerance whose error on this sampled loop is at most heliafc's"
        + (" (the loosest tried)" if sm["sampled_rtol"]["loosest_tried"] else "")
        + ("" if sm["sampled_rtol"]["meets"] else " (none met it; tightest tried)")
        + f". Final state of this loop minus the continuous loop's at {fmt(sm['horizon_s'])} s: "
        f"{fmt(sm['sampled_vs_continuous_loop_final_diff'])}.",
        "",
        "| way | setting | run | final-state error | wall per simulated s | ratio |",
        "|---|---|---|---|---|---|",
    ]
    for r in sm["rows"]:
        err = fmt(r["error"])
        if r["way"] != "heliafc" or r["blocks"] != "compiled":
            err += f" (heliafc {fmt(r['heliafc_error'])})"
        if "final_state_diff_vs_compiled" in r:
            err += f"; vs compiled {fmt(r['final_state_diff_vs_compiled'])}"
        lines.append(
            f"| {_SAMPLED_LABELS[(r['way'], r['blocks'])]} | {r['setting']} "
            f"| {fmt(r['horizon_s'])} s | {err} | {fmt(r['wall_per_sim_s'])} s "
            f"| {fmt(r['ratio_vs_heliafc'])} |"
        )
    lines += [
        "",
        "Tolerance sweep (solve_ivp RK45 restarted every sample, loosest first, stopped at "
        "equal accuracy):",
        "",
        "| rtol | error | rhs evaluations | wall per simulated s |",
        "|---|---|---|---|",
    ]
    for e in sm["sweep"]:
        lines.append(
            f"| {e['rtol']:.0e} | {fmt(e['error'])} | {e['nfev']} | {fmt(e['wall_per_sim_s'])} s |"
        )
    return [*lines, ""]


def reproduce_section(res: dict[str, Any]) -> list[str]:
    """``heliafc reproduce`` from a cold start."""
    r = res["reproduce"]
    return [
        f"### `{r['command']}`, fresh processes",
        "",
        "| numba cache | wall |",
        "|---|---|",
        f"| empty (cold start, compilation included) | {fmt(r['cold_wall_s'])} s |",
        f"| the one the cold run filled | {fmt(r['cached_wall_s'])} s |",
        "",
    ]


def summary(res: dict[str, Any]) -> str:
    """The few lines ``heliafc bench`` prints without ``--markdown``."""
    out = []
    if "headline" in res:
        hd = res["headline"]
        out.append(
            f"100 s exp3 afc_hinf at 1 ms / 1 kHz: {fmt(hd['wall_per_100_sim_s'])} s "
            f"({fmt(hd['sim_s_per_wall_s'])} sim s per s, {fmt(hd['steps_per_s'])} steps/s)"
        )
    if "alternatives" in res:
        a = res["alternatives"]
        for m, e in a["solve_ivp"].items():
            ratio = fmt(e["equal_accuracy"]["ratio_vs_heliafc"])
            out.append(f"solve_ivp {m} at equal accuracy: {ratio}x slower")
        for m in ("RK45", "DOP853"):
            out.append(
                f"python-control {m}: {fmt(a['python_control'][m]['ratio_vs_heliafc'])}x slower"
            )
    if "plain_python" in res:
        ratio = fmt(res["plain_python"]["sampled"]["ratio_vs_heliafc"])
        out.append(f"plain Python: {ratio}x slower")
    if "sampled" in res:
        for r in res["sampled"]["rows"]:
            if r["way"] == "heliafc" and r["blocks"] == "compiled":
                continue
            out.append(
                f"sampled loop, {r['way']} ({r['blocks']}) {r['setting']}: "
                f"{fmt(r['ratio_vs_heliafc'])}x slower, error {fmt(r['error'])} "
                f"(heliafc {fmt(r['heliafc_error'])})"
            )
    if "reproduce" in res:
        r = res["reproduce"]
        out.append(
            f"heliafc reproduce from a cold start: {fmt(r['cold_wall_s'])} s "
            f"({fmt(r['cached_wall_s'])} s with the cache filled)"
        )
    return "\n".join(out)
