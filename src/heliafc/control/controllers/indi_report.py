"""The design report of ``indi`` (the block ``baseline: indi`` of docs/baselines.md,
written by ``python -m heliafc.experiments.compare.record``): gains, nominal poles,
attitude law, synchronisation filter, control effectiveness. The filter-cutoff
trade-off, which simulates, is :mod:`heliafc.experiments.indi_tuning`.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc.control.controllers.indi_design import (
    ATTITUDE_FACTOR,
    FILTER_ZETA,
    IndiTuning,
    butterworth,
    control_effectiveness,
    design_tuning,
    filter_response,
    horizontal_poles,
    vertical_poles,
    yaw_poles,
)

__all__ = ["design_report"]

_RATES = (1000.0, 100.0)  # Hz, sample rates the report shows the filter at


def _fmt_poles(poles: np.ndarray) -> str:
    """Poles as 'a, b +/- c j', slowest first; imaginary parts below 1e-6 |p| dropped."""
    out = []
    for p in sorted(poles, key=lambda z: (abs(z), z.imag)):
        if abs(p.imag) <= 1e-6 * abs(p):
            out.append(f"{p.real:.4f}")
        elif p.imag > 0:
            out.append(f"{p.real:.4f} ± {p.imag:.4f}j")
    return ", ".join(out)


def design_report(tuning: IndiTuning | None = None) -> str:
    """Markdown: the bandwidths the rule reads, the gains, the nominal poles, the
    attitude law, the synchronisation filter and the control effectiveness."""
    from heliafc.control.controllers.tuning import paper_bandwidths
    from heliafc.model.layout import P_G, P_LIM_HI, P_M, S_TM1, S_TM2, pack_params
    from heliafc.params import load_helicopter

    t = design_tuning() if tuning is None else tuning
    wp, wy = paper_bandwidths()
    lines = [
        f"Bandwidths of the rule (paper's gains): position {wp:.4f} rad/s, yaw {wy:.4f} rad/s. "
        f"Poles placed: horizontal chain double at -w_p and double at -{ATTITUDE_FACTOR:g} w_p, "
        "vertical and yaw double at -w_p and -w_y.",
        "",
        "| gain | value |",
        "|---|---|",
    ]
    for name in IndiTuning.field_names():
        lines.append(f"| `{name}` | {getattr(t, name):.6g} |")
    lines += [
        "",
        "Nominal closed loops (exact inversion on the design model, linearized at hover):",
        "",
        "| loop | poles, rad/s | slowest pole magnitude | bandwidth of the rule |",
        "|---|---|---|---|",
    ]
    for name, poles, bw in (
        ("horizontal (x, y)", horizontal_poles(t), wp),
        ("vertical (z)", vertical_poles(t), wp),
        ("yaw", yaw_poles(t), wy),
    ):
        lines.append(f"| {name} | {_fmt_poles(poles)} | {np.min(np.abs(poles)):.4f} | {bw:.4f} |")
    att = np.roots([1.0, 2.0 * t.attitude_zeta * t.attitude_wn, t.attitude_wn**2])
    P = pack_params(load_helicopter("paper"))
    t_max = P[S_TM1] * P[P_LIM_HI + 2] + P[S_TM2]  # Eq. (30) at the upper collective limit
    lines += [
        "",
        f"Roll and pitch law: w_a = {t.attitude_wn:.4f} rad/s, zeta_a = {t.attitude_zeta:.4f} "
        f"(poles {_fmt_poles(att)}), {t.attitude_wn / wp:.2f} times the position bandwidth. "
        f"Tilt bound {math.degrees(t.max_tilt):.4g} deg: the thrust holding the weight there is "
        f"{1.0 / math.cos(t.max_tilt):.4g} m g; the paper's helicopter gives "
        f"{t_max / (P[P_M] * P[P_G]):.4g} m g at the upper collective limit (Eq. 30, 75).",
        "",
        f"Synchronisation filter: second-order Butterworth (zeta = {FILTER_ZETA:.4f}), cutoff "
        f"{t.filter_cutoff:g} rad/s, Tustin prewarped at the cutoff:",
        "",
        "| rate, Hz | b0, b1, b2 | a1, a2 | DC gain | gain at the cutoff, dB | phase at the cutoff, deg | white-noise std ratio |",
        "|---|---|---|---|---|---|---|",
    ]
    for rate in _RATES:
        h = 1.0 / rate
        b, a = butterworth(t.filter_cutoff, h)
        dc = filter_response(b, a, np.array([0.0]), h)[0].real
        hc = filter_response(b, a, np.array([t.filter_cutoff]), h)[0]
        ratio = math.sqrt(_white_noise_gain(b, a))
        lines.append(
            f"| {rate:g} | {b[0]:.6g}, {b[1]:.6g}, {b[2]:.6g} | {a[1]:.6g}, {a[2]:.6g} | "
            f"{dc:.6f} | {20 * math.log10(abs(hc)):.4f} | {math.degrees(np.angle(hc)):.4f} | "
            f"{ratio:.4f} |"
        )
    G = control_effectiveness(P)
    lines += [
        "",
        "Control effectiveness G of the paper's helicopter (Eq. 30, rows T_M (N) and body "
        "angular accelerations (rad/s^2), per rad of a1s, b1s, theta_M, theta_T); "
        f"condition number {np.linalg.cond(G):.2f}:",
        "",
        "| | a1s | b1s | theta_M | theta_T |",
        "|---|---|---|---|---|",
    ]
    for name, row in zip(("T_M", "p'", "q'", "r'"), G, strict=True):
        lines.append(f"| {name} | " + " | ".join(f"{v:.4g}" for v in row) + " |")
    return "\n".join(lines)


def _white_noise_gain(b: np.ndarray, a: np.ndarray, n: int = 200_000) -> float:
    """Sum of the squared impulse response: output over input variance for white noise."""
    from scipy import signal

    impulse = np.zeros(n)
    impulse[0] = 1.0
    return float(np.sum(signal.lfilter(b, a, impulse) ** 2))
