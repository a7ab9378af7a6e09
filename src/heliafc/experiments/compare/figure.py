"""``compare.png``: per scenario, E position and E yaw of every controller on a log axis.

Each controller is a row: its mean over the completed seeds (a large dot)
with the 95 % interval (a bar), and every completed seed as a small mark
(grey dot: ok, open orange triangle: heading lost). The counts of
heading-lost and diverged seeds are written at the right edge; a diverged
run stopped early, so its index is not drawn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from heliafc.experiments.compare.runner import AFC, INDICES
from heliafc.experiments.plots import save_figure

__all__ = ["compare_figure"]

_LABELS = {"E_position_m": "E position, m (Eq. 72)", "E_yaw_rad": "E yaw, rad (Eq. 72)"}
_SEED_STYLE = {
    "ok": {"marker": "o", "color": "0.45", "facecolor": "0.45"},
    "heading_lost": {"marker": "^", "color": "tab:orange", "facecolor": "none"},
    "diverged": {"marker": "", "color": "tab:red", "facecolor": "tab:red"},  # text only
}


def _mean_color(controller: str) -> str:
    return "tab:red" if controller == AFC else "tab:blue"


def _panel(ax: Axes, entry: dict[str, Any], index: str) -> None:
    names = list(entry["controllers"])
    shown: list[float] = []
    for row, name in enumerate(names):
        data = entry["controllers"][name]
        y = len(names) - 1 - row
        for run in data["runs"]:
            value = run.get(index)
            if run["status"] == "diverged" or value is None or not value > 0.0:
                continue  # a diverged run's index covers a shorter run: written, not drawn
            style = _SEED_STYLE[run["status"]]
            ax.scatter(
                [value],
                [y + 0.18],
                s=14,
                marker=style["marker"],
                linewidths=0.9,
                zorder=2,
                facecolors=style["facecolor"],
                edgecolors=style["color"],
            )
            shown.append(value)
        agg = data["aggregate"][index]
        mean, half = agg["mean"], agg["ci95"]
        if mean is not None and mean > 0.0:
            low = 0.0 if half is None else min(half, 0.9 * mean)
            high = 0.0 if half is None else half
            ax.errorbar(
                [mean],
                [y],
                xerr=[[low], [high]],
                fmt="o",
                color=_mean_color(name),
                markersize=6,
                capsize=3,
                zorder=3,
            )
            shown += [mean - low, mean + high]
        counts, total = data["aggregate"]["status_counts"], len(data["runs"])
        notes = [
            (f"{counts[s]}/{total} {s.replace('_', ' ')}", _SEED_STYLE[s]["color"])
            for s in ("heading_lost", "diverged")
            if counts[s]
        ]
        for k, (text, color) in enumerate(notes):
            ax.text(
                0.99,
                y - 0.3 + 0.25 * k,
                text,
                color=color,
                ha="right",
                va="center",
                fontsize=7,
                transform=ax.get_yaxis_transform(),
            )
    ax.set_xscale("log")
    if shown:  # at least a decade, so that the log axis has labelled ticks
        lo, hi = min(shown), max(shown)
        mid, span = math.sqrt(lo * hi), max(math.sqrt(hi / lo) * 1.4, math.sqrt(10.0))
        ax.set_xlim(mid / span, mid * span)
    ax.set_yticks(range(len(names)), [names[len(names) - 1 - k] for k in range(len(names))])
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    for label in ax.get_yticklabels():
        if label.get_text() == AFC:
            label.set_fontweight("bold")


def compare_figure(entries: Sequence[dict[str, Any]], path: str | Path, seeds: int) -> None:
    """Write ``compare.png`` for the scenario entries of
    :func:`heliafc.experiments.compare.runner.run_compare`."""
    n_ctrl = max(len(e["controllers"]) for e in entries)
    row_height = 0.32 * n_ctrl + 0.9
    fig = Figure(figsize=(10.0, row_height * len(entries) + 0.9), layout="constrained")
    axes = fig.subplots(len(entries), len(INDICES), squeeze=False)
    for r, entry in enumerate(entries):
        for c, index in enumerate(INDICES):
            ax = axes[r][c]
            _panel(ax, entry, index)
            ax.set_title(f"{entry['name']} ({entry['rotor']} rotor): {_LABELS[index]}", fontsize=9)
    interval = "95 % Student-t interval" if seeds > 1 else "one seed: no interval"
    handles = [
        Line2D(
            [], [], marker="o", color="tab:red", linestyle="-", label=f"{AFC}: mean, {interval}"
        ),
        Line2D([], [], marker="o", color="tab:blue", linestyle="-", label="others: mean"),
        *(
            Line2D(
                [],
                [],
                marker=s["marker"],
                color=s["color"],
                markerfacecolor=s["facecolor"],
                linestyle="none",
                label=f"a seed: {status.replace('_', ' ')}",
            )
            for status, s in _SEED_STYLE.items()
            if status != "diverged"  # not drawn: counted in words at the right edge
        ),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    seeds_text = f"{seeds} seed{'s' if seeds != 1 else ''} per controller"
    fig.suptitle(f"Index E per controller ({seeds_text}; lower is better)", fontsize=10)
    save_figure(fig, path)
