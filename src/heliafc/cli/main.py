"""The ``heliafc`` command: parse, call, print.

Subcommands: ``run``, ``reproduce``, ``synth``, ``montecarlo``, ``bench``, ``compare``,
``schema`` (:mod:`heliafc.cli.schema`), ``animate`` (:mod:`heliafc.cli.animate`).
Bad input (an invalid scenario or helicopter file, a bad option) ends with a
one-line message on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

if TYPE_CHECKING:
    from heliafc.experiments.scenario import Scenario

__all__ = ["build_parser", "main"]

EXIT_OK = 0
EXIT_USAGE = 2

_N = TypeVar("_N", int, float)


class UsageError(Exception):
    """Bad input found by the command line itself; its message is one line."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {' '.join(message.split())}\n")


def _number_type(
    kind: Callable[[str], _N], minimum: _N, *, exclusive: bool = False
) -> Callable[[str], _N]:
    """An argparse ``type``: text -> ``kind`` (int or float), finite and >= (or >) ``minimum``."""
    bound = f"{'>' if exclusive else '>='} {minimum:g}"
    what = f"an integer {bound}" if kind is int else f"a number {bound}"
    out_of_range = what if kind is int else f"a finite number {bound}"

    def parse(text: str) -> _N:
        try:
            x = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
        if not (x > minimum if exclusive else x >= minimum) or x == float("inf"):
            raise argparse.ArgumentTypeError(f"must be {out_of_range}, got {text!r}")
        return x

    return parse


_positive_float = _number_type(float, 0.0, exclusive=True)
_seed = _number_type(int, 0)
_workers = _number_type(int, 1)


def _check_out(path: Path) -> None:
    if path.exists() and not path.is_dir():
        raise UsageError(f"--out {path}: exists and is not a directory")


# ---------------------------------------------------------------------------
# Handlers


def _cmd_run(args: argparse.Namespace) -> int:
    from heliafc.experiments.runs import run_scenario
    from heliafc.experiments.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    scenario = _override(
        scenario,
        {
            "duration": ("--duration", args.duration),
            "seed": ("--seed", args.seed),
            "rotor": ("--rotor", args.rotor),
        },
    )
    out = Path(args.out)
    _check_out(out)
    if not args.overwrite and out.is_dir() and any(out.iterdir()):
        raise UsageError(f"--out {out}: directory is not empty; pass --overwrite to replace it")
    summary = run_scenario(scenario, out, progress=not args.no_progress)
    _print_summary(summary, out)
    return EXIT_OK


def _override(scenario: Scenario, changes: dict[str, tuple[str, Any]]) -> Scenario:
    """Apply command-line overrides ``{field: (option, value or None)}`` one by one.

    A value the scenario refuses is reported against its option
    (``"--duration 0.0015: exp1.toml: field 'simulation.dt': ..."``).
    """
    from heliafc.experiments.scenario import ScenarioError

    for name, (option, value) in changes.items():
        if value is None:
            continue
        try:
            scenario = scenario.replace(**{name: value})
        except ScenarioError as exc:
            shown = f"{value:g}" if isinstance(value, float) else str(value)
            raise UsageError(f"{option} {shown}: {exc}") from None
    return scenario


def _fmt(x: Any, digits: int = 4) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _print_summary(summary: dict[str, Any], out: Path) -> None:
    from rich.console import Console
    from rich.table import Table

    from heliafc.experiments.runs import RUN_FILES

    table = Table(
        title=f"{summary['scenario']} ({summary['rotor']} rotor, {summary['duration']:g} s)"
    )
    for col in (
        "controller",
        "status",
        "E pos (m)",
        "E yaw (rad)",
        "final pos (m)",
        "final yaw (rad)",
        "max |roll|",
        "max |pitch|",
    ):
        table.add_column(col, justify="left" if col in ("controller", "status") else "right")
    for name, m in summary["controllers"].items():
        status = m["status"]
        if status != "ok":
            status = f"{status} at {_fmt(m.get('time'), 2)} s"
        table.add_row(
            name,
            status,
            _fmt(m["E_position_m"]),
            _fmt(m["E_yaw_rad"]),
            _fmt(m["final_position_error_m"]),
            _fmt(m["final_yaw_error_rad"]),
            _fmt(m["max_abs_roll_rad"], 3),
            _fmt(m["max_abs_pitch_rad"], 3),
        )
    console = Console()
    console.width = max(console.width, 110)
    console.print(table)
    skipped = summary.get("not_written", {})
    written = [n for n in RUN_FILES if n not in skipped]
    console.print(f"wrote {out}/" + ", ".join(written))
    for reason in dict.fromkeys(skipped.values()):
        names = ", ".join(n for n, r in skipped.items() if r == reason)
        console.print(f"not written: {names} ({reason})")


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from heliafc.experiments.paper.report import reproduce

    out = Path(args.out)
    _check_out(out)
    rotors = ["bemt", "printed", "linear"] if args.rotor == "all" else [args.rotor]
    if args.duration is not None:  # report a bad --duration against the option
        from heliafc.experiments.paper.experiments import job_scenario, jobs_for

        for job in jobs_for(rotors):
            _override(job_scenario(job), {"duration": ("--duration", args.duration)})
    result = reproduce(
        out,
        rotors=rotors,
        duration=args.duration,
        workers=args.workers,
        progress=not args.no_progress,
    )
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Claims of the paper's text (details: report.md)")
    for col in ("rotor", "claim", "verdict"):
        table.add_column(col)
    for c in result["claims"]:
        table.add_row(c["rotor"], c["claim"], c["verdict"])
    console = Console()
    console.width = max(console.width, 110)
    console.print(table)
    console.print(f"wrote {out}/tables.md, tables.json, report.md and figures per rotor model")
    return EXIT_OK


def _cmd_synth(args: argparse.Namespace) -> int:
    from heliafc.control import gains as gain_files
    from heliafc.control.gains_report import summary_report

    extra = None
    if args.verify:
        try:
            loaded = gain_files.load_gains(args.verify)
            extra = dataclasses.replace(loaded, source=f"{args.verify}: {loaded.source}")
        except gain_files.GainFileError as exc:
            raise UsageError(str(exc)) from None
    try:
        text, synthesized = summary_report(gamma=args.gamma, objective=args.objective, extra=extra)
    except RuntimeError as exc:
        print(f"heliafc synth: {exc}", file=sys.stderr)
        return 1
    print(text)
    if args.save:
        path = gain_files.save_gains(args.save, synthesized)
        print(f'wrote {path} (use it as [controllers] gains = "{path}" in a scenario)')
    from heliafc.control import hinf

    checks = (
        hinf.verify(hinf.position_channel(), synthesized.K1, args.gamma),
        hinf.verify(hinf.yaw_channel(), synthesized.K2, args.gamma),
    )
    return EXIT_OK if all(c.passes for c in checks) else 1


def _cmd_montecarlo(args: argparse.Namespace) -> int:
    from heliafc.experiments.campaign.cli import main_montecarlo

    return main_montecarlo(args)


def _cmd_bench(args: argparse.Namespace) -> int:
    from heliafc.experiments.bench import main_bench

    return main_bench(args)


def _cmd_compare(args: argparse.Namespace) -> int:
    from heliafc.experiments.compare.cli import main_compare

    return main_compare(args)


# ---------------------------------------------------------------------------
# Parser


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``heliafc`` parser. ``command``: the chosen subcommand, if known, so that
    the options of externally provided subcommands are only imported when needed."""
    parser = _Parser(
        prog="heliafc",
        description="Unmanned-helicopter simulation and acceleration-feedback-enhanced "
        "H-infinity control (He & Han, JGCD 2010).",
    )
    from heliafc.support.provenance import package_version

    parser.add_argument("--version", action="version", version=f"heliafc {package_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    rotors = ("bemt", "printed", "linear")
    p = sub.add_parser(
        "run",
        help="run a scenario with every listed controller",
        description="Run every controller of a scenario file (or a shipped scenario by "
        "name: exp1..exp5, exp2-sat..exp5-sat, circle, gust, wind, realistic, the flight "
        "modes forward, backward, sideways, climb, descent, pirouette, figure8) and write "
        "summary.json, timeseries.npz, "
        "response.png, inputs.png, path3d.png and manifest.json into --out.",
    )
    p.add_argument("scenario", help="scenario TOML file, or a shipped scenario name (e.g. exp3)")
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument("--duration", type=_positive_float, help="override the duration, s")
    p.add_argument("--seed", type=_seed, help="override the noise seed")
    p.add_argument("--rotor", choices=rotors, help="override the rotor model")
    p.add_argument(
        "--overwrite", action="store_true", help="replace the run files in a non-empty --out"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(handler=_cmd_run)

    p = sub.add_parser(
        "reproduce",
        help="reproduce the paper: Tables 3-4, Figs. 5-14, report",
        description="Run experiments 1-5 (Table 2) with both controllers and 2-5 with the "
        "limits (75) for afc_hinf, for each rotor model; write tables.md, tables.json, "
        "report.md and <rotor>/fig05.png ... fig14.png into --out.",
    )
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument(
        "--rotor",
        choices=(*rotors, "all"),
        default="all",
        help="rotor model of the truth plant (default: all)",
    )
    p.add_argument(
        "--duration",
        type=_positive_float,
        help="shorten every experiment to this many seconds (quick check; claims need 100 s)",
    )
    p.add_argument("--workers", type=_workers, default=2, help="worker processes (default 2)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(handler=_cmd_reproduce)

    p = sub.add_parser(
        "synth",
        help="synthesize and verify the H-infinity gains (LMI of Theorem 1)",
        description="Verify the paper's gains (66)-(67) against Theorem 1, solve the LMI (55) "
        "for the position and yaw loops, check the result independently (Hamiltonian "
        "level-set iteration, frequency sweep, a P for inequality 42) and print a report.",
    )
    p.add_argument("--gamma", type=_positive_float, default=1.0, help="L2 gain bound (default 1)")
    p.add_argument(
        "--objective",
        choices=("peak", "feasibility"),
        default="peak",
        help="how to pick one K of the feasible set (default peak)",
    )
    p.add_argument("--verify", metavar="FILE", help="also verify the gains in this .json/.npz file")
    p.add_argument(
        "--save", metavar="FILE", help="write the synthesized gains to this .json/.npz file"
    )
    p.set_defaults(handler=_cmd_synth)

    p = sub.add_parser(
        "montecarlo",
        help="Monte Carlo campaign over parameters, seeds and disturbances",
        description="Monte Carlo campaign (docs/montecarlo.md): seeded runs in parallel, "
        "resumable and extendable.",
    )
    if command == "montecarlo":
        from heliafc.experiments.campaign.cli import add_montecarlo_arguments

        add_montecarlo_arguments(p)
    p.set_defaults(handler=_cmd_montecarlo)

    p = sub.add_parser(
        "bench",
        help="benchmark the closed loop against python-control and solve_ivp",
        description="Speed benchmarks (heliafc.experiments.bench).",
    )
    if command == "bench":  # imported only when needed: the bench pulls in scipy and control
        from heliafc.experiments.bench import add_arguments

        add_arguments(p)
    p.set_defaults(handler=_cmd_bench)

    p = sub.add_parser(
        "compare",
        help="every controller on every scenario over seeds, with confidence intervals",
        description="Run every controller on every scenario over --seeds seeds and write "
        "compare.json, compare.md, compare.png and manifest.json into --out.",
    )
    if command == "compare":
        from heliafc.experiments.compare.cli import add_compare_arguments

        add_compare_arguments(p)
    p.set_defaults(handler=_cmd_compare)

    from heliafc.cli import animate
    from heliafc.cli.schema import register as register_schema

    register_schema(sub)
    animate.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heliafc``; returns the exit code."""
    try:
        from heliafc import _jit  # noqa: F401  (reads HELIAFC_FAST)
        from heliafc.experiments.scenario import ScenarioError
        from heliafc.params import ParameterError
    except ValueError as exc:  # a bad HELIAFC_FAST (heliafc._jit)
        print(f"heliafc: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE

    args_list = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in args_list if not a.startswith("-")), None)
    parser = build_parser(command)
    try:
        args = parser.parse_args(args_list)
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE
    try:
        if getattr(args, "fast", False):
            from heliafc.cli.fast_mode import enter_fast_mode

            refusal = enter_fast_mode(args_list, in_process=argv is not None)
            if refusal:
                raise UsageError(refusal)
        return int(args.handler(args))
    except (ScenarioError, ParameterError, UsageError) as exc:
        print(f"heliafc {args.command}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"heliafc {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"heliafc {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
