"""Regenerate the measured blocks of docs/baselines.md (``make record``).

Usage::

    python -m heliafc.experiments.compare.record docs/baselines.md [--out DIR]
        [--workers N] [--reports-only]

Blocks (:func:`heliafc.support.text.update_block`, the stamp line first):

``compare: bandwidths``
    The bandwidths of the fairness rule
    (:func:`heliafc.control.controllers.tuning.paper_bandwidths`).
``compare: definitions``
    What each metric of ``heliafc compare`` means
    (:data:`heliafc.experiments.compare.metrics.DEFINITIONS`) and the seed rule.
``baseline: <name>``
    The ``design_report()`` of each baseline's module that has one, in the
    baseline's own section ``## <name>``.
``compare: paper experiments``
    The paper's experiments 1-5 (shipped scenarios ``exp1`` ... ``exp5``) on
    each rotor model with every registered controller but ``trim``, one run
    each with the scenario's seed, and the verdicts of
    :mod:`heliafc.experiments.compare.verdict` (see :mod:`.paper_tables`).

``--reports-only`` rewrites the first three (no simulation); ``--out DIR``
also writes the comparison's own files (compare.json, .md, .png) there.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from heliafc.experiments.compare.paper_tables import PAPER_CONTROLLERS, render
from heliafc.experiments.compare.report import compare_document, write_compare
from heliafc.experiments.compare.runner import run_compare
from heliafc.experiments.paper.experiments import EXPERIMENTS
from heliafc.experiments.scenario import Scenario, load_scenario
from heliafc.support.files import write_text
from heliafc.support.text import block_markers, stamp_line, update_block

__all__ = [
    "BANDWIDTH_BLOCK",
    "BLOCK",
    "COMMAND",
    "DEFINITIONS_BLOCK",
    "ROTORS",
    "bandwidths_block",
    "baselines",
    "definitions_block",
    "design_reports",
    "paper_scenarios",
    "report_block",
    "update_reports",
    "write_report_block",
]

#: The command ``make record`` runs (named in the stamp lines).
COMMAND = "python -m heliafc.experiments.compare.record docs/baselines.md"
#: Block of the comparison on the paper's experiments.
BLOCK = "compare: paper experiments"
#: Block of the fairness rule's bandwidths.
BANDWIDTH_BLOCK = "compare: bandwidths"
#: Block of the metric definitions and the seed rule.
DEFINITIONS_BLOCK = "compare: definitions"
#: Rotor models of the truth plant the comparison runs on.
ROTORS = ("bemt", "printed", "linear")


def baselines() -> list[str]:
    """The registered controllers that are baselines: all but the paper's two and ``trim``."""
    from heliafc.control.controllers import CONTROLLERS

    return [c for c in CONTROLLERS if c not in (*PAPER_CONTROLLERS, "trim")]


def design_reports() -> dict[str, Callable[[], str]]:
    """``design_report`` of each baseline that has one, in its module
    ``heliafc.control.controllers.<name>`` or else in ``<name>_report`` there."""
    out: dict[str, Callable[[], str]] = {}
    for name in baselines():
        for module_name in (name, f"{name}_report"):
            try:
                module = importlib.import_module(f"heliafc.control.controllers.{module_name}")
            except ModuleNotFoundError:
                continue
            report = getattr(module, "design_report", None)
            if callable(report):
                out[name] = report
                break
    return out


def report_block(name: str, report: str, command: str = COMMAND) -> str:
    """The content of the block ``baseline: <name>``: stamp line, then the report."""
    return f"{stamp_line(command)}\n\n{report.strip()}"


def bandwidths_block(command: str = COMMAND) -> str:
    """The content of the block :data:`BANDWIDTH_BLOCK`."""
    from heliafc.control.controllers.tuning import paper_bandwidths

    position, yaw = paper_bandwidths()
    return "\n".join(
        [
            stamp_line(command),
            "",
            "| channel | gains | bandwidth, rad/s |",
            "|---|---|---|",
            f"| position | K1, Eq. (66) | {position:.4g} |",
            f"| yaw | K2, Eq. (67) | {yaw:.4g} |",
        ]
    )


def definitions_block(command: str = COMMAND) -> str:
    """The content of the block :data:`DEFINITIONS_BLOCK`."""
    from heliafc.experiments.compare.metrics import DEFINITIONS
    from heliafc.experiments.compare.runner import SEED_RULE

    lines = [stamp_line(command), "", f"Seeds: {SEED_RULE}.", ""]
    return "\n".join(lines + [f"- `{k}`: {v}" for k, v in DEFINITIONS.items()])


def write_report_block(doc: Path, name: str, content: str) -> bool:
    """Write the block ``baseline: <name>`` of ``doc``: in place when its markers exist,
    else at the end of the section ``## <name>``; False (nothing written) when the
    document has neither."""
    block = f"baseline: {name}"
    text = doc.read_text(encoding="utf-8")
    begin, end = block_markers(block)
    if begin in text and end in text:
        update_block(doc, block, content)
        return True
    heading = re.search(rf"^## `?{re.escape(name)}`?(?![\w]).*$", text, flags=re.MULTILINE)
    if heading is None:
        return False
    following = re.search(r"^## ", text[heading.end() :], flags=re.MULTILINE)
    cut = heading.end() + following.start() if following else len(text)
    head, tail = text[:cut].rstrip("\n"), text[cut:]
    write_text(doc, f"{head}\n\n{begin}\n{content}\n{end}\n" + (f"\n{tail}" if tail else ""))
    return True


def update_reports(doc: Path, command: str = COMMAND) -> list[str]:
    """Rewrite the bandwidths, definitions and design-report blocks of ``doc``; return the
    baselines whose report found no place (no markers, no section ``## <name>``)."""
    update_block(doc, BANDWIDTH_BLOCK, bandwidths_block(command))
    update_block(doc, DEFINITIONS_BLOCK, definitions_block(command))
    return [
        name
        for name, report in design_reports().items()
        if not write_report_block(doc, name, report_block(name, report(), command))
    ]


def paper_scenarios(rotors: Sequence[str] = ROTORS) -> list[tuple[str, str, Scenario]]:
    """(rotor, experiment key, scenario) of every run of the comparison, rotor by rotor."""
    return [
        (rotor, exp.key, load_scenario(exp.key).replace(rotor=rotor))
        for rotor in rotors
        for exp in EXPERIMENTS
    ]


def main(argv: Sequence[str] | None = None) -> int:
    """The command of the module docstring; 0 on success."""
    parser = argparse.ArgumentParser(prog="python -m heliafc.experiments.compare.record")
    parser.add_argument("doc", type=Path, help="docs/baselines.md")
    parser.add_argument("--out", type=Path, help="also write the comparison's files here")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--reports-only", action="store_true", help="no simulation")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    command = COMMAND if args.doc == Path("docs/baselines.md") else f"{parser.prog} {args.doc}"
    if args.reports_only:
        command += " --reports-only"
    for name in update_reports(args.doc, command):
        print(
            f"{parser.prog}: {args.doc} has no section '## {name}' nor block "
            f"'baseline: {name}'; its design report is not written",
            file=sys.stderr,
        )
    if args.reports_only:
        return 0
    from heliafc.experiments.compare.cli import default_controllers

    runs = paper_scenarios()
    scenarios = [s for _, _, s in runs]
    controllers = default_controllers()
    entries = run_compare(scenarios, controllers, 1, args.workers, not args.no_progress)
    keyed = [(rotor, key, e) for (rotor, key, _), e in zip(runs, entries, strict=True)]
    update_block(args.doc, BLOCK, render(keyed, scenarios, controllers, command))
    if args.out is not None:
        doc = compare_document(entries, controllers, 1, command)
        write_compare(doc, scenarios, args.out)
    print(f"wrote the blocks of {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
