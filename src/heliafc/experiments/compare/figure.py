"""``compare.png``: E position and E yaw of every controller on every scenario, log axes.

One panel per index; each scenario is a row and each controller a colour
within it (AFC in red). A controller's mark is its mean over the completed
seeds with the 95 % interval (a bar, several seeds), and small dots are the
seeds themselves. The mark is filled when every completed seed held its
heading and open when one lost it; a controller with a diverged seed gets a
cross at the right edge (its index covers a shorter run and is not drawn)
and, when every seed diverged, no mark.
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

__all__ = ["compare_figure", "controller_colors"]

_LABELS = {"E_position_m": "E position, m (Eq. 72)", "E_yaw_rad": "E yaw, rad (Eq. 72)"}
_PALETTE = ("tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")


def controller_colors(controllers: Sequence[str]) -> dict[str, str]:
    """A colour per controller: red for AFC, the others from a fixed palette in order."""
    others = [c for c in controllers if c != AFC]
    out = {
        c: _PALETTE[k % len(_PALETTE)] if len(others) <= len(_PALETTE) else f"C{k % 10}"
        for k, c in enumerate(others)
    }
    if AFC in controllers:
        out[AFC] = "tab:red"
    return out


def _offsets(n: int) -> list[float]:
    """Vertical offsets of ``n`` controllers within a scenario's row (top first)."""
    if n == 1:
        return [0.0]
    return [0.32 - 0.64 * k / (n - 1) for k in range(n)]


def _panel(ax: Axes, entries: Sequence[dict[str, Any]], index: str, colors: dict[str, str]) -> None:
    shown: list[float] = []
    rows = len(entries)
    for r, entry in enumerate(entries):
        names = list(entry["controllers"])
        for name, dy in zip(names, _offsets(len(names)), strict=True):
            data, color = entry["controllers"][name], colors[name]
            y = rows - 1 - r + dy
            values = [
                run[index]
                for run in data["runs"]
                if run["status"] != "diverged" and run.get(index) is not None and run[index] > 0
            ]
            ax.scatter(values, [y] * len(values), s=5, color=color, alpha=0.35, linewidths=0)
            shown += values
            agg = data["aggregate"]
            mean, half = agg[index]["mean"], agg[index]["ci95"]
            if mean is not None and mean > 0.0:
                low = 0.0 if half is None else min(half, 0.9 * mean)
                high = 0.0 if half is None else half
                lost = agg["status_counts"]["heading_lost"] > 0
                ax.errorbar(
                    [mean],
                    [y],
                    xerr=[[low], [high]],
                    fmt="o",
                    color=color,
                    markerfacecolor="white" if lost else color,
                    markersize=5,
                    capsize=2,
                    elinewidth=1,
                    zorder=3,
                )
                shown += [mean - low, mean + high]
            if agg["status_counts"]["diverged"]:
                ax.plot(
                    [0.985],
                    [y],
                    "x",
                    color=color,
                    markersize=6,
                    mew=1.5,
                    transform=ax.get_yaxis_transform(),
                    clip_on=False,
                )
    ax.set_xscale("log")
    if shown:  # at least a decade, so that the log axis has labelled ticks
        lo, hi = min(shown), max(shown)
        mid, span = math.sqrt(lo * hi), max(math.sqrt(hi / lo) * 1.6, math.sqrt(10.0))
        ax.set_xlim(mid / span, mid * span)
    ax.set_ylim(-0.6, rows - 0.4)
    for k in range(rows - 1):
        ax.axhline(k + 0.5, color="0.85", linewidth=0.8)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    ax.set_title(_LABELS[index], fontsize=10)


def compare_figure(entries: Sequence[dict[str, Any]], path: str | Path, seeds: int) -> None:
    """Write ``compare.png`` for the scenario entries of
    :func:`heliafc.experiments.compare.runner.run_compare`."""
    controllers = list(dict.fromkeys(c for e in entries for c in e["controllers"]))
    colors = controller_colors(controllers)
    per_row = 0.14 * max(len(controllers), 3) + 0.15
    fig = Figure(figsize=(11.0, per_row * len(entries) + 1.6), layout="constrained")
    axes = fig.subplots(1, len(INDICES), sharey=True, squeeze=False)[0]
    for ax, index in zip(axes, INDICES, strict=True):
        _panel(ax, entries, index, colors)
    labels = [
        f"{e['name']} ({'design plant' if e['plant'] == 'design' else e['rotor']})" for e in entries
    ]
    axes[0].set_yticks(range(len(entries)), labels[::-1], fontsize=8)
    handles = [
        Line2D([], [], marker="o", color=colors[c], linestyle="none", label=c) for c in controllers
    ]
    handles += [
        Line2D(
            [],
            [],
            marker="o",
            color="0.3",
            markerfacecolor="white",
            linestyle="none",
            label="open: a seed lost its heading",
        ),
        Line2D(
            [],
            [],
            marker="x",
            color="0.3",
            linestyle="none",
            mew=1.5,
            label="x at the right edge: a seed diverged",
        ),
    ]
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 5),
        fontsize=8,
        frameon=False,
    )
    interval = "mean and 95 % Student-t interval, dots: seeds" if seeds > 1 else "one seed each"
    fig.suptitle(
        f"Index E per scenario and controller ({seeds} seed{'s' if seeds != 1 else ''}: "
        f"{interval}; lower is better)",
        fontsize=10,
    )
    save_figure(fig, path)
