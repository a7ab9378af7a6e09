"""Tuning of ``hinf_i``: the LMI design, the tuning file, the design report.

``python -m heliafc.control.controllers.hinf_i_tuning [--write [PATH]]`` runs
the design of :mod:`heliafc.control.hinf_integral` at the fairness rule's
bandwidths, writes the tuning (default: the shipped
``data/tunings/hinf_i.toml``) and prints :func:`design_report`.
"""

from __future__ import annotations

import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from heliafc.control import hinf, hinf_integral
from heliafc.control.controllers.hinf_i import NAME, read_tuning
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.control.hinf_integral import IntegralDesign
from heliafc.support.files import write_text

__all__ = ["design", "design_report", "main", "tuning_text", "write_tuning"]


def design() -> tuple[IntegralDesign, IntegralDesign]:
    """The (position, yaw) integral designs at the fairness rule's bandwidths (LMI solves)."""
    bw_pos, bw_yaw = paper_bandwidths()
    return (
        hinf_integral.design_channel(hinf.position_channel(), bw_pos, gamma=1.0),
        hinf_integral.design_channel(hinf.yaw_channel(), bw_yaw, gamma=1.0),
    )


def _floats(v: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(a)) for a in v) + "]"


def tuning_text() -> str:
    """The TOML text of the shipped tuning (runs the design)."""
    pos, yaw = design()
    return "\n".join(
        [
            "# hinf_i: H-infinity state feedback with integral action (docs/baselines.md).",
            "# Written by `python -m heliafc.control.controllers.hinf_i_tuning --write`:",
            "# LMI (55) on the channels augmented with the integral of the error, gamma 1,",
            "# objective peak, the shift (decay rate) chosen so that the slowest closed-loop",
            "# pole magnitude equals the paper's gains' (docs/baselines.md, tuning rule).",
            f"gamma = {pos.gamma!r}",
            f"position_bandwidth = {pos.target!r}  # rad/s, target",
            f"yaw_bandwidth = {yaw.target!r}  # rad/s, target",
            f"position_decay = {pos.alpha!r}  # shift of LMI (55), 1/s",
            f"yaw_decay = {yaw.alpha!r}",
            "# per axis: v1 = kron(k, I3) [zeta, e1, e1', e3, e4], v2 = k [zeta, e2, e2']",
            f"position_gain = {_floats(pos.k_axis)}",
            f"yaw_gain = {_floats(yaw.k_axis)}",
            "# conditional integration under the limits (75): 'conditional' or 'none'",
            'anti_windup = "conditional"',
            "",
        ]
    )


def write_tuning(path: Path | None = None) -> Path:
    """Run the design and write the tuning file (default: the shipped one)."""
    out = shipped_tuning_path(NAME) if path is None else path
    write_text(out, tuning_text())
    return out


def design_report() -> str:
    """Markdown report of the shipped tuning: gains, poles, Theorem 1 by the verifier."""
    path = shipped_tuning_path(NAME)
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    kp, ky, aw = read_tuning(data, path)
    targets = paper_bandwidths()
    lines = ["```"]
    for base, k, target, decay in (
        (hinf.position_channel(), kp, targets[0], data["position_decay"]),
        (hinf.yaw_channel(), ky, targets[1], data["yaw_decay"]),
    ):
        ch = hinf_integral.augmented_channel(base)
        K = hinf_integral.axis_gain(ch, k)
        v = hinf.verify(ch, K, float(data["gamma"]))
        lines.append(hinf.format_report(v, nbar=ch.nbar))
        lines.append(
            f"  LMI (55) shift (decay rate) {decay:.6g}, sigma_alpha {np.sqrt(2 * decay - 1):.6g}"
            f" (true sigma {base.sigma:.6g}, shift {base.shift:g})"
        )
        lines.append(
            f"  slowest |pole| {hinf_integral.slowest_pole(ch, K):.6g} rad/s, target "
            f"(paper's gains) {target:.6g} rad/s"
        )
        dc = np.max(np.abs(hinf.dc_gain(ch, K)))
        lines.append(f"  DC error per unit Delta (Eq. 56, v~ = 0): max |.| = {dc:.3g}")
    lines.append(f"anti_windup = {aw}")
    lines.append("```")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m heliafc.control.controllers.hinf_i_tuning [--write [PATH]] [--report]``."""
    from heliafc.control.controllers.tuning import tuning_cli

    prog = "python -m heliafc.control.controllers.hinf_i_tuning"
    return tuning_cli("hinf_i", prog, write_tuning, design_report, argv)


if __name__ == "__main__":
    sys.exit(main())
