"""Run a scenario: every listed controller, then summary, time series, figures, manifest.

Files written into the output directory (all atomically, temp file + rename,
and only after the scenario and helicopter have been validated and every run
has finished, so an invalid scenario writes nothing):

``summary.json``
    ``{"scenario": ..., "controllers": {name: {"status", ["reason", "time"],
    E_position_m, E_yaw_rad, final_position_error_m, final_yaw_error_rad,
    max_abs_roll_rad, max_abs_pitch_rad, inputs_min, inputs_max}}}``.
    Non-finite numbers are written as ``null``.
``timeseries.npz``
    Compressed; per controller ``<name>_t``, ``<name>_state``, ``<name>_euler``,
    ``<name>_inputs``, ``<name>_reference``, ``<name>_accel_measured`` (shapes
    as in :class:`heliafc.sim.Result`), plus ``controllers``.
``response.png``, ``inputs.png``
    See :mod:`heliafc.experiments.plots`.
``manifest.json``
    The scenario as parsed, seed, package version, git revision, files.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import subprocess
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from heliafc.experiments.scenario import Scenario
from heliafc.params import INPUT_NAMES, Helicopter

__all__ = [
    "METRIC_KEYS",
    "Trace",
    "git_revision",
    "manifest",
    "package_version",
    "run_scenario",
    "simulate_controller",
    "summary_entry",
    "write_json",
]

#: The scalar metric keys of ``summary.json`` (besides ``inputs_min`` / ``inputs_max``).
METRIC_KEYS = (
    "E_position_m",
    "E_yaw_rad",
    "final_position_error_m",
    "final_yaw_error_rad",
    "max_abs_roll_rad",
    "max_abs_pitch_rad",
)
_ARRAYS = ("t", "state", "euler", "inputs", "reference", "accel_measured")


@dataclass
class Trace:
    """One controller's run as plain arrays (picklable, independent of the simulator).

    ``status`` is ``"ok"`` or ``"diverged"``; ``t_end`` the last simulated time, s.
    """

    controller: str
    status: str
    reason: str
    t_end: float
    metrics: dict[str, Any]
    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    state: np.ndarray = field(default_factory=lambda: np.zeros((0, 13)))
    euler: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    inputs: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    accel_measured: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))

    @classmethod
    def from_result(cls, controller: str, result: Any) -> Trace:
        """Copy what the files need out of a :class:`heliafc.sim.Result`."""
        status = getattr(result.status, "value", result.status)
        return cls(
            controller=controller,
            status=str(status),
            reason=str(getattr(result, "reason", "")),
            t_end=float(result.t_end),
            metrics=dict(result.metrics),
            **{name: np.asarray(getattr(result, name), dtype=float) for name in _ARRAYS},
        )


def simulate_controller(
    scenario: Scenario, controller: str, helicopter: Helicopter | None = None
) -> Trace:
    """Simulate one controller on a scenario and return its :class:`Trace`."""
    from heliafc.sim import simulate

    heli = helicopter if helicopter is not None else scenario.load_helicopter()
    result = simulate(heli, scenario.sim_config(controller))
    return Trace.from_result(controller, result)


def _clean(x: Any) -> Any:
    """JSON-safe copy: numpy scalars to Python, non-finite floats to None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return [_clean(v) for v in x.tolist()]
    if isinstance(x, bool | np.bool_):
        return bool(x)
    if isinstance(x, int | np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def summary_entry(trace: Trace) -> dict[str, Any]:
    """The ``summary.json`` entry of one controller."""
    entry: dict[str, Any] = {"status": trace.status}
    if trace.status != "ok":
        entry["reason"] = trace.reason
        entry["time"] = trace.t_end
    for key in METRIC_KEYS:
        entry[key] = trace.metrics.get(key, math.nan)
    for key in ("inputs_min", "inputs_max"):
        values = trace.metrics.get(key, {}) or {}
        entry[key] = {n: values.get(n, math.nan) for n in INPUT_NAMES}
    return _clean(entry)


# ---------------------------------------------------------------------------
# Files


def _atomic(path: Path, write: Any, binary: bool = False) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb" if binary else "w") as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically (indented, non-finite numbers as null)."""
    text = json.dumps(_clean(data), indent=2, allow_nan=False) + "\n"
    _atomic(Path(path), lambda fh: fh.write(text))


def write_text(path: str | Path, text: str) -> None:
    """Write a text file atomically."""
    _atomic(Path(path), lambda fh: fh.write(text))


def write_timeseries(path: str | Path, traces: Iterable[Trace]) -> None:
    """Write the compressed ``timeseries.npz`` of some traces."""
    arrays: dict[str, np.ndarray] = {}
    names = []
    for tr in traces:
        names.append(tr.controller)
        for key in _ARRAYS:
            arrays[f"{tr.controller}_{key}"] = getattr(tr, key)
    arrays["controllers"] = np.array(names)
    _atomic(Path(path), lambda fh: cast(Any, np.savez_compressed)(fh, **arrays), binary=True)


def package_version() -> str:
    """Installed version of heliafc (``"unknown"`` when not installed)."""
    try:
        from importlib.metadata import version

        return version("heliafc")
    except Exception:
        return "unknown"


def git_revision() -> str | None:
    """``git rev-parse HEAD`` of the source tree, with ``-dirty`` if modified; else None."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "."],
            cwd=here.parent,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    if not rev:
        return None
    return rev + ("-dirty" if dirty else "")


def manifest(scenario: Scenario, files: Sequence[str], extra: dict[str, Any] | None = None) -> dict:
    """The ``manifest.json`` content of a run directory."""
    out: dict[str, Any] = {
        "scenario": scenario.to_dict(),
        "scenario_source": scenario.source,
        "seed": scenario.seed,
        "package": "heliafc",
        "version": package_version(),
        "git_revision": git_revision(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "files": list(files),
    }
    if extra:
        out.update(extra)
    return out


def write_run_files(
    scenario: Scenario,
    traces: Sequence[Trace],
    out_dir: str | Path,
    helicopter: Helicopter,
    timeseries: bool = True,
) -> dict[str, Any]:
    """Write summary, time series, figures and manifest of finished runs; return the summary."""
    from heliafc.experiments.plots import inputs_figure, response_figure

    out = Path(out_dir)
    summary = {
        "scenario": scenario.name,
        "source": scenario.source,
        "seed": scenario.seed,
        "duration": scenario.duration,
        "rotor": scenario.rotor,
        "plant": scenario.plant,
        "saturate": scenario.saturate,
        "controllers": {tr.controller: summary_entry(tr) for tr in traces},
    }
    files = ["summary.json"]
    write_json(out / "summary.json", summary)
    if timeseries:
        write_timeseries(out / "timeseries.npz", traces)
        files.append("timeseries.npz")
    title = f"{scenario.name} ({scenario.rotor} rotor)"
    response_figure(traces, out / "response.png", title=title)
    inputs_figure(
        traces,
        out / "inputs.png",
        limits=helicopter.limits if scenario.saturate else None,
        title=title + (", limits (75) dashed" if scenario.saturate else ""),
    )
    files += ["response.png", "inputs.png", "manifest.json"]
    write_json(out / "manifest.json", manifest(scenario, files))
    return _clean(summary)


def run_scenario(scenario: Scenario, out_dir: str | Path, progress: bool = True) -> dict[str, Any]:
    """Run every controller of ``scenario`` and write the run directory; return the summary.

    Nothing is written unless the scenario's helicopter loads and every run
    has finished (a diverged run is a result, not an error).
    """
    heli = scenario.load_helicopter()
    traces: list[Trace] = []
    if progress:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TextColumn("{task.completed}/{task.total}"),
            TimeElapsedColumn(),
            console=Console(stderr=True),
            transient=False,
        ) as bar:
            task = bar.add_task(f"{scenario.name}", total=len(scenario.controllers))
            for ctrl in scenario.controllers:
                bar.update(task, description=f"{scenario.name}: {ctrl}")
                traces.append(simulate_controller(scenario, ctrl, heli))
                bar.advance(task)
            bar.update(task, description=f"{scenario.name}: done")
    else:
        for ctrl in scenario.controllers:
            traces.append(simulate_controller(scenario, ctrl, heli))
    return write_run_files(scenario, traces, out_dir, heli)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
