"""The tuning file of ``indi`` and its filter-cutoff trade-off (docs/baselines.md, "indi:
incremental nonlinear dynamic inversion").

Usage::

    python -m heliafc.experiments.indi_tuning --write
    python -m heliafc.experiments.indi_tuning --record docs/baselines.md

``--write`` rewrites the shipped tuning file from the design
(:func:`heliafc.control.controllers.indi_design.design_tuning`); ``--record``
rewrites the block ``baseline: indi cutoff`` (:func:`cutoff_tradeoff`). The
design report, block ``baseline: indi``, is written with the other baselines'
by ``python -m heliafc.experiments.compare.record docs/baselines.md``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from heliafc.control.controllers.indi_design import design_tuning, tuning_text, write_tuning
from heliafc.control.controllers.tuning import shipped_tuning_path
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.params import load_helicopter
from heliafc.sim.config import SimConfig
from heliafc.sim.simulate import simulate

__all__ = [
    "COMMAND",
    "CUTOFFS",
    "CUTOFF_BLOCK",
    "cutoff_tradeoff",
    "main",
    "record",
    "tradeoff_config",
]

#: Cutoffs of the trade-off table, rad/s.
CUTOFFS = (5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0)
#: The block of docs/baselines.md the trade-off is written to.
CUTOFF_BLOCK = "baseline: indi cutoff"
#: The command that writes it.
COMMAND = "python -m heliafc.experiments.indi_tuning --record docs/baselines.md"


def tradeoff_config(disturbed: bool, duration: float = 20.0) -> SimConfig:
    """The trade-off run on the design model: hover at the set-point with the paper's
    accelerometer noise (variance 0.0231 per axis per sample, 1 kHz), and, when
    ``disturbed``, a force step of 20 N per axis at 2 s and a moment step of 2 N m per
    axis at 10 s (the kinds of Eq. 70 and 73, not the test scenarios' values)."""
    dist = (
        (
            DisturbanceSpec("force_step", 2.0, (20.0, 20.0, 20.0)),
            DisturbanceSpec("moment_step", 10.0, (2.0, 2.0, 2.0)),
        )
        if disturbed
        else ()
    )
    return SimConfig(
        controller="indi",
        plant="design",
        duration=duration,
        initial_position=(0.0, 0.0, 0.0),
        initial_yaw=0.0,
        disturbances=dist,
        accel_noise_variance=0.0231,
        record_every=10,
    )


def cutoff_tradeoff(cutoffs: Sequence[float] = CUTOFFS, duration: float = 20.0) -> str:
    """Markdown table: for each filter cutoff, the index E (72) and the input jitter under
    the paper's noise alone, and E with the disturbances of :func:`tradeoff_config`."""
    heli = load_helicopter("paper")
    lines = [
        "| cutoff, rad/s | noise only: E position, mm | E yaw, mrad | input std a1s, b1s, theta_M, theta_T, mrad | with steps: E position, mm | E yaw, mrad |",
        "|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for c in cutoffs:
            path = Path(tmp) / f"indi-{c:g}.toml"
            path.write_text(tuning_text(replace(design_tuning(), filter_cutoff=float(c))))
            row = [f"{c:g}"]
            for disturbed in (False, True):
                cfg = replace(tradeoff_config(disturbed, duration), tunings=(("indi", str(path)),))
                r = simulate(heli, cfg)
                if r.status.value != "ok":  # no index for a run that did not hold
                    row += [r.status.value] * (3 if not disturbed else 2)
                    continue
                row += [
                    f"{1e3 * r.metrics['E_position_m']:.3f}",
                    f"{1e3 * r.metrics['E_yaw_rad']:.3f}",
                ]
                if not disturbed:
                    std = 1e3 * np.std(r.inputs, axis=0)
                    row.append(", ".join(f"{s:.3f}" for s in std))
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def record(doc: str | Path, command: str = COMMAND) -> None:
    """Rewrite the block :data:`CUTOFF_BLOCK` of ``doc``."""
    from heliafc.support.provenance import git_revision, package_version
    from heliafc.support.text import stamp_line, update_block

    detail = f"heliafc {package_version()}, git {git_revision() or 'unknown'}"
    update_block(doc, CUTOFF_BLOCK, f"{stamp_line(command, detail)}\n\n{cutoff_tradeoff()}")


def main(argv: Sequence[str] | None = None) -> int:
    """The command of the module docstring; 0 on success."""
    parser = argparse.ArgumentParser(prog="python -m heliafc.experiments.indi_tuning")
    parser.add_argument("--write", action="store_true", help="rewrite the shipped tuning file")
    parser.add_argument("--record", metavar="DOC", help="rewrite the trade-off block of DOC")
    args = parser.parse_args(argv)
    if args.write:
        path = shipped_tuning_path("indi")
        write_tuning(path)
        print(f"wrote {path}")
    if args.record:
        doc = Path(args.record)
        command = COMMAND if doc == Path("docs/baselines.md") else f"{parser.prog} --record {doc}"
        record(doc, command)
        print(f"updated {doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
