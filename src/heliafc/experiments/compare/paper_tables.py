"""The comparison on the paper's experiments as Markdown: the block of docs/baselines.md.

:func:`render` takes the scenario entries of
:func:`heliafc.experiments.compare.runner.run_compare` keyed by rotor and
experiment, and writes: the set-up as run, the verdict rule, a summary of
AFC against each baseline (counts of each verdict over every experiment and
rotor, the range of the factor where AFC is better and every case where it
is not), then per rotor model the index E of every controller and the
verdicts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from heliafc.experiments.compare.runner import AFC, INDICES
from heliafc.experiments.compare.verdict import OUTCOMES, RULE, verdict_text
from heliafc.experiments.paper.experiments import CONTROLLERS as PAPER_CONTROLLERS
from heliafc.experiments.paper.experiments import EXPERIMENTS
from heliafc.experiments.paper.report import setup_of, setup_text
from heliafc.experiments.scenario import Scenario
from heliafc.support.provenance import git_revision, package_version
from heliafc.support.text import stamp_line

__all__ = ["PAPER_CONTROLLERS", "render"]

Keyed = Sequence[tuple[str, str, dict[str, Any]]]  # (rotor, experiment key, entry)
_INDEX_NAME = {"E_position_m": "E position", "E_yaw_rad": "E yaw"}
_TITLES = {e.key: e.title for e in EXPERIMENTS}


def _e_cell(run: dict[str, Any]) -> str:
    if run["status"] == "diverged":
        return f"diverged at {run['time']:.1f} s"
    text = f"{run['E_position_m']:.4f} / {run['E_yaw_rad']:.4f}"
    return text + (" (heading lost)" if run["status"] == "heading_lost" else "")


def _summary(keyed: Keyed, baselines: Sequence[str]) -> list[str]:
    out = [
        "### AFC against each baseline",
        "",
        f"Over the {len(keyed)} cases (experiment x rotor model): how often each verdict, "
        "the range of the factor (baseline E / AFC E) where AFC is better, and every case "
        "where it is not.",
        "",
        "| baseline | index | " + " | ".join(OUTCOMES) + " | factor where better "
        "| ties | AFC worse, or n/a |",
        "|---|---|" + "---|" * len(OUTCOMES) + "---|---|---|",
    ]
    for base in baselines:
        for index in INDICES:
            cases = [(r, k, e["verdicts"][base][index]) for r, k, e in keyed]
            counts = [sum(v["outcome"] == o for _, _, v in cases) for o in OUTCOMES]
            factors = [
                float(v["factor"])
                for _, _, v in cases
                if v["outcome"] == "better" and isinstance(v["factor"], float)
            ]
            spread = f"x{min(factors):.3g} to x{max(factors):.3g}" if factors else "-"
            ties, losses = (
                "; ".join(f"{k} {r}: {verdict_text(v)}" for r, k, v in cases if v["outcome"] in o)
                or "none"
                for o in (("tie",), ("worse", "n/a"))
            )
            out.append(
                f"| `{base}` | {_INDEX_NAME[index]} | "
                + " | ".join(str(c) for c in counts)
                + f" | {spread} | {ties} | {losses} |"
            )
    return out


def _rotor_tables(
    rotor: str, keyed: Keyed, controllers: Sequence[str], baselines: Sequence[str]
) -> list[str]:
    rows = [(k, e) for r, k, e in keyed if r == rotor]
    out = [
        f"### Rotor model `{rotor}`",
        "",
        "Index E, position m / yaw rad (Eq. 72):",
        "",
        "| experiment | " + " | ".join(f"`{c}`" for c in controllers) + " |",
        "|---|" + "---|" * len(controllers),
    ]
    for key, entry in rows:
        cells = [_e_cell(entry["controllers"][c]["runs"][0]) for c in controllers]
        out.append(f"| {_TITLES.get(key, key)} | " + " | ".join(cells) + " |")
    out += [
        "",
        "AFC against each baseline (E position; E yaw):",
        "",
        "| experiment | " + " | ".join(f"`{b}`" for b in baselines) + " |",
        "|---|" + "---|" * len(baselines),
    ]
    for key, entry in rows:
        cells = [
            "; ".join(verdict_text(entry["verdicts"][b][i]) for i in INDICES) for b in baselines
        ]
        out.append(f"| {_TITLES.get(key, key)} | " + " | ".join(cells) + " |")
    return [*out, ""]


def render(
    keyed: Keyed, scenarios: Sequence[Scenario], controllers: Sequence[str], command: str
) -> str:
    """The block: stamp line, set-up, rule, summary, per rotor the E values and verdicts.

    ``controllers`` must include :data:`~heliafc.experiments.compare.runner.AFC`;
    every other one is a baseline of the verdicts.
    """
    if AFC not in controllers:
        raise ValueError(f"the comparison needs {AFC!r} among the controllers")
    baselines = [c for c in controllers if c != AFC]
    shown = [AFC, *baselines]
    rotors = list(dict.fromkeys(r for r, _, _ in keyed))
    limits = sorted({s.saturate for s in scenarios})
    lines = [
        stamp_line(command, f"heliafc {package_version()}, git {git_revision()}"),
        "",
        f"Experiments {', '.join(dict.fromkeys(k for _, k, _ in keyed))} (the shipped "
        f"scenarios), on the rotor models {', '.join(f'`{r}`' for r in rotors)}, with "
        f"{', '.join(f'`{c}`' for c in shown)} (every registered controller but `trim`), one "
        "run each with the scenario's seed, the paper's single deterministic run (no "
        f"interval). Set-up as run: {setup_text(setup_of(scenarios))}; input limits (75) "
        f"{' or '.join('on' if x else 'off' for x in limits)}.",
        "",
        f"Rule: {RULE}",
        "",
        *_summary(keyed, baselines),
        "",
    ]
    for rotor in rotors:
        lines += _rotor_tables(rotor, keyed, shown, baselines)
    return "\n".join(lines).rstrip("\n")
