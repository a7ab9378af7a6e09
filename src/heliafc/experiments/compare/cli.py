"""``heliafc compare``: its options and its command (check, run, write, print).

Every check runs before the first simulation, so bad input writes nothing:
an unknown or repeated controller, an invalid scenario, a bad ``--seeds``,
``--rotor`` or ``--workers``, or an ``--out`` that is a file or a non-empty
directory without ``--overwrite`` ends with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from heliafc.support.text import one_line

__all__ = [
    "MAX_SEEDS",
    "add_compare_arguments",
    "check_out",
    "default_controllers",
    "main_compare",
    "parse_controllers",
]

PROG = "heliafc compare"
#: Most seeds a comparison accepts.
MAX_SEEDS = 1000
_ROTORS = ("bemt", "printed", "linear")


def default_controllers() -> tuple[str, ...]:
    """Every registered controller but the ``trim`` placeholder."""
    from heliafc.control.controllers import CONTROLLERS

    return tuple(c for c in CONTROLLERS if c != "trim")


def _count(maximum: int) -> Callable[[str], int]:
    """An argparse ``type``: an integer from 1 to ``maximum``."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = 0
        if not 1 <= n <= maximum:
            raise argparse.ArgumentTypeError(
                f"must be an integer from 1 to {maximum}, got {text!r}"
            )
        return n

    return parse


def add_compare_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Register the options of ``heliafc compare`` on ``parser``; returns it."""
    from heliafc.control.controllers import CONTROLLERS

    parser.add_argument(
        "scenarios",
        nargs="+",
        metavar="SCENARIO",
        help="scenario TOML files or shipped scenario names (e.g. exp1 exp3)",
    )
    parser.add_argument(
        "--controllers",
        help=f"comma-separated controllers (registered: {', '.join(CONTROLLERS)}; "
        f"default: {','.join(default_controllers())})",
    )
    parser.add_argument("--out", required=True, help="output directory (created)")
    parser.add_argument(
        "--seeds",
        type=_count(MAX_SEEDS),
        default=1,
        help="runs per controller and scenario, seed i = the scenario's seed + i (default 1)",
    )
    parser.add_argument("--rotor", choices=_ROTORS, help="override the rotor model")
    parser.add_argument(
        "--workers", type=_count(256), default=2, help="worker processes (default 2)"
    )
    parser.add_argument(
        "--overwrite", action="store_true", help="replace the files of a comparison in --out"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--fast",
        action="store_true",
        help="the fast mode (HELIAFC_FAST=1): fused multiply-adds and polynomial trigonometry, "
        "results within rounding of the default ones (docs/architecture.md, The fast mode)",
    )
    return parser


def parse_controllers(text: str | None) -> tuple[str, ...]:
    """The ``--controllers`` list; ValueError naming what is wrong and what is allowed."""
    from heliafc.control.controllers import CONTROLLERS

    if text is None:
        return default_controllers()
    names = tuple(n.strip() for n in text.split(","))
    allowed = f"(allowed: {', '.join(CONTROLLERS)}, comma-separated)"
    if not any(names):
        raise ValueError(f"--controllers {text!r}: no controller named {allowed}")
    for name in names:
        if name not in CONTROLLERS:
            raise ValueError(f"--controllers: unknown controller {name!r} {allowed}")
        if names.count(name) > 1:
            raise ValueError(f"--controllers: {name!r} is given twice {allowed}")
    return names


def check_out(out: Path, overwrite: bool) -> None:
    """Refuse an ``--out`` that is a file, or a non-empty directory without ``overwrite``."""
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a directory")
    if not overwrite and out.is_dir() and any(out.iterdir()):
        raise ValueError(
            f"--out {out}: directory is not empty; pass --overwrite to replace its "
            "comparison files, or name a new directory"
        )


def _command(args: argparse.Namespace, controllers: Sequence[str]) -> str:
    parts = ["heliafc compare", *args.scenarios, "--controllers", ",".join(controllers)]
    parts += ["--seeds", str(args.seeds)]
    if args.rotor:
        parts += ["--rotor", args.rotor]
    if getattr(args, "fast", False):
        parts.append("--fast")
    return " ".join([*parts, "--out", str(args.out)])


def main_compare(args: argparse.Namespace) -> int:
    """``heliafc compare``: 0 on success, 2 on bad input (one line on stderr)."""
    from heliafc.experiments.compare.report import compare_document, fmt_ci, write_compare
    from heliafc.experiments.compare.runner import load_scenarios, run_compare

    out = Path(args.out)
    try:
        controllers = parse_controllers(args.controllers)
        check_out(out, args.overwrite)
        scenarios = load_scenarios(args.scenarios, args.rotor, args.seeds)
        entries = run_compare(
            scenarios, controllers, args.seeds, args.workers, progress=not args.no_progress
        )
    except ValueError as exc:  # ScenarioError, ParameterError and the checks above
        print(f"{PROG}: error: {one_line(str(exc), 2000)}", file=sys.stderr)
        return 2
    doc = compare_document(entries, controllers, args.seeds, _command(args, controllers))
    paths = write_compare(doc, scenarios, out)
    for entry in entries:
        print(f"{entry['name']} ({entry['rotor']} rotor)")
        for name, data in entry["controllers"].items():
            agg = data["aggregate"]
            counts = ", ".join(f"{n} {s}" for s, n in agg["status_counts"].items() if n)
            print(
                f"  {name:<10} {counts:<14} E pos {fmt_ci(agg['E_position_m'], args.seeds)} m, "
                f"E yaw {fmt_ci(agg['E_yaw_rad'], args.seeds)} rad"
            )
    print(f"wrote {out}/" + ", ".join(p.name for p in paths))
    return 0
