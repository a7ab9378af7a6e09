"""The measured numbers of docs/montecarlo.md: campaigns run, timed and written into blocks.

::

    python -m heliafc.experiments.campaign.record docs/montecarlo.md

(``make montecarlo-record``) runs each campaign of :data:`CAMPAIGNS` as
``heliafc montecarlo`` would (usable cores, figures written, no progress bar)
in a temporary directory and rewrites its generated block: the command, the
wall time and the summary table. A campaign of the fast mode runs as the command
``heliafc montecarlo ... --fast`` in a new process (after an untimed warm-up that
fills its compilation cache, as the default mode's is filled by the campaigns before
it), and its block adds the differences, run by run, from the default-mode campaign
of the same draws. The 10000-run campaigns take about seven minutes each.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from heliafc.experiments.bench.record import CAMPAIGN_LIMIT_S, verdict
from heliafc.experiments.campaign.runner import (
    CampaignSummary,
    as_scenario,
    default_workers,
    run_campaign,
)
from heliafc.experiments.campaign.store import load_records
from heliafc.experiments.campaign.worker import RunFn
from heliafc.support.text import one_line, stamp_line, update_block

__all__ = ["CAMPAIGNS", "COMMAND", "Recorded", "main", "mode_differences", "record", "render"]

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
    against : str or None
        For a campaign of the fast mode (``--fast``): the block of the default-mode
        campaign of the same draws, recorded before it, that it is compared with.
    target_s : float or None
        A wall-time target of the campaign on 2 cores, s; the block gives its verdict.
    """

    block: str
    scenario: str
    runs: int
    seed: int
    vary: tuple[str, ...] = ()
    against: str | None = None
    target_s: float | None = None

    @property
    def fast(self) -> bool:
        """Whether the campaign runs in the fast mode."""
        return self.against is not None

    def command(self) -> str:
        """The ``heliafc montecarlo`` command line of this campaign (``--out DIR``)."""
        vary = "".join(f" --vary {v}" for v in self.vary)
        return (
            f"heliafc montecarlo {self.scenario} --runs {self.runs}{vary} --seed {self.seed} "
            f"--out DIR --no-progress{' --fast' if self.fast else ''}"
        )


#: The parameter ranges of the experiment-1 campaigns: mass and roll inertia.
VARY_EXP1 = ("mass=10%", "Ixx=20%")
#: The campaigns of docs/montecarlo.md: experiment 1 with mass and roll inertia unknown to
#: the controller, random gusts, and experiment 1 at the scale of a large study.
CAMPAIGNS = (
    Recorded("montecarlo-exp1", "exp1", 1000, 1, VARY_EXP1),
    Recorded("montecarlo-gust", "gust", 100, 7),
    Recorded("montecarlo-10k", "exp1", 10000, 2, VARY_EXP1, target_s=CAMPAIGN_LIMIT_S),
    Recorded(
        "montecarlo-10k-fast", "exp1", 10000, 2, VARY_EXP1, "montecarlo-10k", CAMPAIGN_LIMIT_S
    ),
)


def _g(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"


def mode_differences(default_dir: Path, fast_dir: Path, runs: int) -> dict[str, float]:
    """How the runs of a fast-mode campaign differ from the default-mode campaign of the same
    draws, over every run and controller of both: ``entries`` compared, ``status_differ``
    (entries whose status differs), ``identical`` (share of the finite metric values that
    are bit for bit equal) and ``max_rel_<metric>`` (the largest |fast - default| /
    |default| of ``E_position_m``, ``E_yaw_rad`` and ``any`` metric)."""
    a, b = load_records(default_dir, runs), load_records(fast_dir, runs)
    out = {"entries": 0.0, "status_differ": 0.0, "identical": 0.0}
    worst = {"E_position_m": 0.0, "E_yaw_rad": 0.0, "any": 0.0}
    values = 0
    for run_id in sorted(set(a) & set(b)):
        for ctrl, ea in a[run_id]["controllers"].items():
            eb = b[run_id]["controllers"][ctrl]
            out["entries"] += 1
            out["status_differ"] += ea["status"] != eb["status"]
            for name, va in ea.get("metrics", {}).items():
                vb = eb.get("metrics", {}).get(name)
                if not isinstance(va, float) or not isinstance(vb, float) or not math.isfinite(va):
                    continue
                values += 1
                out["identical"] += va == vb
                rel = abs(vb - va) / abs(va) if va != 0.0 else abs(vb)
                worst["any"] = max(worst["any"], rel)
                if name in worst:
                    worst[name] = max(worst[name], rel)
    out["identical"] /= max(values, 1)
    return {**out, **{f"max_rel_{k}": v for k, v in worst.items()}}


def _differences_text(spec: Recorded, d: dict[str, float]) -> str:
    return (
        f"Against the default mode's campaign of the same draws (block `{spec.against}`), run "
        f"by run over {d['entries']:.0f} simulations: {d['status_differ']:.0f} statuses differ; "
        f"largest relative difference of E_position {d['max_rel_E_position_m']:.2g}, of E_yaw "
        f"{d['max_rel_E_yaw_rad']:.2g}, of any metric {d['max_rel_any']:.2g}; "
        f"{100 * d['identical']:.1f} % of the metric values are bit for bit the same."
    )


def render(
    spec: Recorded,
    cs: CampaignSummary,
    workers: int,
    duration: float,
    load: tuple[float, float] | None = None,
    differences: dict[str, float] | None = None,
) -> str:
    """The block of one campaign: stamp line, command, wall time, summary table.

    ``load``: the machine's 1-minute load average before and after the campaign, which
    tells whether other processes shared the cores while it was timed; ``differences``:
    :func:`mode_differences` of a fast-mode campaign.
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
    if differences is not None:
        lines += ["", _differences_text(spec, differences)]
    if spec.target_s is not None:
        met = verdict([cs.elapsed], spec.target_s, True) if workers == 2 else "not measured"
        lines += [
            "",
            f"Target, this campaign on 2 cores in at most {spec.target_s:g} s (docs/benchmarks.md, "
            f"targets): **{met}** (rule: `heliafc.experiments.bench.record.verdict` on the wall "
            "time above; *not measured* on another number of workers).",
        ]
    return "\n".join(lines)


def _run_fast(spec: Recorded, out: Path, workers: int) -> CampaignSummary:
    """``spec``'s campaign as the command ``heliafc montecarlo ... --fast`` (a new process),
    timed from its start to its exit, after an untimed warm-up of 16 runs."""

    def command(runs: int, where: Path) -> list[str]:
        args = [sys.executable, "-m", "heliafc.cli", "montecarlo", spec.scenario]
        args += ["--runs", str(runs), "--seed", str(spec.seed), "--out", str(where)]
        args += [f"--vary={v}" for v in spec.vary]
        return [*args, "--workers", str(workers), "--no-progress", "--fast"]

    subprocess.run(command(16, out.with_name(out.name + "-warm-up")), check=True)
    t0 = time.perf_counter()
    subprocess.run(command(spec.runs, out), check=True, stdout=subprocess.DEVNULL)
    elapsed = time.perf_counter() - t0
    summary = json.loads((out / "summary.json").read_text())
    return CampaignSummary(out, spec.runs, spec.runs, elapsed, summary, {})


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
    with tempfile.TemporaryDirectory(prefix="heliafc-montecarlo-") as tmp:
        for spec in campaigns:
            print(f"{spec.command()} ...", file=sys.stderr, flush=True)
            scenario = as_scenario(spec.scenario)
            out = Path(tmp) / spec.block
            before = os.getloadavg()[0]
            if spec.fast:
                if run_fn is not None:
                    raise ValueError(f"{spec.block}: a fast-mode campaign runs the real kernel")
                cs = _run_fast(spec, out, n_workers)
                differences = mode_differences(Path(tmp) / str(spec.against), out, spec.runs)
            else:
                cs = run_campaign(
                    scenario,
                    spec.runs,
                    out,
                    vary=spec.vary,
                    seed=spec.seed,
                    workers=n_workers,
                    progress=False,
                    run_fn=run_fn,
                )
                differences = None
            load = (before, os.getloadavg()[0])
            block = render(spec, cs, n_workers, float(scenario.duration), load, differences)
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
