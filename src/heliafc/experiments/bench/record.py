"""Generated blocks of docs/benchmarks.md: the run, one per stage, and the speed targets.

``heliafc bench --record FILE.md`` (``make bench-record``) rewrites, in one
atomic write, the block ``bench: run`` (date, machine, versions, load, plan),
``bench: NAME`` for every stage it ran (blocks of stages it did not run are
left as they are), and ``bench: targets``: each speed target of the project
with the measured value and a verdict from :func:`verdict`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from heliafc.experiments.bench.report import fmt, header_lines
from heliafc.experiments.bench.stages import STAGES
from heliafc.support.files import write_text
from heliafc.support.text import block_markers, replace_block, stamp_line

__all__ = [
    "CAMPAIGN_LIMIT_S",
    "OTHER_LOAD",
    "TARGETS",
    "Target",
    "blocks",
    "other_load",
    "record",
    "run_block",
    "targets_block",
    "verdict",
]

#: The wall-time target of ``heliafc montecarlo exp1 --runs 10000`` on 2 cores, s.
CAMPAIGN_LIMIT_S = 300.0
#: A 1-minute load average at the start of the run at least this high counts as other load.
OTHER_LOAD = 0.5

#: The rule of the ``met`` column, as the targets block states it.
RULE = (
    "Rule of the *met* column (`heliafc.experiments.bench.record.verdict`): *yes* when every "
    "value of the row is within the target: a time at most the limit, a speed ratio "
    "(wall time per simulated second over heliafc's on the same loop) at least the target, "
    "so the smallest ratio over the row's methods and tolerances decides; *no* otherwise; "
    "*not measured* when the stage that measures it did not run, or in a `--quick` run."
)

Rows = list[tuple[str, list[float]]]


@dataclasses.dataclass(frozen=True)
class Target:
    """A speed target: ``claim`` holds when the measured values are within ``limit``.

    Parameters
    ----------
    claim : str
        The target in words, with its limit.
    limit : float
        Seconds (``at_most``) or a speed ratio (not ``at_most``).
    at_most : bool
        True: every value must be <= limit; False: every value >= limit.
    unit : str
        ``"s"`` or ``"x"`` (how values are printed).
    rows : callable
        ``rows(results)``: (label, measured values) per row; no values when not measured.
    """

    claim: str
    limit: float
    at_most: bool
    unit: str
    rows: Callable[[dict[str, Any]], Rows]


def verdict(values: Sequence[float], limit: float, at_most: bool) -> str:
    """``yes`` when every value is within ``limit``, ``no`` otherwise, ``not measured`` when
    there are none (see :data:`RULE`)."""
    if not values:
        return "not measured"
    worst = max(values) if at_most else min(values)
    return "yes" if (worst <= limit if at_most else worst >= limit) else "no"


def _headline(res: dict[str, Any]) -> Rows:
    hd = res.get("headline")
    return [("", [hd["wall_per_100_sim_s"]] if hd else [])]


def _continuous(res: dict[str, Any]) -> Rows:
    hc = res.get("heliafc_continuous")
    return [("", [hc["wall_per_sim_s"] * 100.0] if hc else [])]


def _reproduce(res: dict[str, Any]) -> Rows:
    r = res.get("reproduce")
    if r is None or res["plan"]["reproduce_args"]:  # not run, or not the whole paper
        return [("", [])]
    return [("", [r["cold_wall_s"]])]


def _campaign(res: dict[str, Any]) -> Rows:
    p = res.get("campaign", {}).get("projected_10000")
    values = [p["wall_s"]] if p and p["workers"] == 2 else []
    return [("projected from the campaign stage's batched rate on 2 workers", values)]


def _ratios(way: str) -> Callable[[dict[str, Any]], Rows]:
    """Rows of ratios of ``way`` (solve_ivp, python_control): sampled and continuous loop,
    compiled and plain-Python blocks."""

    def rows(res: dict[str, Any]) -> Rows:
        sm = res.get("sampled", {}).get("rows", [])

        def sampled(blocks: str) -> list[float]:
            return [r["ratio_vs_heliafc"] for r in sm if (r["way"], r["blocks"]) == (way, blocks)]

        cont: list[float] = []
        if "alternatives" in res:
            a = res["alternatives"]
            if way == "solve_ivp":
                cont = [e["equal_accuracy"]["ratio_vs_heliafc"] for e in a["solve_ivp"].values()]
            else:
                cont = [a["python_control"][m]["ratio_vs_heliafc"] for m in ("RK45", "DOP853")]
        pp = res.get("plain_python", {})
        plain = [pp[k]["ratio_vs_heliafc"] for k in (f"{way}/RK45", f"{way}/DOP853") if k in pp]
        return [
            ("sampled 1 kHz loop (the paper's setting), compiled blocks", sampled("compiled")),
            ("sampled 1 kHz loop, plain-Python blocks", sampled("plain")),
            ("continuous loop, compiled blocks", cont),
            ("continuous loop, plain-Python blocks", plain),
        ]

    return rows


TARGETS: tuple[Target, ...] = (
    Target(
        "100 s paper scenario (exp3, afc_hinf, bemt) at 1 ms, controller sampled at 1 kHz, "
        "warm, one core, in at most 0.08 s",
        0.08,
        True,
        "s",
        _headline,
    ),
    Target(
        "100 s of the same loop with the controller continuous (every RK4 stage, no noise), "
        "warm, one core, in at most 0.25 s",
        0.25,
        True,
        "s",
        _continuous,
    ),
    Target(
        "at least 100x faster than python-control at equal accuracy",
        100.0,
        False,
        "x",
        _ratios("python_control"),
    ),
    Target(
        "at least 100x faster than solve_ivp at equal accuracy",
        100.0,
        False,
        "x",
        _ratios("solve_ivp"),
    ),
    Target(
        "`heliafc montecarlo exp1 --runs 10000` on 2 cores in at most 300 s",
        CAMPAIGN_LIMIT_S,
        True,
        "s",
        _campaign,
    ),
    Target(
        "`heliafc reproduce` (the whole paper) from a cold start in at most 60 s",
        60.0,
        True,
        "s",
        _reproduce,
    ),
)


def _measured(values: Sequence[float], unit: str) -> str:
    if not values:
        return "-"
    lo, hi = min(values), max(values)
    text = fmt(lo) if lo == hi else f"{fmt(lo)}-{fmt(hi)}"
    return f"{text} s" if unit == "s" else f"{text}x"


def targets_block(res: dict[str, Any], targets: Sequence[Target] = TARGETS) -> str:
    """The targets table (without the stamp line) of a benchmark result."""
    lines = ["| target | measured | met |", "|---|---|---|"]
    for t in targets:
        for label, values in t.rows(res):
            met = "not measured" if res["quick"] else verdict(values, t.limit, t.at_most)
            claim = f"{t.claim}: {label}" if label else t.claim
            lines.append(f"| {claim} | {_measured(values, t.unit)} | {met} |")
    lines += ["", RULE]
    if other_load(res.get("load_average", {}).get("start")):
        lines += [
            "",
            "This run had other load on the machine (first block): the wall times, and with "
            "them the verdicts on the time limits, may be worse than on an idle machine.",
        ]
    return "\n".join(lines)


def other_load(start: float | None) -> bool:
    """Whether the machine had other load at the start of the run (see :data:`OTHER_LOAD`)."""
    return start is not None and start >= OTHER_LOAD


def run_block(res: dict[str, Any]) -> str:
    """Date, machine, versions, load and plan of a run (without the stamp line)."""
    p, prov, load = res["plan"], res["provenance"], res["load_average"]
    start, end = load["start"], load["end"]
    if start is None:
        load_text = "Load average: not available on this platform."
    else:
        state = (
            "the machine had other load: wall times may be longer than on an idle machine, "
            "and ratios of timings taken at different moments of the run may be skewed"
            if other_load(start)
            else "no other load at the start"
        )
        load_text = (
            f"Load: 1-minute load average {start:.2f} at the start and "
            f"{end:.2f} at the end of the run, on {res['machine']['nproc']} cores; "
            f"{state} (threshold {OTHER_LOAD} at the start)."
        )
    lines = [
        *header_lines(res)[:-1],
        "",
        f"heliafc {prov['heliafc']}, git {prov['git'] or 'unknown'}; stages: "
        f"{', '.join(res['stages'])}; the whole run took {fmt(res['wall_s'])} s.",
        "",
        load_text,
        "",
        f"Plan: headline and controllers {fmt(p['headline_s'])} s runs, best of {p['repeat']}; "
        f"batch {p['batch_runs']} runs of {fmt(p['batch_s'])} s on {p['workers']} workers; "
        f"campaign {p['campaign_runs']} runs of {fmt(p['campaign_s'])} s on 1 and "
        f"{p['workers']} workers, fastest of {p.get('campaign_repeat', 1)} "
        f"({p['campaign_machinery_runs']} without simulations); "
        f"heliafc's timing on each comparison loop over {fmt(p['cont_s'])} s; continuous-loop "
        f"errors at t = {fmt(p['acc_horizon'])} s (python-control {fmt(p['pc_horizon'])} s); "
        f"plain-Python runs {fmt(p['plain_s'])} s (alternatives {fmt(p['plain_alt_s'])} s); "
        f"sampled loop {fmt(p['samp_s'])} s (python-control {fmt(p['samp_pc_s'])} s, "
        f"plain-Python {fmt(p['samp_plain_s'])} s).",
    ]
    return "\n".join(lines)


def blocks(res: dict[str, Any]) -> dict[str, str]:
    """Name -> content (without the stamp line) of every block this result rewrites."""
    out = {"bench: run": run_block(res)}
    for s in STAGES:
        if s.key in res:
            out[f"bench: {s.name}"] = "\n".join(s.section(res)).strip("\n")
    out["bench: targets"] = targets_block(res)
    return out


def record(doc: str | Path, res: dict[str, Any], command: str) -> list[str]:
    """Rewrite the generated blocks of ``doc`` from ``res`` in one atomic write.

    Each block starts with :func:`~heliafc.support.text.stamp_line` of ``command``.
    Returns the names of the blocks written.
    """
    path = Path(doc)
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    stamp = stamp_line(command)
    written = blocks(res)
    for name, content in written.items():
        text = replace_block(text, *block_markers(name), f"{stamp}\n\n{content}")
    write_text(path, text)
    return list(written)
