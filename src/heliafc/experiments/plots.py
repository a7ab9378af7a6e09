"""Figures of runs: the response (as in the paper's Figs. 5-10) and the inputs (Figs. 11-14).

Built on :class:`matplotlib.figure.Figure` with the Agg canvas, so no GUI
backend and no global pyplot state are involved (safe in worker processes).
Line styles follow the paper: solid for the AFC-enhanced controller, dotted
for the plain H-infinity controller.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from heliafc.params import INPUT_NAMES, InputLimits

__all__ = ["STYLE", "inputs_figure", "response_figure", "save_figure"]

#: Line style and label per controller (paper: solid AFC, dotted H-infinity).
STYLE: dict[str, dict[str, str]] = {
    "afc_hinf": {"linestyle": "-", "color": "tab:blue", "label": "AFC-enhanced H-inf"},
    "hinf": {"linestyle": ":", "color": "tab:red", "label": "H-inf"},
    "trim": {"linestyle": "-.", "color": "tab:gray", "label": "trim + PD (test)"},
}
_INPUT_LABELS = {
    "a1s": "a1s (rad)",
    "b1s": "b1s (rad)",
    "theta_M": "theta_M (rad)",
    "theta_T": "theta_T (rad)",
}
_MAX_POINTS = 20000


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


def _thin(t: np.ndarray, *ys: np.ndarray) -> tuple[np.ndarray, ...]:
    stride = max(1, int(np.ceil(len(t) / _MAX_POINTS)))
    return (t[::stride],) + tuple(y[::stride] for y in ys)


def save_figure(fig: Figure, path: str | Path) -> None:
    """Write a PNG atomically (temporary file in the same directory, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def response_figure(
    traces: Sequence[TraceLike],
    path: str | Path,
    title: str | None = None,
    magnify_after: float | None = None,
) -> None:
    """North, east, height (= -z) and roll, pitch, yaw against time, one line per controller.

    ``magnify_after``: set each panel's y-range to the data after this time
    (s), as in the paper's Fig. 6 (the magnified view of Fig. 5).
    """
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    axes = fig.subplots(3, 2, sharex=True)
    panels = [
        (0, 0, "North (m)", lambda tr: tr.state[:, 0], lambda tr: tr.reference[:, 0]),
        (1, 0, "East (m)", lambda tr: tr.state[:, 1], lambda tr: tr.reference[:, 1]),
        (2, 0, "Height (m)", lambda tr: -tr.state[:, 2], lambda tr: -tr.reference[:, 2]),
        (0, 1, "phi (rad)", lambda tr: tr.euler[:, 0], None),
        (1, 1, "theta (rad)", lambda tr: tr.euler[:, 1], None),
        (2, 1, "psi (rad)", lambda tr: tr.euler[:, 2], lambda tr: tr.reference[:, 3]),
    ]
    for row, col, label, get, get_ref in panels:
        ax = axes[row, col]
        lo, hi = np.inf, -np.inf
        ref_tr = next((tr for tr in traces if len(tr.t) and len(tr.reference) == len(tr.t)), None)
        if get_ref is not None and ref_tr is not None:
            yr = get_ref(ref_tr)
            if np.ptp(yr) > 0.0:  # a moving reference: draw it
                t, y = _thin(ref_tr.t, yr)
                ax.plot(t, y, color="0.5", linestyle="--", linewidth=0.8, label="reference")
        for tr in traces:
            if len(tr.t) == 0:
                continue
            t, y = _thin(tr.t, get(tr))
            ax.plot(t, y, linewidth=1.0, **_style(tr.controller))
            if magnify_after is not None:
                sel = np.isfinite(y) & (t >= magnify_after)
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


def inputs_figure(
    traces: Sequence[TraceLike],
    path: str | Path,
    limits: InputLimits | None = None,
    title: str | None = None,
) -> None:
    """The applied inputs a1s, b1s, theta_M, theta_T; the limits (75) dashed if given."""
    fig = Figure(figsize=(10, 6), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    for k, name in enumerate(INPUT_NAMES):
        ax = axes[k // 2, k % 2]
        for tr in traces:
            if len(tr.t) == 0:
                continue
            t, u = _thin(tr.t, tr.inputs[:, k])
            ax.plot(t, u, linewidth=1.0, **_style(tr.controller))
        if limits is not None:
            lo, hi = getattr(limits, name)
            for v in (lo, hi):
                ax.axhline(v, color="black", linestyle="--", linewidth=0.9)
        ax.set_ylabel(_INPUT_LABELS[name])
        ax.grid(True, alpha=0.3)
    for col in (0, 1):
        axes[1, col].set_xlabel("Time (s)")
    axes[0, 0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    save_figure(fig, path)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
