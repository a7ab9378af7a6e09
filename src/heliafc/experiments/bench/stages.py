"""The registry of benchmark stages and the run that goes through them.

A stage is a name (``--only NAME``), the key of its result, the function that
measures it from a :class:`~heliafc.experiments.bench.measure.Context`, and the
Markdown section that reports it. Adding a stage is one entry of :data:`STAGES`.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import time
from collections.abc import Callable, Sequence
from typing import Any

from heliafc.experiments.bench import report
from heliafc.experiments.bench.campaign_stage import campaign_section, campaign_stage
from heliafc.experiments.bench.compare import alternatives_stage, plain_stage
from heliafc.experiments.bench.configs import comparison_config, headline_config
from heliafc.experiments.bench.measure import (
    Context,
    load_average,
    machine_info,
    make_plan,
    stats,
    timed,
)
from heliafc.experiments.bench.python_loop import python_section, python_stage
from heliafc.experiments.bench.sampled import sampled_stage
from heliafc.experiments.bench.speed import (
    batch_stage,
    compile_stage,
    controllers_stage,
    headline_stage,
    reproduce_stage,
)
from heliafc.params import load_helicopter
from heliafc.sim.simulate import simulate
from heliafc.support.progress import progress_bar
from heliafc.support.provenance import git_revision, package_version

__all__ = [
    "DEFAULT_STAGES",
    "STAGES",
    "STAGE_NAMES",
    "Stage",
    "markdown_report",
    "run_benchmarks",
    "stage",
]


@dataclasses.dataclass(frozen=True)
class Stage:
    """One benchmark stage.

    Parameters
    ----------
    name : str
        Its name on the command line (``--only``, ``--skip``).
    key : str
        Key of its result in the benchmark's JSON.
    run : callable
        ``run(context) -> dict``, the measurement.
    section : callable
        ``section(results) -> list of Markdown lines``, called when ``key`` is present.
    default : bool
        Run by ``heliafc bench`` without ``--only``; the others run with
        ``--record`` or when named.
    """

    name: str
    key: str
    run: Callable[[Context], dict[str, Any]]
    section: Callable[[dict[str, Any]], list[str]]
    default: bool = True


STAGES: tuple[Stage, ...] = (
    Stage("headline", "headline", headline_stage, report.headline_section),
    Stage("controllers", "controllers", controllers_stage, report.controllers_section),
    Stage("batch", "batch", batch_stage, report.batch_section),
    Stage("campaign", "campaign", campaign_stage, campaign_section),
    Stage("compile", "compile", compile_stage, report.compile_section),
    Stage("alternatives", "alternatives", alternatives_stage, report.alternatives_section),
    Stage("plain", "plain_python", plain_stage, report.plain_section),
    Stage("sampled", "sampled", sampled_stage, report.sampled_section),
    Stage("python", "python", python_stage, python_section),
    Stage("reproduce", "reproduce", reproduce_stage, report.reproduce_section, default=False),
)
STAGE_NAMES = tuple(s.name for s in STAGES)
DEFAULT_STAGES = tuple(s.name for s in STAGES if s.default)


def stage(name: str) -> Stage:
    """The stage called ``name``; ValueError naming the allowed ones otherwise."""
    for s in STAGES:
        if s.name == name:
            return s
    raise ValueError(f"unknown stage {name!r} (allowed: {', '.join(STAGE_NAMES)})")


def run_benchmarks(
    quick: bool = False,
    stages: Sequence[str] = DEFAULT_STAGES,
    workers: int = 2,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the benchmarks and return the results as a JSON-ready dict.

    Parameters
    ----------
    quick : bool
        Short horizons and few repeats (a smoke test; the numbers mean little).
    stages : sequence of str
        Names from :data:`STAGE_NAMES`, run in registry order.
    workers : int
        Processes of the batch pool.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    dict
        ``date``, ``quick``, ``machine``, ``plan``, ``provenance``, the load
        average at the start and the end, the whole run's ``wall_s``, the
        continuous-loop timing every ratio refers to, and one entry per stage.
    """
    chosen = [stage(name) for name in stages]
    order = [s for s in STAGES if s in chosen]
    plan = make_plan(quick, workers)
    h = load_helicopter("paper")
    res: dict[str, Any] = {
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "quick": quick,
        "machine": machine_info(),
        "plan": dataclasses.asdict(plan),
        "provenance": {"heliafc": package_version(), "git": git_revision()},
        "stages": [s.name for s in order],
        "load_average": {"start": load_average()},
    }
    t_run = time.perf_counter()
    with progress_bar("bench", total=len(order), enabled=progress) as advance:
        simulate(h, headline_config(0.01))  # load or compile before any timing
        cont_cfg = comparison_config(plan.cont_s)
        simulate(h, dataclasses.replace(cont_cfg, duration=0.01, record_every=1))
        walls, _ = timed(lambda: simulate(h, cont_cfg), plan.repeat)
        res["heliafc_continuous"] = {
            "duration_s": plan.cont_s,
            **stats(walls),
            "wall_per_sim_s": min(walls) / plan.cont_s,
        }
        for s in order:
            advance(s.name, 0)

            def relabel(label: str, name: str = s.name) -> None:
                advance(f"{name}: {label}", 0)

            res[s.key] = s.run(Context(h, plan, res, relabel))
            advance(f"{s.name} done")
    res["wall_s"] = time.perf_counter() - t_run
    res["load_average"]["end"] = load_average()
    return res


def markdown_report(res: dict[str, Any]) -> str:
    """Markdown tables of a :func:`run_benchmarks` result, one section per stage run.

    Parameters
    ----------
    res : dict

    Returns
    -------
    str
    """
    lines = report.header_lines(res)
    for s in STAGES:
        if s.key in res:
            lines += s.section(res)
    return "\n".join(lines)
