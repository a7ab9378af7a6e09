"""The figures of a campaign: box plots of the indices and the position-error envelope.

Drawn on :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot, no
backend switch: nothing global changes) and written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from heliafc.experiments.campaign.outputs import SUMMARY_METRICS, metric
from heliafc.support.files import atomic_write

__all__ = ["boxplot_figure", "draw_figures", "envelope_figure"]

DPI = 110


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)  # the figure's own Agg canvas: no pyplot, no backend switch
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=DPI), binary=True)


def _box(ax: Axes, values: list[float], ctrl: str, name: str) -> None:
    """The distribution of one index of one controller on its own linear axis."""
    ax.set_title(f"{ctrl} (n={len(values)})", fontsize=10)
    ax.set_ylabel(name)
    if not values:
        ax.text(0.5, 0.5, "no ok runs", ha="center", va="center", transform=ax.transAxes)
        return
    ax.boxplot([values], showfliers=True, widths=0.5)
    ax.set_xticks([])
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")
    med = float(np.median(values))
    ax.annotate(f"median\n{med:.4g}", (1.3, med), va="center", fontsize=8)
    ax.set_xlim(0.6, 1.6)
    ax.margins(y=0.08)
    ax.grid(True, axis="y", alpha=0.3)


def boxplot_figure(records: Sequence[dict[str, Any]], controllers: Sequence[str]) -> Figure:
    """Box plots of the indices: one panel per index (row) and controller (column), each
    with its own axis, since the controllers' indices can be orders of magnitude apart
    and each spread must stay visible."""
    rows, cols = len(SUMMARY_METRICS), max(1, len(controllers))
    fig = Figure(figsize=(2.6 * cols + 1.0, 3.0 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for i, name in enumerate(SUMMARY_METRICS):
        for j, ctrl in enumerate(controllers):
            values = [v for r in records if (v := metric(r, ctrl, name)) is not None]
            _box(axes[i][j], values, ctrl, name)
    fig.suptitle(f"{len(records)} runs, ok runs only; each panel has its own scale")
    fig.tight_layout()
    return fig


def envelope_figure(env: dict[str, np.ndarray], controllers: Sequence[str]) -> Figure:
    """Position-error norm over time per controller: median, 5-95 % band and min-max, on
    a log axis (the errors of the controllers and of the transient span decades)."""
    fig = Figure(figsize=(8, 4.8))
    ax = fig.subplots()
    t = env["t"]
    for k, ctrl in enumerate(controllers):
        if f"{ctrl}.median" not in env:
            continue
        color = f"C{k}"
        n = int(env[f"{ctrl}.n"])
        ax.fill_between(t, env[f"{ctrl}.min"], env[f"{ctrl}.max"], color=color, alpha=0.12, lw=0)
        ax.fill_between(t, env[f"{ctrl}.p05"], env[f"{ctrl}.p95"], color=color, alpha=0.3, lw=0)
        ax.plot(t, env[f"{ctrl}.median"], color=color, lw=1.2, label=f"{ctrl} median (n={n})")
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Patch(color="0.5", alpha=0.45, lw=0, label="5-95 % of runs"),
        Patch(color="0.5", alpha=0.15, lw=0, label="min-max"),
    ]
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|position error| [m] (log scale)")
    ax.set_title("position error of the traced runs")
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(  # below the axes: the bands fill the whole plot area
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=8
    )
    fig.tight_layout()
    return fig


def draw_figures(
    out: Path,
    records: Sequence[dict[str, Any]],
    controllers: Sequence[str],
    env: dict[str, np.ndarray] | None,
) -> dict[str, Path]:
    """Write ``E_boxplot.png`` and, with traces, ``position_error_envelope.png`` in ``out``.

    Returns
    -------
    dict
        ``{"boxplot": path, "envelope": path}`` (``envelope`` only with traces).
    """
    files = {"boxplot": out / "E_boxplot.png"}
    _save(boxplot_figure(records, controllers), files["boxplot"])
    if env is not None:
        files["envelope"] = out / "position_error_envelope.png"
        _save(envelope_figure(env, controllers), files["envelope"])
    return files
