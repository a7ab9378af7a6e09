"""``heliafc montecarlo``: its options and its command (parse, run, print)."""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.experiments.campaign.executors import EXECUTORS
from heliafc.experiments.campaign.runner import CampaignSummary, inert_parameters, run_campaign
from heliafc.experiments.campaign.seeding import as_vary
from heliafc.experiments.campaign.store import load_records
from heliafc.experiments.campaign.worker import BatchFn, RunFn
from heliafc.support.text import one_line

__all__ = ["add_montecarlo_arguments", "main_montecarlo"]

PROG = "heliafc montecarlo"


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
        "--resume",
        action="store_true",
        help="finish the campaign in --out (run missing runs only), or extend it to more --runs",
    )
    parser.add_argument(
        "--trace-runs",
        type=int,
        default=50,
        help="runs that record a position-error trace for the envelope figure (default 50)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--fast",
        action="store_true",
        help="the fast mode (HELIAFC_FAST=1): fused multiply-adds and polynomial trigonometry, "
        "results within rounding of the default ones (docs/architecture.md, The fast mode)",
    )
    return parser


def _print_summary(cs: CampaignSummary) -> None:
    lines = [
        f"{cs.runs} runs ({cs.new_runs} new) in {cs.elapsed:.1f} s -> {cs.out_dir}",
        f"{'controller':<12} {'ok':>5} {'head':>5} {'div':>5} {'fail':>5} "
        f"{'E_pos mean':>11} {'median':>9} {'p95':>9} {'max':>9} {'E_yaw mean':>11} {'p95':>9}",
    ]

    def f(x: float | None) -> str:
        return "-" if x is None else f"{x:.4g}"

    for ctrl, e in cs.summary["controllers"].items():
        c, p, y = e["counts"], e["E_position_m"], e["E_yaw_rad"]
        lines.append(
            f"{ctrl:<12} {c['ok']:>5} {c['heading_lost']:>5} {c['diverged']:>5} {c['failed']:>5} "
            f"{f(p['mean']):>11} {f(p['median']):>9} {f(p['p95']):>9} {f(p['max']):>9} "
            f"{f(y['mean']):>11} {f(y['p95']):>9}"
        )
    lines.append("files: " + ", ".join(p.name for p in cs.files.values()))
    print("\n".join(lines))


def _sigterm(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def _error(exc: BaseException) -> int:
    print(f"{PROG}: error: {one_line(str(exc))}", file=sys.stderr)
    return 2


def main_montecarlo(
    args: argparse.Namespace, run_fn: RunFn | None = None, batch_fn: BatchFn | None = None
) -> int:
    """``heliafc montecarlo``: run a campaign; 0 on success, 2 on bad input, 130 on interrupt.

    ``run_fn``, ``batch_fn``: as :func:`run_campaign`'s (tests).

    Bad input prints one line ``heliafc montecarlo: error: ...`` to stderr.
    SIGTERM is handled like Ctrl-C while the campaign runs.
    """
    scheduler = getattr(args, "scheduler", None)
    executor = getattr(args, "executor", None) or ("dask" if scheduler else "process")
    runs = getattr(args, "runs", None)
    out = getattr(args, "out", None)
    try:
        if runs is None or runs < 1:
            raise CampaignError(f"--runs must be an integer >= 1, got {runs}")
        if not out:
            raise CampaignError("--out DIR is required")
        vary = as_vary(getattr(args, "vary", None) or [])
        inert = inert_parameters(args.scenario, vary)
    except ValueError as exc:  # CampaignError, ScenarioError, ParameterError: one line
        return _error(exc)
    if inert:
        print(
            f"{PROG}: warning: --vary {', '.join(inert)} has no effect: the truth model of this "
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
            batch_fn=batch_fn,
            trace_runs=getattr(args, "trace_runs", 50),
        )
    except KeyboardInterrupt:
        n = len(load_records(out, runs))
        print(
            f"{PROG}: interrupted; {n} of {runs} runs are saved in {out}; "
            "run the same command with --resume to finish",
            file=sys.stderr,
        )
        return 130
    except ValueError as exc:  # CampaignError, ScenarioError, ParameterError: one line
        return _error(exc)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    _print_summary(cs)
    return 0
