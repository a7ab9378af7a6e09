"""Figures of runs: the response (as in the paper's Figs. 5-10) and the inputs (Figs. 11-14).

Built on :class:`matplotlib.figure.Figure` with the Agg canvas, so no GUI
backend and no global pyplot state are involved (safe in worker processes).
Line styles follow the paper: solid for the AFC-enhanced controller, dotted
for the plain H-infinity controller. Every point given is drawn: callers thin
long traces first (:meth:`heliafc.experiments.runs.Trace.thinned`).

Two choices make the figures readable where the paper's layout would not be:

* the heading psi is drawn unwrapped (continuous through +-pi), so a
  controller that keeps turning draws a ramp instead of a band of wraps;
* the y-range of each input panel is set by the inputs after the initial
  transient (robust percentiles), not by the flapping commands of the first
  instants, and includes the limits (75) when they are drawn; the caption says
  so and each panel lists the full range of what it cuts off.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from heliafc.params import INPUT_NAMES, InputLimits
from heliafc.support.files import atomic_write

__all__ = ["PERCENTILES", "STYLE", "input_range", "inputs_figure", "response_figure", "save_figure"]

#: Line style and label per controller (paper: solid AFC, dotted H-infinity).
STYLE: dict[str, dict[str, str]] = {
    "afc_hinf": {"linestyle": "-", "color": "tab:blue", "label": "AFC-enhanced H-inf"},
    "hinf": {"linestyle": ":", "color": "tab:red", "label": "H-inf"},
    "trim": {"linestyle": "-.", "color": "tab:gray", "label": "trim + PD (test)"},
}
#: Percentiles of the steady inputs that set an input panel's y-range.
PERCENTILES = (0.1, 99.9)
#: The initial transient left out of the input ranges: this share of the run, at most 5 s.
_SETTLE_SHARE, _SETTLE_MAX = 0.1, 5.0


class TraceLike(Protocol):
    """What a figure needs of a run (see :class:`heliafc.experiments.runs.Trace`)."""

    controller: str
    t: np.ndarray
    state: np.ndarray
    euler: np.ndarray
    inputs: np.ndarray
    reference: np.ndarray


def _style(controller: str) -> dict[str, str]:
    return STYLE.get(controller, {"linestyle": "--", "color": "black", "label": controller})


def save_figure(fig: Figure, path: str | Path) -> None:
    """Write a PNG atomically (temporary file in the same directory, then rename)."""
    FigureCanvasAgg(fig)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), binary=True)


def response_figure(
    traces: Sequence[TraceLike],
    path: str | Path,
    title: str | None = None,
    magnify_after: float | None = None,
) -> None:
    """North, east, height (= -z) and roll, pitch, unwrapped yaw against time.

    One line per controller. ``magnify_after``: set each panel's y-range to
    the data after this time (s), as in the paper's Fig. 6 (the magnified
    view of Fig. 5).
    """
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    axes = fig.subplots(3, 2, sharex=True)
    panels = [
        (0, 0, "North (m)", lambda tr: tr.state[:, 0], lambda tr: tr.reference[:, 0]),
        (1, 0, "East (m)", lambda tr: tr.state[:, 1], lambda tr: tr.reference[:, 1]),
        (2, 0, "Height (m)", lambda tr: -tr.state[:, 2], lambda tr: -tr.reference[:, 2]),
        (0, 1, "phi (rad)", lambda tr: tr.euler[:, 0], None),
        (1, 1, "theta (rad)", lambda tr: tr.euler[:, 1], None),
        (
            2,
            1,
            "psi, unwrapped (rad)",
            lambda tr: np.unwrap(tr.euler[:, 2]),
            lambda tr: np.unwrap(tr.reference[:, 3]),
        ),
    ]
    ref_tr = next((tr for tr in traces if len(tr.t) and len(tr.reference) == len(tr.t)), None)
    for row, col, label, get, get_ref in panels:
        ax = axes[row, col]
        lo, hi = np.inf, -np.inf
        if get_ref is not None and ref_tr is not None:
            yr = get_ref(ref_tr)
            if np.ptp(yr) > 0.0:  # a moving reference: draw it
                ax.plot(ref_tr.t, yr, color="0.5", linestyle="--", linewidth=0.8, label="reference")
        for tr in traces:
            if len(tr.t) == 0:
                continue
            y = get(tr)
            ax.plot(tr.t, y, linewidth=1.0, **_style(tr.controller))
            if magnify_after is not None:
                sel = np.isfinite(y) & (tr.t >= magnify_after)
                if sel.any():
                    lo, hi = min(lo, float(y[sel].min())), max(hi, float(y[sel].max()))
        if magnify_after is not None and np.isfinite(lo):
            pad = max(0.1 * (hi - lo), 1e-3)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for col in (0, 1):
        axes[2, col].set_xlabel("Time (s)")
    axes[0, 0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    save_figure(fig, path)


def _settle_time(traces: Sequence[TraceLike]) -> float:
    ends = [float(tr.t[-1]) for tr in traces if len(tr.t)]
    return min(_SETTLE_MAX, _SETTLE_SHARE * max(ends)) if ends else 0.0


def input_range(
    traces: Sequence[TraceLike], column: int, settle: float, limits: tuple[float, float] | None
) -> tuple[float, float]:
    """The y-range of one input panel: :data:`PERCENTILES` of the input over ``t >= settle``
    of every trace, widened to ``limits`` when given, padded by 8 % of the span."""
    parts = [tr.inputs[tr.t >= settle, column] for tr in traces if len(tr.t)]
    values = np.concatenate(parts) if parts else np.zeros(0)
    values = values[np.isfinite(values)]
    if len(values):
        lo, hi = (float(v) for v in np.percentile(values, PERCENTILES))
    else:
        lo, hi = np.inf, -np.inf
    if limits is not None:
        lo, hi = min(lo, limits[0]), max(hi, limits[1])
    if not np.isfinite(lo):
        return -1.0, 1.0
    pad = 0.08 * (hi - lo) if hi > lo else max(0.05 * abs(hi), 1e-3)
    return lo - pad, hi + pad


def _note_cut(ax: Axes, traces: Sequence[TraceLike], column: int, lo: float, hi: float) -> None:
    """Write the full range of an input into its panel when the y-range cuts part of it."""
    parts = [tr.inputs[:, column] for tr in traces if len(tr.t)]
    values = np.concatenate(parts) if parts else np.zeros(0)
    values = values[np.isfinite(values)]
    if len(values) and (values.min() < lo or values.max() > hi):
        ax.text(
            0.01,
            0.97,
            f"off scale, full range {values.min():.3g} to {values.max():.3g} rad",
            transform=ax.transAxes,
            va="top",
            fontsize="x-small",
            bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.85},
        )


def inputs_figure(
    traces: Sequence[TraceLike],
    path: str | Path,
    limits: InputLimits | None = None,
    title: str | None = None,
) -> None:
    """The applied inputs a1s, b1s, theta_M, theta_T; the limits (75) dashed if given.

    Each panel's y-range comes from :func:`input_range`; the caption under the
    figure states the rule.
    """
    fig = Figure(figsize=(10, 6.4), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    settle = _settle_time(traces)
    for k, name in enumerate(INPUT_NAMES):
        ax = axes[k // 2, k % 2]
        for tr in traces:
            if len(tr.t):
                ax.plot(tr.t, tr.inputs[:, k], linewidth=1.0, **_style(tr.controller))
        lim: tuple[float, float] | None = None
        if limits is not None:
            lower, upper = getattr(limits, name)
            lim = (float(lower), float(upper))
        if lim is not None:
            for v in lim:
                ax.axhline(v, color="black", linestyle="--", linewidth=0.9)
        lo, hi = input_range(traces, k, settle, lim)
        ax.set_ylim(lo, hi)
        _note_cut(ax, traces, k, lo, hi)
        ax.set_ylabel(f"{name} (rad)")
        ax.grid(True, alpha=0.3)
    for col in (0, 1):
        axes[1, col].set_xlabel("Time (s)")
    axes[0, 0].legend(loc="lower right", fontsize="small")
    caption = (
        f"y-range of each panel: {PERCENTILES[0]:g}-{PERCENTILES[1]:g} percentiles of the input "
        f"after t = {settle:.3g} s (the initial transient left out), padded"
    )
    if limits is not None:
        caption += ", widened to the limits (75), dashed"
    fig.supxlabel(caption, fontsize="small")
    if title:
        fig.suptitle(title)
    save_figure(fig, path)
