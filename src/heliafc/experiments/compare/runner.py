"""Run every controller on every scenario over N seeds, in parallel, and gather the runs.

Seeds: run ``i`` (``i = 0 .. N-1``) of a scenario uses the scenario's seed
plus ``i`` (:data:`SEED_RULE`), the same for every controller, so the runs of
two controllers are paired by seed. Each run records one row per controller
sample (the metrics of :mod:`heliafc.experiments.compare.metrics` read them)
and sends back only its numbers. The seeds of one controller on one scenario
are simulated in batches of up to :data:`BATCH_SEEDS`
(:func:`heliafc.sim.batch.simulate_batch`, each run's result that of
``simulate``), one batch per task.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

from heliafc.experiments.compare.metrics import run_metrics
from heliafc.experiments.compare.stats import aggregate
from heliafc.experiments.compare.verdict import verdict
from heliafc.experiments.runs import Trace, summary_entry
from heliafc.experiments.scenario import Scenario, ScenarioError, load_scenario
from heliafc.support.files import clean_json
from heliafc.support.processes import process_pool
from heliafc.support.progress import progress_bar

__all__ = [
    "AFC",
    "BATCH_SEEDS",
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
#: Most seeds of one controller on one scenario in one batch: a run records every
#: controller sample, and a batch's results are in memory together.
BATCH_SEEDS = 8
#: How the seeds of a comparison are chosen (written into compare.json and compare.md).
SEED_RULE = (
    "run i (i = 0 .. N-1) of a scenario uses seed = the scenario's seed + i for every "
    "controller: the measurement noise and the gusts of that seed"
)


@dataclass(frozen=True)
class Task:
    """Runs of a controller on a scenario, one per seed index (seed: the scenario's seed
    plus the index), simulated as one batch."""

    scenario_index: int
    scenario: Scenario
    controller: str
    seed_indices: tuple[int, ...]

    def label(self, seed_index: int) -> str:
        """``name/controller/seed k`` for the progress bar."""
        return f"{self.scenario.name}/{self.controller}/seed {seed_index}"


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


def run_task(task: Task) -> list[dict[str, Any]]:
    """Simulate the runs of a task as one batch; return their entries in seed order:
    ``seed``, the fields of ``summary.json``
    (:func:`~heliafc.experiments.runs.summary_entry`) and
    :func:`~heliafc.experiments.compare.metrics.run_metrics`."""
    from heliafc.sim.batch import simulate_batch

    scenarios = [seeded(task.scenario, task.controller, k) for k in task.seed_indices]
    heli = task.scenario.load_helicopter()
    results = simulate_batch(
        [heli] * len(scenarios),
        [s.sim_config(task.controller) for s in scenarios],
        design=task.scenario.load_design(),
    )
    bounds = (heli.limits.lower, heli.limits.upper)
    entries = []
    for scenario, result in zip(scenarios, results, strict=True):
        trace = Trace.from_result(task.controller, result)
        extra = run_metrics(trace, bounds, scenario.dt * scenario.record_every)
        entry = {"seed": scenario.seed, **summary_entry(trace), **extra}
        entries.append(cast(dict[str, Any], clean_json(entry)))
    return entries


def _tasks(
    scenarios: Sequence[Scenario], controllers: Sequence[str], seeds: int, workers: int
) -> list[Task]:
    """The batches of a comparison: per scenario and controller, its seeds in blocks of at
    most :data:`BATCH_SEEDS`, smaller when that leaves a worker idle."""
    pairs = len(scenarios) * len(controllers)
    size = max(1, min(BATCH_SEEDS, seeds, math.ceil(pairs * seeds / (2 * max(1, workers)))))
    return [
        Task(i, s, c, tuple(range(k, min(k + size, seeds))))
        for i, s in enumerate(scenarios)
        for c in controllers
        for k in range(0, seeds, size)
    ]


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
    tasks = _tasks(scenarios, controllers, seeds, workers)
    done: list[list[dict[str, Any]]] = []
    with progress_bar("compare", sum(len(t.seed_indices) for t in tasks), progress) as advance:
        if workers <= 1:
            for task in tasks:
                done.append(run_task(task))
                for k in task.seed_indices:
                    advance(task.label(k))
        else:
            with process_pool(min(workers, len(tasks))) as pool:
                for task, entries in zip(tasks, pool.map(run_task, tasks), strict=True):
                    done.append(entries)
                    for k in task.seed_indices:
                        advance(task.label(k))
    runs: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for task, entries in zip(tasks, done, strict=True):
        runs.setdefault((task.scenario_index, task.controller), []).extend(entries)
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
