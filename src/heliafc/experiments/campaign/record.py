"""The measured numbers of docs/montecarlo.md: campaigns run, timed and written into blocks.

::

    python -m heliafc.experiments.campaign.record docs/montecarlo.md

(``make montecarlo-record``) runs each campaign of :data:`CAMPAIGNS` as
``heliafc montecarlo`` would (usable cores, figures written, no progress bar)
in a temporary directory and rewrites its generated block: the command, the
wall time and the summary table. The 10000-run campaign takes about ten minutes.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from heliafc.experiments.campaign.runner import (
    CampaignSummary,
    as_scenario,
    default_workers,
    run_campaign,
)
from heliafc.experiments.campaign.worker import RunFn
from heliafc.support.text import one_line, stamp_line, update_block

__all__ = ["CAMPAIGNS", "COMMAND", "Recorded", "main", "record", "render"]

COMMAND = "python -m heliafc.experiments.campaign.record docs/montecarlo.md"


@dataclass(frozen=True)
class Recorded:
    """One recorded campaign and the generated block it fills.

    Attributes
    ----------
    block : str
        Name of the generated block in the document.
    scenario : str
        Shipped scenario name.
    runs, seed : int
        Runs and campaign seed.
    vary : tuple of str
        ``--vary`` ranges.
    """

    block: str
    scenario: str
    runs: int
    seed: int
    vary: tuple[str, ...] = ()

    def command(self) -> str:
        """The ``heliafc montecarlo`` command line of this campaign (``--out DIR``)."""
        vary = "".join(f" --vary {v}" for v in self.vary)
        return (
            f"heliafc montecarlo {self.scenario} --runs {self.runs}{vary} --seed {self.seed} "
            "--out DIR --no-progress"
        )


#: The campaigns of docs/montecarlo.md: experiment 1 with mass and roll inertia unknown to
#: the controller, random gusts, and experiment 1 at the scale of a large study.
CAMPAIGNS = (
    Recorded("montecarlo-exp1", "exp1", 1000, 1, ("mass=10%", "Ixx=20%")),
    Recorded("montecarlo-gust", "gust", 100, 7),
    Recorded("montecarlo-10k", "exp1", 10000, 2, ("mass=10%", "Ixx=20%")),
)


def _g(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"


def render(
    spec: Recorded,
    cs: CampaignSummary,
    workers: int,
    duration: float,
    load: tuple[float, float] | None = None,
) -> str:
    """The block of one campaign: stamp line, command, wall time, summary table.

    ``load``: the machine's 1-minute load average before and after the campaign, which
    tells whether other processes shared the cores while it was timed.
    """
    controllers = cs.summary["controllers"]
    loaded = (
        ""
        if load is None
        else f" (1-minute load average {load[0]:.2f} before, {load[1]:.2f} after)"
    )
    lines = [
        stamp_line(COMMAND),
        "",
        f"    {spec.command()}",
        "",
        f"{cs.runs} runs of the {duration:g} s scenario with {len(controllers)} controllers "
        f"({cs.runs * len(controllers)} simulations) on {workers} worker processes: "
        f"**{cs.elapsed:.0f} s** wall{loaded}.",
        "",
        "| controller | ok | heading lost | diverged | failed | E_position mean | median | p95 "
        "| max | E_yaw mean | p95 |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for ctrl, e in controllers.items():
        c, p, y = e["counts"], e["E_position_m"], e["E_yaw_rad"]
        cells = [ctrl, c["ok"], c["heading_lost"], c["diverged"], c["failed"]]
        cells += [_g(p[k]) for k in ("mean", "median", "p95", "max")]
        cells += [_g(y["mean"]), _g(y["p95"])]
        lines.append("| " + " | ".join(str(v) for v in cells) + " |")
    return "\n".join(lines)


def record(
    doc: Path,
    campaigns: Sequence[Recorded] = CAMPAIGNS,
    run_fn: RunFn | None = None,
    workers: int | None = None,
) -> None:
    """Run every campaign of ``campaigns`` and rewrite its block in ``doc``.

    ``run_fn`` and ``workers`` are those of :func:`run_campaign` (tests use a
    fake run function); the defaults measure what ``heliafc montecarlo`` does.
    """
    n_workers = workers or default_workers()
    for spec in campaigns:
        print(f"{spec.command()} ...", file=sys.stderr, flush=True)
        scenario = as_scenario(spec.scenario)
        before = os.getloadavg()[0]
        with tempfile.TemporaryDirectory(prefix="heliafc-montecarlo-") as tmp:
            cs = run_campaign(
                scenario,
                spec.runs,
                Path(tmp) / "campaign",
                vary=spec.vary,
                seed=spec.seed,
                workers=n_workers,
                progress=False,
                run_fn=run_fn,
            )
        load = (before, os.getloadavg()[0])
        block = render(spec, cs, n_workers, float(scenario.duration), load)
        update_block(doc, spec.block, block)
        print(f"  {cs.elapsed:.1f} s -> block {spec.block} of {doc}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m heliafc.experiments.campaign.record DOC``; 0, or 2 on a missing document."""
    parser = argparse.ArgumentParser(
        prog="python -m heliafc.experiments.campaign.record",
        description="Run the campaigns of docs/montecarlo.md and rewrite its generated blocks.",
    )
    parser.add_argument("doc", type=Path, help="the document, docs/montecarlo.md")
    args = parser.parse_args(argv)
    if not args.doc.is_file():
        print(f"{parser.prog}: error: {one_line(str(args.doc))}: no such file", file=sys.stderr)
        return 2
    record(args.doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
