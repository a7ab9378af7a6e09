"""Run every controller on every scenario over N seeds, in parallel, and gather the runs.

Seeds: run ``i`` (``i = 0 .. N-1``) of a scenario uses the scenario's seed
plus ``i`` (:data:`SEED_RULE`), the same for every controller, so the runs of
two controllers are paired by seed. Each run records one row per controller
sample (the metrics of :mod:`heliafc.experiments.compare.metrics` read them)
and sends back only its numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

from heliafc.experiments.compare.metrics import run_metrics
from heliafc.experiments.compare.stats import aggregate
from heliafc.experiments.compare.verdict import verdict
from heliafc.experiments.runs import simulate_controller, summary_entry
from heliafc.experiments.scenario import Scenario, ScenarioError, load_scenario
from heliafc.support.files import clean_json
from heliafc.support.processes import process_pool
from heliafc.support.progress import progress_bar

__all__ = [
    "AFC",
    "INDICES",
    "SEED_RULE",
    "Task",
    "load_scenarios",
    "run_compare",
    "run_task",
    "seeded",
]

#: The controller the verdicts compare every other one with.
AFC = "afc_hinf"
#: The indices verdicts are given on.
INDICES = ("E_position_m", "E_yaw_rad")
#: How the seeds of a comparison are chosen (written into compare.json and compare.md).
SEED_RULE = (
    "run i (i = 0 .. N-1) of a scenario uses seed = the scenario's seed + i for every "
    "controller: the measurement noise and the gusts of that seed"
)


@dataclass(frozen=True)
class Task:
    """One run: a controller on a scenario with the scenario's seed plus ``seed_index``."""

    scenario_index: int
    scenario: Scenario
    controller: str
    seed_index: int

    @property
    def label(self) -> str:
        """``name/controller/seed k`` for the progress bar."""
        return f"{self.scenario.name}/{self.controller}/seed {self.seed_index}"


def load_scenarios(sources: Sequence[str], rotor: str | None, seeds: int) -> list[Scenario]:
    """The scenarios of a comparison, each with ``rotor`` when given.

    Raises ScenarioError (one line) when a scenario is invalid, ``rotor`` is
    refused, or its last seed (``seed + seeds - 1``) is out of range.
    """
    out: list[Scenario] = []
    for source in sources:
        scenario = load_scenario(source)
        if rotor is not None:
            scenario = scenario.replace(rotor=rotor)
        try:
            scenario.replace(seed=scenario.seed + seeds - 1)
        except ScenarioError as exc:
            raise ScenarioError(f"--seeds {seeds}: {exc}") from None
        out.append(scenario)
    return out


def seeded(scenario: Scenario, controller: str, seed_index: int) -> Scenario:
    """The scenario of one run: seed ``scenario.seed + seed_index``, one recorded row per
    controller sample (every step when the controller is continuous)."""
    from heliafc.sim.simulate import steps

    per_sample = steps(scenario.sim_config(controller))[1]
    return scenario.replace(seed=scenario.seed + seed_index, record_every=max(per_sample, 1))


def run_task(task: Task) -> dict[str, Any]:
    """Simulate one run; return its entry: ``seed``, the fields of ``summary.json``
    (:func:`~heliafc.experiments.runs.summary_entry`) and
    :func:`~heliafc.experiments.compare.metrics.run_metrics`."""
    scenario = seeded(task.scenario, task.controller, task.seed_index)
    heli = scenario.load_helicopter()
    trace = simulate_controller(scenario, task.controller, heli)
    period = scenario.dt * scenario.record_every
    extra = run_metrics(trace, (heli.limits.lower, heli.limits.upper), period)
    entry = {"seed": scenario.seed, **summary_entry(trace), **extra}
    return cast(dict[str, Any], clean_json(entry))


def run_compare(
    scenarios: Sequence[Scenario],
    controllers: Sequence[str],
    seeds: int,
    workers: int = 1,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run every controller on every scenario over ``seeds`` seeds.

    Returns one entry per scenario: its set-up, per controller the runs (one
    per seed, in seed order) and their :func:`~heliafc.experiments.compare.stats.aggregate`,
    and, when :data:`AFC` is among the controllers, the verdicts of AFC
    against every other one on :data:`INDICES`. ``workers`` > 1 runs in that
    many processes; the result does not depend on it.
    """
    tasks = [
        Task(i, s, c, k) for i, s in enumerate(scenarios) for c in controllers for k in range(seeds)
    ]
    done: list[dict[str, Any]] = []
    with progress_bar("compare", len(tasks), progress) as advance:
        if workers <= 1:
            for task in tasks:
                done.append(run_task(task))
                advance(task.label)
        else:
            with process_pool(min(workers, len(tasks))) as pool:
                for task, entry in zip(tasks, pool.map(run_task, tasks), strict=True):
                    done.append(entry)
                    advance(task.label)
    runs: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for task, entry in zip(tasks, done, strict=True):
        runs.setdefault((task.scenario_index, task.controller), []).append(entry)
    return [_scenario_entry(s, i, controllers, runs) for i, s in enumerate(scenarios)]


def _scenario_entry(
    scenario: Scenario,
    index: int,
    controllers: Sequence[str],
    runs: dict[tuple[int, str], list[dict[str, Any]]],
) -> dict[str, Any]:
    per = {c: runs[(index, c)] for c in controllers}
    entry: dict[str, Any] = {
        "name": scenario.name,
        "source": scenario.source,
        "rotor": scenario.rotor,
        "plant": scenario.plant,
        "duration": scenario.duration,
        "dt": scenario.dt,
        "control_rate": scenario.control_rate,
        "saturate": scenario.saturate,
        "seeds": [r["seed"] for r in per[controllers[0]]],
        "controllers": {c: {"runs": rs, "aggregate": aggregate(rs)} for c, rs in per.items()},
    }
    if AFC in per:
        entry["verdicts"] = {
            c: {k: verdict(per[AFC], rs, k).to_dict() for k in INDICES}
            for c, rs in per.items()
            if c != AFC
        }
    return entry
