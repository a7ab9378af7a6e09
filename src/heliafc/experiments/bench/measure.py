"""What every measurement stage shares: the plan, the context, timing and error helpers."""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.model.layout import N_STATE
from heliafc.params import Helicopter
from heliafc.sim.config import SimConfig
from heliafc.sim.simulate import simulate

__all__ = [
    "PROBE_ENV",
    "Context",
    "Plan",
    "heliafc_final",
    "load_average",
    "machine_info",
    "make_plan",
    "run_probe",
    "state_error",
    "stats",
    "timed",
]

#: Set to "1" in a probe subprocess to run the kernel and the blocks as plain Python.
PROBE_ENV = "NUMBA_DISABLE_JIT"


@dataclasses.dataclass(frozen=True)
class Plan:
    """Horizons (simulated s), repeats and sizes of one benchmark run."""

    headline_s: float
    repeat: int
    batch_runs: int
    batch_s: float
    workers: int
    acc_horizon: float
    pc_horizon: float
    plain_s: float
    plain_alt_s: float
    cont_s: float
    samp_s: float = 2.0
    samp_pc_s: float = 1.0
    samp_plain_s: float = 0.5
    #: Runs and duration (s) of the campaign stage's exp1 campaign, and how many times each
    #: path is timed on a fresh pool (the fastest counts: a few seconds of wall time on a
    #: shared machine are easily lengthened by other load).
    campaign_runs: int = 64
    campaign_s: float = 100.0
    campaign_repeat: int = 3
    #: Runs of the campaign stage's campaign without simulations (its own cost).
    campaign_machinery_runs: int = 10000
    #: Extra options of the timed ``heliafc reproduce`` (none: the whole paper).
    reproduce_args: tuple[str, ...] = ()


def make_plan(quick: bool, workers: int) -> Plan:
    """The full plan, or the quick one (a smoke test whose numbers mean little)."""
    if quick:
        return Plan(
            headline_s=10.0,
            repeat=2,
            batch_runs=8,
            batch_s=1.0,
            workers=workers,
            acc_horizon=0.2,
            pc_horizon=0.1,
            plain_s=0.02,
            plain_alt_s=0.01,
            cont_s=10.0,
            samp_s=0.2,
            samp_pc_s=0.05,
            samp_plain_s=0.02,
            campaign_runs=8,
            campaign_s=2.0,
            campaign_repeat=1,
            campaign_machinery_runs=100,
            reproduce_args=("--rotor", "linear", "--duration", "1"),
        )
    return Plan(
        headline_s=100.0,
        repeat=5,
        batch_runs=64,
        batch_s=100.0,
        workers=workers,
        acc_horizon=2.0,
        pc_horizon=1.0,
        plain_s=0.5,
        plain_alt_s=0.5,
        cont_s=100.0,
    )


@dataclasses.dataclass
class Context:
    """What a stage reads: the helicopter, the plan, the results of the stages before it.

    ``progress(label)`` relabels the progress display within the stage.
    """

    helicopter: Helicopter
    plan: Plan
    results: dict[str, Any]
    progress: Callable[[str], None]

    @property
    def continuous_per_s(self) -> float:
        """heliafc's wall time per simulated second on the continuous comparison loop."""
        return float(self.results["heliafc_continuous"]["wall_per_sim_s"])

    def chosen(self) -> dict[str, float]:
        """Equal-accuracy tolerances per solve_ivp method, when the alternatives stage ran."""
        return dict(self.results.get("alternatives", {}).get("chosen", {}))


def timed(fn: Callable[[], Any], repeat: int) -> tuple[list[float], Any]:
    """Wall times of ``repeat`` calls of ``fn`` and the last call's value."""
    walls, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return walls, out


def stats(walls: Sequence[float]) -> dict[str, float]:
    """Best, median and count of wall times."""
    return {"best_s": min(walls), "median_s": statistics.median(walls), "repeats": len(walls)}


def state_error(a: np.ndarray, b: np.ndarray) -> float:
    """Max abs difference over the 13 plant states (m, m/s, quaternion, rad/s)."""
    return float(np.max(np.abs(np.asarray(a)[:N_STATE] - np.asarray(b)[:N_STATE])))


def heliafc_final(helicopter: Helicopter, config: SimConfig) -> np.ndarray:
    """Final recorded plant state of ``simulate``; RuntimeError when the run diverged."""
    r = simulate(helicopter, config)
    if r.status.value != "ok":
        raise RuntimeError(f"heliafc run diverged: {r.exit}")
    return np.asarray(r.state[-1])


def run_probe(code: str, env_extra: dict[str, str], timeout: float = 600.0) -> dict[str, Any]:
    """Run ``python -c code`` in a fresh process; its last stdout line (JSON) plus its wall."""
    env = dict(os.environ, **env_extra)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"probe failed ({proc.returncode}): {proc.stderr.strip()[-2000:]}")
    data: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    data["process_wall_s"] = wall
    return data


def load_average() -> float | None:
    """The 1-minute load average of the machine (None where the platform has none)."""
    try:
        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return None


def machine_info() -> dict[str, Any]:
    """CPU, platform and the versions of the libraries the timings depend on."""
    import numba
    import scipy

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import control

        ct_version = control.__version__
    except ImportError:  # pragma: no cover
        ct_version = "not installed"
    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": ct_version,
    }
