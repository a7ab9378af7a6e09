"""The figures of a campaign: box plots of the indices and the position-error envelope.

Drawn on :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot, no
backend switch: nothing global changes) and written atomically.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import ticker
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from heliafc.experiments.campaign.outputs import SUMMARY_METRICS, metric
from heliafc.support.files import atomic_write

__all__ = ["draw_figures", "log_scale_fits"]

DPI = 110


def log_scale_fits(values: Sequence[float], ratio: float = 3.0) -> bool:
    """Whether a log axis suits ``values``: all positive and the largest more than
    ``ratio`` times the smallest (then a linear axis would flatten the small ones)."""
    finite = [v for v in values if math.isfinite(v)]
    return bool(finite) and min(finite) > 0.0 and max(finite) > ratio * min(finite)


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=DPI), binary=True)


def _plain_label(value: float, pos: object = None) -> str:
    return f"{value:g}"


def _two_five_label(value: float, pos: object = None) -> str:
    """Label of a minor log tick: only the 2s and 5s of each decade are labelled."""
    mantissa = round(value / 10.0 ** math.floor(math.log10(value)), 6) if value > 0 else 0.0
    return f"{value:g}" if mantissa in (2.0, 5.0) else ""


def _plain_log_labels(ax: Axes) -> None:
    """Tick labels of a log y axis as plain numbers: 0.1, 0.2, 0.5, 1, 2, 5."""
    ax.yaxis.set_major_formatter(ticker.FuncFormatter(_plain_label))
    ax.yaxis.set_minor_formatter(ticker.FuncFormatter(_two_five_label))


def _boxes(ax: Axes, name: str, data: list[list[float]], controllers: Sequence[str]) -> None:
    """One box per controller on one axis, its median written beside it."""
    ax.set_title(name)
    if not any(data):
        ax.text(0.5, 0.5, "no ok runs", ha="center", va="center", transform=ax.transAxes)
        return
    ax.boxplot([d if d else [np.nan] for d in data], showfliers=True)
    labels = [f"{c}\n(n={len(d)})" for c, d in zip(controllers, data, strict=True)]
    ax.set_xticks(range(1, len(controllers) + 1), labels)
    flat = [v for d in data for v in d]
    if log_scale_fits(flat):
        ax.set_yscale("log")
        _plain_log_labels(ax)
        ax.set_ylabel(f"{name} (log scale)")
    ax.margins(y=0.08)
    for k, d in enumerate(data):
        if d:
            med = float(np.median(d))
            ax.annotate(
                f"median {med:.3g}",
                (k + 1.28, med),
                va="center",
                fontsize=8,
                annotation_clip=False,
            )
    ax.set_xlim(0.5, len(controllers) + 0.9)
    ax.grid(True, axis="y", which="both", alpha=0.3)


def _boxplot(path: Path, records: Sequence[dict[str, Any]], controllers: Sequence[str]) -> None:
    fig = Figure(figsize=(10, 4.2))
    axes = fig.subplots(1, len(SUMMARY_METRICS))
    for ax, name in zip(axes, SUMMARY_METRICS, strict=True):
        data = [[v for r in records if (v := metric(r, c, name)) is not None] for c in controllers]
        _boxes(ax, name, data, controllers)
    fig.suptitle(f"{len(records)} runs, statistics over ok runs")
    fig.tight_layout()
    _save(fig, path)


def _envelope_figure(path: Path, env: dict[str, np.ndarray], controllers: Sequence[str]) -> None:
    fig = Figure(figsize=(8, 4.5))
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
    ax.legend(handles=handles, loc="best", fontsize=8)
    fig.tight_layout()
    _save(fig, path)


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
    _boxplot(files["boxplot"], records, controllers)
    if env is not None:
        files["envelope"] = out / "position_error_envelope.png"
        _envelope_figure(files["envelope"], env, controllers)
    return files
