"""The paper's Figures 5-14 from the runs of a reproduction, one set per rotor model.

Figures 5-10 are the responses of experiments 1-5 with both controllers
(Fig. 6 magnifies Fig. 5 after 10 s); Figures 11-14 the inputs of the
AFC-enhanced controller with the limits (75) in experiments 2-5. Drawing
choices (unwrapped heading, input ranges) are those of
:mod:`heliafc.experiments.plots`.
"""

from __future__ import annotations

from pathlib import Path

from heliafc.experiments.paper.experiments import EXPERIMENTS, Job
from heliafc.experiments.runs import Trace

__all__ = ["figure_names", "write_figures"]

#: Fig. 6 shows Fig. 5's panels over the data after this time, s.
MAGNIFY_AFTER = 10.0


def figure_names() -> list[str]:
    """File stems of every figure, ``fig05`` ... ``fig14``."""
    names: list[str] = []
    for exp in EXPERIMENTS:
        names += list(exp.figures)
    names += [e.inputs_figure for e in EXPERIMENTS if e.inputs_figure]
    return sorted(names)


def write_figures(results: dict[Job, tuple[Trace, dict]], rotor: str, out: Path) -> None:
    """Write ``fig05.png`` ... ``fig14.png`` of one rotor model's runs into ``out``."""
    from heliafc.experiments.plots import inputs_figure, response_figure
    from heliafc.params import load_helicopter

    limits = load_helicopter("paper").limits

    def trace(scenario: str, ctrl: str) -> Trace | None:
        for job, (tr, _) in results.items():
            if job.rotor == rotor and job.scenario == scenario and job.controller == ctrl:
                return tr
        return None

    for exp in EXPERIMENTS:
        traces = [t for t in (trace(exp.key, "hinf"), trace(exp.key, "afc_hinf")) if t]
        for k, name in enumerate(exp.figures):
            magnified = k == 1
            title = f"Fig. {int(name[3:])} ({rotor} rotor): {exp.title}"
            if magnified:
                title += f", magnified (t >= {MAGNIFY_AFTER:g} s)"
            response_figure(
                traces,
                out / f"{name}.png",
                title=title,
                magnify_after=MAGNIFY_AFTER if magnified else None,
            )
        if exp.inputs_figure:
            sat = trace(f"{exp.key}-sat", "afc_hinf")
            inputs_figure(
                [sat] if sat else [],
                out / f"{exp.inputs_figure}.png",
                limits=limits,
                title=f"Fig. {int(exp.inputs_figure[3:])} ({rotor} rotor): AFC-enhanced H-inf "
                f"inputs with the limits (75), {exp.title.split(': ')[1]}",
            )
