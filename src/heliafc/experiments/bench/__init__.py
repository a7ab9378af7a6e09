"""Speed benchmarks of the compiled closed loop, side by side with the alternatives.

``heliafc bench`` (and ``benchmarks/run.py``) measures, warm and in one process
so that the ratios hold on a noisy machine, one stage after another
(:data:`~heliafc.experiments.bench.stages.STAGES`):

- ``headline``: the full closed loop (truth model ``bemt``, ``afc_hinf``, RK4 at
  1 ms, 1 kHz controller, the sine-force paper scenario exp3) on one core;
- ``controllers``: a run of each controller, and one simulated second of ``trim``;
- ``batch``: a batch of such runs, sequentially and in a process pool;
- ``compile``: the first-call time in a fresh process with an empty
  ``NUMBA_CACHE_DIR``, and in a second one reusing that cache;
- ``alternatives``: the *same* continuous-time closed loop
  (:class:`~heliafc.experiments.bench.loops.ClosedLoop`) with python-control
  (``interconnect`` + ``input_output_response``) and ``solve_ivp``, at equal
  accuracy: for each ``solve_ivp`` method the loosest tolerance (rtol = atol,
  half decades from 1e-3) whose final-state error is at most that of heliafc's
  RK4 at 1 ms, against a tight reference (DOP853, rtol = atol = 1e-12);
- ``plain``: this project's kernel and the alternatives as plain Python
  (``NUMBA_DISABLE_JIT=1``, in a subprocess);
- ``sampled``: the *sampled* closed loop, heliafc's default and the paper's
  setting (:class:`~heliafc.experiments.bench.loops.SampledLoop`), with
  ``solve_ivp`` restarted at every sample and python-control run per sample;
- ``reproduce`` (with ``--record`` or when named): ``heliafc reproduce`` from a
  cold start.

The alternatives call the project's compiled (numba) building blocks from
Python, which favours them; the plain stages show them without. Nothing here
asserts a timing. ``--record FILE.md`` writes the results into the generated
blocks of a Markdown file (:mod:`heliafc.experiments.bench.record`).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from heliafc.experiments.bench.configs import comparison_config, headline_config, sampled_config
from heliafc.experiments.bench.loops import ClosedLoop, SampledLoop
from heliafc.experiments.bench.record import record
from heliafc.experiments.bench.report import summary
from heliafc.experiments.bench.responses import (
    python_control_plant,
    python_control_response,
    python_control_system,
    sampled_python_control_response,
    sampled_solve_ivp_response,
    solve_ivp_response,
)
from heliafc.experiments.bench.stages import (
    DEFAULT_STAGES,
    STAGE_NAMES,
    STAGES,
    Stage,
    markdown_report,
    run_benchmarks,
)
from heliafc.support.files import write_json

__all__ = [
    "STAGES",
    "ClosedLoop",
    "SampledLoop",
    "Stage",
    "add_arguments",
    "command_line",
    "comparison_config",
    "headline_config",
    "main_bench",
    "markdown_report",
    "python_control_plant",
    "python_control_response",
    "python_control_system",
    "run_benchmarks",
    "sampled_config",
    "sampled_python_control_response",
    "sampled_solve_ivp_response",
    "select_stages",
    "solve_ivp_response",
]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``heliafc bench``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    """
    parser.add_argument(
        "--quick", action="store_true", help="short horizons and few repeats (smoke test)"
    )
    parser.add_argument("--out", metavar="FILE.json", help="write the results as JSON")
    parser.add_argument("--markdown", action="store_true", help="print Markdown tables")
    parser.add_argument(
        "--record",
        metavar="FILE.md",
        help="write the results into the generated blocks of this Markdown file "
        "(docs/benchmarks.md); runs every stage unless --only is given",
    )
    parser.add_argument(
        "--only",
        action="append",
        choices=STAGE_NAMES,
        metavar="STAGE",
        help=f"run only this stage (repeatable; {', '.join(STAGE_NAMES)})",
    )
    parser.add_argument(
        "--skip",
        action="append",
        choices=STAGE_NAMES,
        metavar="STAGE",
        help="skip this stage (repeatable)",
    )
    parser.add_argument("--workers", type=int, default=2, help="batch pool size (default 2)")
    parser.add_argument("--no-progress", action="store_true", help="no progress display")


def select_stages(
    only: list[str] | None, skip: list[str] | None, record_all: bool = False
) -> list[str]:
    """Stage names to run, in registry order: ``only`` (or every stage with ``record_all``,
    else the default ones) without ``skip``."""
    if only:
        chosen = set(only)
    else:
        chosen = set(STAGE_NAMES if record_all else DEFAULT_STAGES)
    return [n for n in STAGE_NAMES if n in chosen and n not in set(skip or ())]


def command_line(args: argparse.Namespace) -> str:
    """The ``heliafc bench`` command with the options that shape the results (for stamps)."""
    words = ["heliafc", "bench"]
    if getattr(args, "quick", False):
        words.append("--quick")
    for flag in ("only", "skip"):
        for name in getattr(args, flag, None) or []:
            words += [f"--{flag}", name]
    if int(getattr(args, "workers", 2)) != 2:
        words += ["--workers", str(args.workers)]
    for flag in ("record", "out"):
        if getattr(args, flag, None):
            words += [f"--{flag}", str(getattr(args, flag))]
    return shlex.join(words)


def _usage_error(args: argparse.Namespace, stages: list[str]) -> str | None:
    """A one-line message for bad options, None when they are fine."""
    if int(getattr(args, "workers", 2)) < 1:
        return "--workers must be >= 1"
    if not stages:
        return "--only/--skip leave no stage to run"
    doc = getattr(args, "record", None)
    if doc:
        path = Path(doc)
        if path.exists() and not path.is_file():
            return f"--record {doc}: not a file"
        if not path.parent.is_dir():
            return f"--record {doc}: directory {path.parent} does not exist"
    return None


def main_bench(args: argparse.Namespace) -> int:
    """Run ``heliafc bench``; returns the exit code.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed :func:`add_arguments` options.

    Returns
    -------
    int
        0 on success, 2 on bad arguments (nothing run, nothing written).
    """
    doc = getattr(args, "record", None)
    stages = select_stages(getattr(args, "only", None), getattr(args, "skip", None), bool(doc))
    error = _usage_error(args, stages)
    if error:
        print(f"heliafc bench: error: {error}", file=sys.stderr)
        return 2
    res = run_benchmarks(
        quick=bool(getattr(args, "quick", False)),
        stages=stages,
        workers=int(getattr(args, "workers", 2)),
        progress=not getattr(args, "no_progress", False),
    )
    res["argv"] = list(sys.argv)
    out = getattr(args, "out", None)
    if out:
        write_json(out, res)
    print(markdown_report(res) if getattr(args, "markdown", False) else summary(res))
    if doc:
        names = record(doc, res, command_line(args))
        print(f"wrote {len(names)} generated blocks into {doc}")
    return 0
