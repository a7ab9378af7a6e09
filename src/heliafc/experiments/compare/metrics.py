"""Metrics of one run beyond ``summary.json``: peak error, settling, input rates, saturation.

Each works on the rows a comparison run records, one per controller sample
(every ``control_period`` seconds; every RK4 step in the continuous mode).
Row ``k`` holds the state at ``t_k`` and the inputs held over
``[t_k, t_k + h)``; the last row, at the end of the run, repeats the inputs
of the sample before it, so the held inputs are the rows but the last.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from heliafc.params import INPUT_NAMES

__all__ = [
    "DEFINITIONS",
    "LIMIT_TOLERANCE",
    "SETTLING_FLOOR_M",
    "SETTLING_FRACTION",
    "input_rate_rms",
    "peak_position_error",
    "position_error_norm",
    "run_metrics",
    "settling_time",
    "time_saturated",
]

#: Settling band: this fraction of the initial position error ...
SETTLING_FRACTION = 0.05
#: ... or this many metres, whichever is larger.
SETTLING_FLOOR_M = 0.05
#: An input within this many rad of a limit of Eq. (75) counts as at the limit.
LIMIT_TOLERANCE = 1e-6

#: What each metric of a comparison means (written into compare.json and compare.md).
DEFINITIONS: dict[str, str] = {
    "E_position_m": "index E of Eq. (72): mean over every step of |p - p_d|, m",
    "E_yaw_rad": "index E of Eq. (72): mean over every step of |psi - psi_d| (wrapped), rad",
    "final_position_error_m": "|p - p_d| at the end of the run, m",
    "final_yaw_error_rad": "|psi - psi_d| (wrapped) at the end of the run, rad",
    "max_abs_roll_rad": "largest |roll| over the run, rad",
    "max_abs_pitch_rad": "largest |pitch| over the run, rad",
    "max_abs_heading_error_rad": "largest |psi - psi_d| of the unwrapped heading, rad",
    "inputs_min": "smallest applied value of each input, rad",
    "inputs_max": "largest applied value of each input, rad",
    "peak_position_error_m": "largest |p - p_d| over the controller samples, m "
    "(the initial offset included)",
    "settling_time_s": "time after which |p - p_d| stays within a band of "
    f"max({SETTLING_FRACTION:g} |p(0) - p_d(0)|, {SETTLING_FLOOR_M:g} m) to the end of the run "
    "(the first sample after the last one outside the band), s; null when the last sample "
    "is outside the band (not settled)",
    "input_rate_rms": "control effort: RMS over the controller samples of the rate "
    "(u_k+1 - u_k) / h of each held input, rad/s, per input and 'overall' (RMS over the four)",
    "time_saturated_s": "time with any held input at or beyond a limit of Eq. (75) "
    f"(within {LIMIT_TOLERANCE:g} rad), s; with the limits off, the time an input would "
    "have been clipped",
}


class _Rows(Protocol):
    t: np.ndarray
    state: np.ndarray
    inputs: np.ndarray
    reference: np.ndarray


def position_error_norm(rows: _Rows) -> np.ndarray:
    """|p - p_d| at each recorded row, m."""
    return np.asarray(np.linalg.norm(rows.state[:, 0:3] - rows.reference[:, 0:3], axis=1))


def peak_position_error(error: np.ndarray) -> float:
    """Largest position error, m (nan when nothing is recorded)."""
    return float(np.max(error)) if len(error) else math.nan


def settling_time(
    t: np.ndarray,
    error: np.ndarray,
    fraction: float = SETTLING_FRACTION,
    floor: float = SETTLING_FLOOR_M,
) -> float | None:
    """Time after which ``error`` stays within ``max(fraction * error[0], floor)``.

    The time of the first sample after the last sample outside the band
    (``t[0]`` when none is outside); ``None`` when the last sample is outside
    (the run does not settle) or nothing is recorded.
    """
    if len(error) == 0:
        return None
    band = max(fraction * float(error[0]), floor)
    outside = np.flatnonzero(error > band)
    if len(outside) == 0:
        return float(t[0])
    last = int(outside[-1])
    if last == len(error) - 1:
        return None
    return float(t[last + 1])


def input_rate_rms(inputs: np.ndarray, period: float) -> dict[str, float]:
    """RMS rate of each held input and over all four, rad/s.

    ``inputs``: the recorded rows (N, 4), rad, one per sample of ``period``
    seconds; the held inputs are ``inputs[:-1]``. nan with fewer than two
    held inputs.
    """
    held = inputs[:-1]
    if len(held) < 2:
        return {**{n: math.nan for n in INPUT_NAMES}, "overall": math.nan}
    rates = np.diff(held, axis=0) / period
    per_input = np.sqrt(np.mean(rates**2, axis=0))
    out = {n: float(per_input[i]) for i, n in enumerate(INPUT_NAMES)}
    out["overall"] = float(np.sqrt(np.mean(rates**2)))
    return out


def time_saturated(
    inputs: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    period: float,
    tolerance: float = LIMIT_TOLERANCE,
) -> float:
    """Time, s, with any held input (``inputs[:-1]``) within ``tolerance`` of or beyond
    a limit, each held over ``period`` seconds."""
    held = inputs[:-1]
    at = np.any((held <= lower + tolerance) | (held >= upper - tolerance), axis=1)
    return float(np.count_nonzero(at)) * period


def run_metrics(
    rows: _Rows, limits: tuple[np.ndarray, np.ndarray], period: float
) -> dict[str, Any]:
    """The four metrics of a run's recorded rows (see :data:`DEFINITIONS`)."""
    error = position_error_norm(rows)
    return {
        "peak_position_error_m": peak_position_error(error),
        "settling_time_s": settling_time(rows.t, error),
        "input_rate_rms": input_rate_rms(rows.inputs, period),
        "time_saturated_s": time_saturated(rows.inputs, limits[0], limits[1], period),
    }
