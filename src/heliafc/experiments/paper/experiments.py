"""The paper's experiments (Table 2) and the runs of the reproduction.

For each rotor model of the truth plant the reproduction runs experiments
1-5 with ``hinf`` and ``afc_hinf`` (scenarios ``exp1`` ... ``exp5``) and
experiments 2-5 with the input limits (75) for ``afc_hinf`` (``exp2-sat`` ...).
Each run is a :class:`Job`; :func:`run_all` runs them on local processes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from heliafc.experiments.paper.claims import STEADY_WINDOW, TILT
from heliafc.experiments.paper.stats import steady_stats, tilt_stats
from heliafc.experiments.runs import Trace, simulate_controller
from heliafc.experiments.scenario import Scenario, load_scenario
from heliafc.support.processes import process_pool
from heliafc.support.progress import progress_bar

__all__ = [
    "CONTROLLERS",
    "EXPERIMENTS",
    "PAPER_E",
    "Experiment",
    "Job",
    "job_scenario",
    "jobs_for",
    "run_all",
    "run_job",
]

#: The two controllers the paper compares.
CONTROLLERS = ("hinf", "afc_hinf")
#: Points kept of each trace for the figures (the statistics use every recorded row).
FIGURE_POINTS = 20000


@dataclass(frozen=True)
class Experiment:
    """One row of Table 2 and where it appears in the paper."""

    key: str  # "exp1" ... "exp5"
    title: str
    figures: tuple[str, ...]  # response figure(s)
    inputs_figure: str | None  # figure of the saturated run's inputs


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("exp1", "Experiment 1: model uncertainty only", ("fig05", "fig06"), None),
    Experiment("exp2", "Experiment 2: step forces, Eq. (70)", ("fig07",), "fig11"),
    Experiment("exp3", "Experiment 3: sine forces, Eq. (71)", ("fig08",), "fig12"),
    Experiment("exp4", "Experiment 4: step moments, Eq. (73)", ("fig09",), "fig13"),
    Experiment("exp5", "Experiment 5: sine moments, Eq. (74)", ("fig10",), "fig14"),
)

#: Reference values of Tables 3 and 4 (index E, Eq. 72): (experiment, controller) ->
#: (position m, yaw rad). Only for comparison, never as a result.
PAPER_E: dict[tuple[str, str], tuple[float, float]] = {
    ("exp3", "hinf"): (0.1872, 0.0066),
    ("exp3", "afc_hinf"): (0.0240, 0.0095),
    ("exp5", "hinf"): (0.1957, 1.0444),
    ("exp5", "afc_hinf"): (0.0355, 0.0554),
}


@dataclass(frozen=True)
class Job:
    """One simulation of the reproduction."""

    rotor: str
    scenario: str  # shipped short name, "exp3" or "exp3-sat"
    controller: str
    duration: float | None = None

    @property
    def label(self) -> str:
        """``rotor/scenario/controller``, the key of the recorded values."""
        return f"{self.rotor}/{self.scenario}/{self.controller}"

    @property
    def experiment(self) -> str:
        """The experiment of Table 2 (``"exp3"`` also for ``"exp3-sat"``)."""
        return self.scenario.removesuffix("-sat")

    @property
    def saturated(self) -> bool:
        """Whether the job runs with the input limits (75)."""
        return self.scenario.endswith("-sat")


def jobs_for(rotors: Sequence[str], duration: float | None = None) -> list[Job]:
    """All runs of the reproduction, in a fixed order."""
    out: list[Job] = []
    for rotor in rotors:
        for exp in EXPERIMENTS:
            for ctrl in CONTROLLERS:
                out.append(Job(rotor, exp.key, ctrl, duration))
        for exp in EXPERIMENTS[1:]:
            out.append(Job(rotor, f"{exp.key}-sat", "afc_hinf", duration))
    return out


def job_scenario(job: Job) -> Scenario:
    """The scenario of a job: the shipped scenario with rotor and duration overridden,
    recording every step (the steady and tilt statistics are taken over recorded rows)."""
    changes: dict[str, Any] = {"rotor": job.rotor, "record_every": 1}
    if job.duration is not None:
        changes["duration"] = job.duration
    return load_scenario(job.scenario).replace(**changes)


def run_job(job: Job) -> tuple[Job, Trace, dict[str, float]]:
    """Run one job; return it with a thinned trace (for figures) and its statistics
    (:func:`~heliafc.experiments.paper.stats.steady_stats` over the last
    :data:`~heliafc.experiments.paper.claims.STEADY_WINDOW` s, at most a quarter of the
    run, and :func:`~heliafc.experiments.paper.stats.tilt_stats`)."""
    scenario = job_scenario(job)
    heli = scenario.load_helicopter()
    trace = simulate_controller(scenario, job.controller, heli)
    window = min(STEADY_WINDOW, scenario.duration / 4.0)
    stats = steady_stats(trace, window, (heli.limits.lower, heli.limits.upper))
    stats["window_s"] = window
    stats.update(tilt_stats(trace, TILT.window))
    return job, trace.thinned(FIGURE_POINTS), stats


def run_all(jobs: list[Job], workers: int, progress: bool) -> dict[Job, tuple[Trace, dict]]:
    """Run every job (in ``workers`` processes when more than 1), in the order given."""
    results: dict[Job, tuple[Trace, dict]] = {}
    with progress_bar("reproduce", len(jobs), progress) as advance:
        if workers <= 1:
            for job in jobs:
                j, tr, st = run_job(job)
                results[j] = (tr, st)
                advance(j.label)
        else:
            with process_pool(workers) as pool:
                for j, tr, st in pool.map(run_job, jobs):
                    results[j] = (tr, st)
                    advance(j.label)
    return results
