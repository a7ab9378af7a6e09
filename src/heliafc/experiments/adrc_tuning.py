"""The observer-bandwidth trade-off of ``adrc`` on the paper's experiments (docs/baselines.md,
"adrc: linear active disturbance rejection").

Usage::

    python -m heliafc.experiments.adrc_tuning --record docs/baselines.md

rewrites the blocks ``baseline: adrc`` (the design report,
:func:`heliafc.control.controllers.adrc_report.design_report`, which ``python -m
heliafc.experiments.compare.record`` writes too) and ``baseline: adrc tradeoff``
(:func:`tradeoff_report`, which simulates). The tuning file is written by
``python -m heliafc.control.controllers.adrc --write``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from heliafc.control.controllers import adrc_report
from heliafc.control.controllers.adrc_design import design_tuning, tuning_text
from heliafc.control.controllers.adrc_report import RECORD_COMMAND, TRADEOFF_RATIOS
from heliafc.experiments.scenario.load import load_scenario
from heliafc.params import load_helicopter
from heliafc.sim.simulate import simulate
from heliafc.sim.status import Status

__all__ = ["TRADEOFF_BLOCK", "TRADEOFF_RUNS", "main", "record", "tradeoff_report"]

#: Scenarios and truth rotor models of the trade-off table (the paper's noise included).
TRADEOFF_RUNS = (("exp2", "bemt"), ("exp4", "bemt"), ("exp2", "linear"), ("exp4", "linear"))
#: The block the trade-off is written to.
TRADEOFF_BLOCK = "baseline: adrc tradeoff"


def tradeoff_report(ratios: Sequence[float] = TRADEOFF_RATIOS) -> str:
    """The simulated side of the trade-off: per k, E on two of the paper's experiments on
    the truth model (two rotor models), the paper's noise included."""
    heli = load_helicopter("paper")
    lines = [
        "E: the position index of Eq. (72), m, on the truth model, the scenario's set-up "
        "(the paper's accelerometer noise included, which `adrc` does not read), per "
        "observer ratio k.",
        "",
        "| k | " + " | ".join(f"E {s} ({r})" for s, r in TRADEOFF_RUNS) + " |",
        "|" + "---|" * (1 + len(TRADEOFF_RUNS)),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        for k in ratios:
            path = Path(tmp) / f"adrc_{k:g}.toml"
            t = dataclasses.replace(design_tuning(), observer_ratio=float(k))
            path.write_text(tuning_text(t), encoding="utf-8")
            cells = [f"{k:g}"]
            for scenario, rotor in TRADEOFF_RUNS:
                cfg = dataclasses.replace(
                    load_scenario(scenario).sim_config("hinf"),
                    controller="adrc",
                    rotor=rotor,
                    record_every=0,
                    tunings=(("adrc", str(path)),),
                )
                r = simulate(heli, cfg)
                e = r.metrics["E_position_m"]
                cells.append(
                    f"diverged at {r.t_end:.1f} s" if r.status is Status.DIVERGED else f"{e:.4f}"
                )
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def record(doc: Path) -> None:
    """Write the design report and the trade-off into their blocks of ``doc``."""
    from heliafc.support.text import stamp_line, update_block

    adrc_report.record(doc)
    update_block(doc, TRADEOFF_BLOCK, stamp_line(RECORD_COMMAND) + "\n\n" + tradeoff_report())


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``--record DOC.md``."""
    parser = argparse.ArgumentParser(
        prog="python -m heliafc.experiments.adrc_tuning", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--record", metavar="DOC.md", required=True, type=Path)
    args = parser.parse_args(argv)
    record(args.record)
    print(f"recorded the blocks 'baseline: adrc' and '{TRADEOFF_BLOCK}' in {args.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
