"""The design report of ``adrc`` (the generated block "baseline: adrc" of docs/baselines.md):
the numbers the tuning gives and the observer-bandwidth trade-off, all computed."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from heliafc.control.controllers.adrc_design import (
    POSITION_ORDER,
    YAW_ORDER,
    AdrcTuning,
    closed_loop_matrix,
    controller_gains,
    design_tuning,
    discrete_gains,
    gain_margins,
    noise_gains,
    observer_error_matrix,
    observer_gains,
)

__all__ = [
    "RECORD_COMMAND",
    "TRADEOFF_RATIOS",
    "design_report",
    "record",
    "noise_rows",
    "thrust_belief_rows",
]

#: The command that writes the block (named in docs/baselines.md).
RECORD_COMMAND = "python -m heliafc.experiments.adrc_tuning --record docs/baselines.md"
#: Observer ratios k of the trade-off table.
TRADEOFF_RATIOS = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)
#: Sample period of the report's numbers, s (the paper's 1 kHz).
PERIOD = 1e-3


def _fmt(values: Sequence[float] | np.ndarray) -> str:
    return ", ".join(f"{v:.4g}" for v in values)


def _charpoly_deviation(A: np.ndarray, roots: np.ndarray) -> float:
    """Largest coefficient difference between the characteristic polynomial of ``A`` and
    the polynomial with ``roots`` (clustered roots are ill-conditioned, coefficients not)."""
    return float(np.max(np.abs(np.poly(A) - np.poly(roots))))


def _channel_rows(t: AdrcTuning) -> list[str]:
    rows = []
    for name, n, wc, wo in (
        ("position (each axis)", POSITION_ORDER, t.omega_c_position, t.omega_o_position),
        ("yaw", YAW_ORDER, t.omega_c_yaw, t.omega_o_yaw),
    ):
        K, L = discrete_gains(n, wc, wo, PERIOD)
        zc, zo = math.exp(-wc * PERIOD), math.exp(-wo * PERIOD)
        dev_obs = _charpoly_deviation(observer_error_matrix(n, wo, PERIOD), np.full(n + 1, zo))
        A, *_ = closed_loop_matrix(n, wc, wo, PERIOD)
        dev_loop = _charpoly_deviation(A, np.r_[np.full(n, zc), np.full(n + 1, zo)])
        lo, hi = gain_margins(n, wc, wo, PERIOD)
        rows.append(
            f"| {name} | {n} | {wc:.4g} | {_fmt(controller_gains(n, wc))} | {_fmt(K)} | "
            f"{wo:.4g} | {_fmt(observer_gains(n, wo))} | {_fmt(L)} | {zc:.6f}, {zo:.6f} | "
            f"{dev_obs:.1e} / {dev_loop:.1e} | {lo:.3g} to {hi:.3g} |"
        )
    return rows


def noise_rows(ratios: Sequence[float] = TRADEOFF_RATIOS) -> list[str]:
    """Per k: observer bandwidths, input-gain ranges and noise gains of the sampled loop."""
    from heliafc.params import load_helicopter

    heli = load_helicopter("paper")
    b, sa = heli.body, heli.simplified_aero
    a1s_per_v = b.Iyy / (heli.g * abs(sa.S_M1))  # hover: M = -Iyy v / g, a1s = M / S_M1
    tail_per_v = b.Izz / abs(sa.S_N2 * sa.S_TT1)  # hover: N = Izz v, Eq. (31)
    rows = []
    for k in ratios:
        t = dataclasses.replace(design_tuning(), observer_ratio=float(k))
        gp, vp = noise_gains(POSITION_ORDER, t.omega_c_position, t.omega_o_position, PERIOD)
        gy, vy = noise_gains(YAW_ORDER, t.omega_c_yaw, t.omega_o_yaw, PERIOD)
        mp = gain_margins(POSITION_ORDER, t.omega_c_position, t.omega_o_position, PERIOD)
        my = gain_margins(YAW_ORDER, t.omega_c_yaw, t.omega_o_yaw, PERIOD)
        cells = [
            f"{k:g}",
            f"{t.omega_o_position:.3g} / {t.omega_o_yaw:.3g}",
            f"{mp[0]:.2f}-{mp[1]:.2f} / {my[0]:.2f}-{my[1]:.2f}",
            f"{gp:.3f} / {gy:.3f}",
            f"{math.degrees(vp * a1s_per_v * 1e-3):.3g} / "
            f"{math.degrees(vy * tail_per_v * 1e-3):.3g}",
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def thrust_belief_rows() -> list[str]:
    """Per truth rotor model, at its hover trim: the thrust Eq. (30) gives at the trim's
    collective (what T_M of the dynamic extension becomes) and the rotor's thrust."""
    from heliafc.model.trim import hover_trim
    from heliafc.params import load_helicopter

    heli = load_helicopter("paper")
    sa = heli.simplified_aero
    rows = []
    for rotor in ("bemt", "printed", "linear"):
        trim = hover_trim(heli, "full", rotor)
        believed = sa.S_TM1 * trim.inputs[2] + sa.S_TM2
        rows.append(
            f"| {rotor} | {trim.inputs[2]:.4f} | {believed:.4g} | {trim.T_M:.4g} | "
            f"{trim.T_M / believed:.3f} |"
        )
    return rows


def design_report() -> str:
    """The Markdown report: the rule's numbers, the observers, the noise side of the
    trade-off, the truth model's input gain (computed, no simulation)."""
    t = design_tuning()
    lines = [
        f"Tuning (`src/heliafc/data/tunings/adrc.toml`): omega_c = {t.omega_c_position:.4g} "
        f"rad/s (position), {t.omega_c_yaw:.4g} rad/s (yaw), the paper's bandwidths; "
        f"observer ratio k = {t.observer_ratio:g}, so omega_o = {t.omega_o_position:.4g} and "
        f"{t.omega_o_yaw:.4g} rad/s; the ESO is told the {t.eso_input} input. Sample period "
        f"h = {PERIOD * 1e3:g} ms. Continuous gains: the binomial coefficients; discrete "
        "gains: what runs. Pole check: largest coefficient difference of the characteristic "
        "polynomials of the ESO error matrix Ad - Ad L c and of the whole sampled nominal loop "
        "from those with every root at exp(-omega h). Gain range: the true over the assumed "
        "input gain of the chain for which the sampled nominal loop stays stable.",
        "",
        "| channel | n | omega_c (rad/s) | K continuous | K discrete | omega_o (rad/s) | "
        "l continuous | L discrete | exp(-omega_c h), exp(-omega_o h) | pole check ESO / "
        "loop | gain range |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *_channel_rows(t),
        "",
        "Observer-bandwidth trade-off, k = omega_o / omega_c in both channels (position / "
        "yaw): gain range as above; noise: stationary RMS of the output error per unit RMS of "
        "white noise on the measured output, and RMS of the cyclic a1s and of the tail "
        "collective theta_T per 1 mm and 1 mrad RMS of such noise, in the sampled nominal "
        "loop at hover.",
        "",
        "| k | omega_o (rad/s) | gain range | output noise gain | a1s / theta_T (deg) |",
        "|---|---|---|---|---|",
        *noise_rows(),
        "",
        "Input gain on the truth model: at its hover trim the collective theta_M makes the "
        "design model's Eq. (30) thrust (which T_M follows) differ from the rotor's; the "
        "moment columns of B (Eq. 18) scale with T_M, so the chains' true over assumed input "
        "gain is their ratio, to set against the gain range above.",
        "",
        "| rotor | trim theta_M (rad) | Eq. (30) thrust (N) | rotor thrust (N) | ratio |",
        "|---|---|---|---|---|",
        *thrust_belief_rows(),
    ]
    return "\n".join(lines)


def record(doc: Path) -> None:
    """Write :func:`design_report` with its stamp line into the block "baseline: adrc"."""
    from heliafc.support.text import stamp_line, update_block

    update_block(doc, "baseline: adrc", stamp_line(RECORD_COMMAND) + "\n\n" + design_report())
