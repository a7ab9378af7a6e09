"""Tunings of the baselines: the fairness rule, and tunings as data files.

Fairness rule (docs/baselines.md, "Tuning rule"): every baseline is tuned on
the design model to the same nominal closed-loop bandwidth as the paper's
H-infinity gains, never on a test scenario. The bandwidth of a channel is
the natural frequency of the slowest closed-loop pole of the paper's gains on
the feedback-linearized chain, |lambda|_min of A + B K (Eq. 56 with v~ = 0):
position with K1 (66), yaw with K2 (67). :func:`paper_bandwidths` computes
them from the gains; nothing is typed in.

A tuning is a TOML file of numbers (``data/tunings/<controller>.toml`` ships
the default of each baseline, written by the baseline's design function); a
run may name its own file per controller (``SimConfig.tunings``).
"""

from __future__ import annotations

import argparse
import math
import tomllib
from collections.abc import Callable, Sequence
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from heliafc.sim.config import SimConfig

__all__ = ["load_tuning", "paper_bandwidths", "shipped_tuning_path", "tuning_cli", "tuning_path"]


@lru_cache(maxsize=1)
def paper_bandwidths() -> tuple[float, float]:
    """(position, yaw) bandwidth, rad/s: slowest closed-loop pole magnitude of the paper's
    gains K1, K2 on the feedback-linearized channels (Eq. 56, 66, 67)."""
    from heliafc.control import gains, hinf

    out = []
    for channel, K in (
        (hinf.position_channel(), gains.PAPER_K1),
        (hinf.yaw_channel(), gains.PAPER_K2),
    ):
        poles = np.linalg.eigvals(hinf.closed_loop(channel, K))
        out.append(float(np.min(np.abs(poles))))
    return out[0], out[1]


def shipped_tuning_path(controller: str) -> Path:
    """The shipped default tuning file of ``controller``."""
    return Path(str(resources.files("heliafc") / "data" / "tunings" / f"{controller}.toml"))


def tuning_path(config: SimConfig, controller: str) -> Path:
    """The tuning file a run uses for ``controller``: its own (``config.tunings``) or the
    shipped default."""
    for name, path in config.tunings:
        if name == controller:
            return Path(path)
    return shipped_tuning_path(controller)


def load_tuning(config: SimConfig, controller: str, required: tuple[str, ...]) -> dict[str, Any]:
    """The tuning of ``controller`` for this run: a dict of the TOML file's values.

    Raises ValueError naming the file and the field when one of ``required``
    is missing or a number is not finite.
    """
    path = tuning_path(config, controller)
    return _read(str(path), path.stat().st_mtime_ns if path.exists() else 0, required)


@lru_cache(maxsize=32)
def _read(path: str, mtime: int, required: tuple[str, ...]) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the tuning file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    for key in required:
        if key not in data:
            raise ValueError(f"{path}: field '{key}' is required")
    for key, value in data.items():
        values = value if isinstance(value, list) else [value]
        for v in values:
            if (
                isinstance(v, bool)
                or not isinstance(v, int | float | str)
                or (isinstance(v, float) and not math.isfinite(v))
            ):
                raise ValueError(f"{path}: field '{key}' must hold finite numbers, got {v!r}")
    return data


def tuning_cli(
    controller: str,
    prog: str,
    write: Callable[[Path], object],
    report: Callable[[], str],
    argv: Sequence[str] | None = None,
    record: Callable[[Path], object] | None = None,
) -> int:
    """The command line of a baseline's design: ``--write [PATH]`` runs the design and writes
    the tuning file (default: the shipped one), ``--report`` prints the design report (also
    printed when no option is given), ``--record DOC.md`` (when ``record`` is given) writes
    it into the doc's block ``baseline: <controller>``."""
    parser = argparse.ArgumentParser(
        prog=prog, description=f"{controller} baseline: tuning file and design report"
    )
    parser.add_argument(
        "--write",
        nargs="?",
        const="",
        metavar="PATH",
        help="run the design and write the tuning file (default: the shipped one)",
    )
    parser.add_argument("--report", action="store_true", help="print the design report")
    if record is not None:
        parser.add_argument(
            "--record",
            metavar="DOC.md",
            help=f"write the report into the block 'baseline: {controller}'",
        )
    args = parser.parse_args(argv)
    if args.write is not None:
        path = Path(args.write) if args.write else shipped_tuning_path(controller)
        write(path)
        print(f"wrote {path}")
    if record is not None and args.record:
        record(Path(args.record))
        print(f"recorded the block 'baseline: {controller}' in {args.record}")
    if args.report or (args.write is None and not getattr(args, "record", None)):
        print(report())
    return 0
