"""The design report of ``pid`` (the generated block "baseline: pid" of docs/baselines.md):
the gains the rule gives, the closed-loop poles of the hover model, and what the design
model leaves out, all computed."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np

from heliafc.control.controllers.pid_design import (
    ATTITUDE_FACTOR,
    DERIVATIVE_GAIN,
    FILTER_RATIO,
    INTEGRAL_RATIO,
    RATE_FACTOR,
    VELOCITY_FACTOR,
    PidTuning,
    design_tuning,
    horizontal_matrix,
    poles,
)

__all__ = ["RECORD_COMMAND", "design_report", "direct_force_check", "record"]

#: The command that writes the block (named in docs/baselines.md).
RECORD_COMMAND = "python -m heliafc.control.controllers.pid --record docs/baselines.md"


def _fmt_poles(p: np.ndarray) -> str:
    out = []
    for z in p:
        if abs(z.imag) < 1e-9:
            out.append(f"{z.real:.4g}")
        elif z.imag > 0:
            out.append(f"{z.real:.4g} +/- {z.imag:.4g}j")
    return ", ".join(out)


def direct_force_check(t: PidTuning) -> list[tuple[str, float, float]]:
    """Per horizontal axis: (axis, zero frequency, largest real part of the closed-loop
    poles) of the hover model with the force the cyclic tilt of the disc gives directly
    (Eq. 6, X = -T_M sin a1s, Y = -T_M sin b1s), which the design model (12) leaves out.

    At hover the commanded angular acceleration alpha needs the cyclic I alpha / S_M1 (or
    S_L1), whose force adds ``g k alpha`` to the acceleration along the axis, with ``k``
    = I_yy / S_M1 (x) or -I_xx / S_L1 (y): zeros at ``+/- j / sqrt(k)``.
    """
    from heliafc.params import load_helicopter

    heli = load_helicopter("paper")
    b, sa = heli.body, heli.simplified_aero
    out = []
    for axis, k in (("x", b.Iyy / sa.S_M1), ("y", -b.Ixx / sa.S_L1)):
        A = horizontal_matrix(t, heli.g)
        A[1] += heli.g * k * A[3]  # v' = g tau + g k alpha
        out.append((axis, 1.0 / float(np.sqrt(k)), float(np.max(np.linalg.eigvals(A).real))))
    return out


def design_report() -> str:
    """The Markdown report: the rule, the gains, the poles (computed)."""
    from heliafc.control.controllers.tuning import paper_bandwidths
    from heliafc.params import load_helicopter

    t = design_tuning()
    w_pos, w_yaw = paper_bandwidths()
    p = poles(t, load_helicopter("paper").g)
    gains = asdict(t)
    lines = [
        f"Rule: loop bandwidths in the ratios velocity / position = {VELOCITY_FACTOR:g}, "
        f"attitude / velocity = {ATTITUDE_FACTOR:g}, rate / attitude (and yaw rate / "
        f"heading) = {RATE_FACTOR:g}; Kp = the loop's bandwidth, Ki = bandwidth^2 / "
        f"{INTEGRAL_RATIO:g}, Kd = {DERIVATIVE_GAIN:g}, derivative filters at "
        f"{FILTER_RATIO:g} times the loop's bandwidth; one scale per channel so that the "
        f"slowest pole of the hover model is the paper's bandwidth ({w_pos:.4g} rad/s "
        f"position, {w_yaw:.4g} rad/s yaw). Beyond its linear range the position P is "
        f"square-root shaped at {t.position_accel_xy:.4g} m/s^2 horizontally and "
        f"{t.position_accel_z:.4g} m/s^2 vertically (the linearization, hence the poles, "
        f"unchanged). Tuning: `src/heliafc/data/tunings/pid.toml`.",
        "",
        "| loop | P | I | D | derivative cutoff (rad/s) | integrator limit |",
        "|---|---|---|---|---|---|",
        f"| position xy / z (1/s) | {t.position_p_xy:.4g} / {t.position_p_z:.4g} | | | | |",
    ]
    for loop, a, b, unit in (
        ("velocity", "xy", "z", "m/s^2"),
        ("rate", "rp", "yaw", "rad/s^2"),
    ):
        for ax in (a, b):
            limit = (
                f"{t.rate_i_limit_roll:.4g} / {t.rate_i_limit_pitch:.4g}"
                if ax == "rp"
                else f"{gains[f'{loop}_i_limit_{ax}']:.4g}"
            )
            lines.append(
                f"| {loop} {ax} | {gains[f'{loop}_p_{ax}']:.4g} | {gains[f'{loop}_i_{ax}']:.4g} | "
                f"{gains[f'{loop}_d_{ax}']:.4g} | {gains[f'{loop}_cutoff_{ax}']:.4g} | "
                f"{limit} {unit} |"
            )
        if loop == "velocity":
            lines.append(
                f"| attitude roll, pitch / yaw (1/s) | {t.attitude_p_rp:.4g} / "
                f"{t.attitude_p_yaw:.4g} | | | | |"
            )
    lines += [
        "",
        "| channel (hover model) | closed-loop poles (1/s) | slowest magnitude (rad/s) |",
        "|---|---|---|",
        *(
            f"| {name} | {_fmt_poles(v)} | {float(np.min(np.abs(v))):.6g} |"
            for name, v in p.items()
        ),
        "",
        "Left out by the design model: the force of the tilted disc (Eq. 6). With it the "
        "horizontal hover model gains lightly damped zeros, and its least damped poles move:",
        "",
        "| axis | zeros at +/- j (rad/s) | largest real part of the poles (1/s) |",
        "|---|---|---|",
        *(f"| {a} | {z:.4g} | {r:.3g} |" for a, z, r in direct_force_check(t)),
    ]
    return "\n".join(lines)


def record(doc: Path) -> None:
    """Write :func:`design_report` with its stamp line into the block "baseline: pid"."""
    from heliafc.support.text import stamp_line, update_block

    update_block(doc, "baseline: pid", stamp_line(RECORD_COMMAND) + "\n\n" + design_report())
