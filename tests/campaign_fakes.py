"""Cheap, picklable stand-ins for ``heliafc.sim.simulate`` used by the campaign tests.

They live in their own module (not a test file) so that worker processes and
the subprocess drivers of the signal tests can import them by name.
"""

from __future__ import annotations

import enum
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from heliafc.params import load_helicopter

NOMINAL_MASS = load_helicopter("paper").body.m


class Status(enum.Enum):
    OK = "ok"
    DIVERGED = "diverged"


@dataclass
class FakeResult:
    status: Status
    reason: str
    t_end: float
    metrics: dict[str, Any]
    t: np.ndarray | None = None
    position: np.ndarray | None = None


@dataclass
class FakeSim:
    """Deterministic stand-in for ``simulate``: metrics from the seed and the mass.

    ``diverge``: run seeds that diverge; ``crash``: run seeds whose worker dies;
    ``crash_once``: run seeds whose worker dies the first time only (flag files
    in ``flag_dir``); ``interrupt``: run seeds that raise KeyboardInterrupt.
    """

    diverge: frozenset[int] = frozenset()
    crash: frozenset[int] = frozenset()
    crash_once: frozenset[int] = frozenset()
    interrupt: frozenset[int] = frozenset()
    flag_dir: str = ""
    calls: list[int] = field(default_factory=list)

    def __call__(self, helicopter: Any, config: Any) -> FakeResult:
        s = config.seed
        if s in self.crash:
            os._exit(3)
        if s in self.crash_once:
            flag = Path(self.flag_dir) / f"crashed_{s}"
            if not flag.exists():
                flag.touch()
                os._exit(4)
        if s in self.interrupt:
            raise KeyboardInterrupt
        rng = np.random.default_rng(s)
        scale = 2.0 if config.controller == "hinf" else 1.0
        e_pos = scale * float(rng.random()) * helicopter.body.m / NOMINAL_MASS
        t = np.linspace(0.0, config.duration, 11)
        pos = np.outer(np.exp(-t / 10.0), config.initial_position)
        status = Status.DIVERGED if s in self.diverge else Status.OK
        return FakeResult(
            status=status,
            reason="attitude beyond 90 deg" if status is Status.DIVERGED else "",
            t_end=config.duration / 2 if status is Status.DIVERGED else config.duration,
            metrics={
                "E_position_m": e_pos,
                "E_yaw_rad": float(rng.random()) * 0.1,
                "mass_seen": helicopter.body.m,
                "Ixx_seen": helicopter.body.Ixx,
                "inputs_min": {"a1s": -0.1, "theta_M": float(rng.random())},
            },
            t=t if config.record_every else None,
            position=pos if config.record_every else None,
        )


@dataclass
class SlowSim:
    """A run that takes ``seconds`` of wall time, so that a campaign can be killed midway."""

    seconds: float = 0.02

    def __call__(self, helicopter: Any, config: Any) -> Any:
        time.sleep(self.seconds)
        rng = np.random.default_rng(config.seed)
        metrics = {"E_position_m": float(rng.random()), "E_yaw_rad": float(rng.random())}
        return SimpleNamespace(status="ok", reason="", t_end=config.duration, metrics=metrics)


@dataclass
class FakeBatch:
    """Stand-in for ``simulate_batch``: ``FakeSim`` on every run of the batch, so its results
    equal a per-run campaign with ``FakeSim`` (same faults, see there).

    ``fail``: run seeds that make the whole batch raise (and the run alone too);
    ``sizes``: the length of every batch called (in this process).
    """

    sim: FakeSim = field(default_factory=FakeSim)
    fail: frozenset[int] = frozenset()
    sizes: list[int] = field(default_factory=list)

    def __call__(self, helicopters: Any, configs: Any) -> list[FakeResult]:
        self.sizes.append(len(configs))
        bad = sorted(c.seed for c in configs if c.seed in self.fail)
        if bad:
            raise RuntimeError(f"batch kernel failed on seed {bad[0]}")
        return [self.sim(h, c) for h, c in zip(helicopters, configs, strict=True)]


@dataclass
class SlowBatch:
    """``SlowSim`` as a batch: ``seconds`` of wall time per run, the same results."""

    seconds: float = 0.02

    def __call__(self, helicopters: Any, configs: Any) -> list[Any]:
        one = SlowSim(0.0)
        time.sleep(self.seconds * len(configs))
        return [one(h, c) for h, c in zip(helicopters, configs, strict=True)]
