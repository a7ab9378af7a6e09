"""Statistics of one run that the claims read: steady errors, time at a limit, tilt.

Each takes a run's recorded rows (a :class:`heliafc.experiments.runs.Trace`),
so the reproduction's jobs record every step.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

__all__ = ["steady_stats", "tilt_stats"]


class _Run(Protocol):
    status: str
    t: np.ndarray
    state: np.ndarray
    euler: np.ndarray
    inputs: np.ndarray
    reference: np.ndarray


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def steady_stats(
    trace: _Run, window: float, limits: tuple[np.ndarray, np.ndarray]
) -> dict[str, float]:
    """Statistics over the last ``window`` seconds of a run (nan when diverged/empty).

    Keys: ``ss_position_m``, ``ss_yaw_rad`` (mean error norms), ``ss_abs_roll_rad``,
    ``ss_abs_pitch_rad`` (mean |angle|), ``at_limit_fraction`` (share of the
    window's samples with an input within 1e-6 rad of a limit (75)) and
    ``at_limit_fraction_run`` (the same share over the whole run).
    """
    keys = ("ss_position_m", "ss_yaw_rad", "ss_abs_roll_rad", "ss_abs_pitch_rad")
    if trace.status == "diverged" or len(trace.t) == 0:
        return {k: math.nan for k in (*keys, "at_limit_fraction", "at_limit_fraction_run")}
    sel = trace.t >= trace.t[-1] - window
    pos_err = trace.state[sel, :3] - trace.reference[sel, :3]
    yaw_err = _wrap(trace.euler[sel, 2] - trace.reference[sel, 3])
    lo, hi = limits
    at_all = np.any((trace.inputs <= lo + 1e-6) | (trace.inputs >= hi - 1e-6), axis=1)
    return {
        "ss_position_m": float(np.mean(np.linalg.norm(pos_err, axis=1))),
        "ss_yaw_rad": float(np.mean(np.abs(yaw_err))),
        "ss_abs_roll_rad": float(np.mean(np.abs(trace.euler[sel, 0]))),
        "ss_abs_pitch_rad": float(np.mean(np.abs(trace.euler[sel, 1]))),
        "at_limit_fraction": float(np.mean(at_all[sel])),
        "at_limit_fraction_run": float(np.mean(at_all)),
    }


def tilt_stats(trace: _Run, window: tuple[float, float]) -> dict[str, float]:
    """Mean |roll| and |pitch| (rad) over ``window`` (nan when the run does not cover it)."""
    sel = (trace.t >= window[0]) & (trace.t < window[1])
    if trace.status == "diverged" or not np.any(sel):
        return {"tilt_abs_roll_rad": math.nan, "tilt_abs_pitch_rad": math.nan}
    return {
        "tilt_abs_roll_rad": float(np.mean(np.abs(trace.euler[sel, 0]))),
        "tilt_abs_pitch_rad": float(np.mean(np.abs(trace.euler[sel, 1]))),
    }
