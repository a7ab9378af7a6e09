"""Tuning of ``lqr``: the design on the paper's helicopter, the tuning file, the design report.

``python -m heliafc.control.controllers.lqr_tuning [--write [PATH]]`` runs the
design of :mod:`heliafc.control.lqr_design` at the fairness rule's position
bandwidth, writes the tuning (default: the shipped
``data/tunings/lqr.toml``) and prints :func:`design_report`.
"""

from __future__ import annotations

import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from heliafc.control.controllers.lqr import GAIN_ROWS, NAME, read_gain
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.control.hover_linearization import STATE_LABELS, hover_linearization
from heliafc.control.lqr_design import LqrDesign, design_lqr, position_bandwidth, yaw_modes
from heliafc.params import load_helicopter
from heliafc.support.files import write_text

__all__ = ["design", "design_report", "main", "tuning_text", "write_tuning"]


def design() -> LqrDesign:
    """The LQR design on the paper's helicopter at the fairness rule's position bandwidth."""
    return design_lqr(load_helicopter("paper"), *paper_bandwidths())


def _floats(v: np.ndarray) -> str:
    return "[" + ", ".join(repr(float(a)) for a in v) + "]"


def tuning_text() -> str:
    """The TOML text of the shipped tuning (runs the design)."""
    d = design()
    lines = [
        "# lqr: LQR on the hover linearization of the design model (docs/baselines.md).",
        "# Written by `python -m heliafc.control.controllers.lqr_tuning --write`:",
        "# Bryson weights Q = diag(w / state_max^2) (w = rho on the position errors,",
        "# 1 elsewhere), R = diag(1 / input_max^2); state_max the scales of a 1 m, 0.1 rad",
        "# response at the paper's bandwidths, rho such that the slowest position-mode",
        "# pole magnitude equals the paper's position bandwidth (docs/baselines.md).",
        f"position_bandwidth = {d.bandwidth!r}  # rad/s, reached",
        f"rho = {d.rho!r}",
        "# x y z (m), vx vy vz (m/s), phi theta psi (rad), p q r (rad/s)",
        f"state_max = {_floats(d.state_max)}",
        "# a1s b1s theta_M theta_T (rad): half-widths of the ranges (75)",
        f"input_max = {_floats(d.u_max)}",
        "# u = u_hover - K (xi - xi_ref), one row per input, columns as state_max",
    ]
    lines += [f"{key} = {_floats(row)}" for key, row in zip(GAIN_ROWS, d.K, strict=True)]
    return "\n".join(lines) + "\n"


def write_tuning(path: Path | None = None) -> Path:
    """Run the design and write the tuning file (default: the shipped one)."""
    out = shipped_tuning_path(NAME) if path is None else path
    write_text(out, tuning_text())
    return out


def _poles(p: np.ndarray) -> str:
    out = []
    for z in sorted(p, key=lambda z: (abs(z), z.imag)):
        if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
            out.append(f"{z.real:.4g}")
        elif z.imag > 0:
            out.append(f"{z.real:.4g}±{z.imag:.4g}j")
    return ", ".join(out)


def design_report() -> str:
    """Markdown report of the shipped tuning: weight, gain, poles, DC errors."""
    path = shipped_tuning_path(NAME)
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    K = read_gain(data, path)
    A, B, E = hover_linearization(load_helicopter("paper"))
    Acl = A - B @ K
    lam, yaw = yaw_modes(Acl)
    dc = -np.linalg.solve(Acl, E)  # steady dxi per unit disturbance
    lines = ["```", f"rho (position-error weight) = {data['rho']:.6g}"]
    lines.append("K (rows a1s, b1s, theta_M, theta_T; columns " + " ".join(STATE_LABELS) + "):")
    lines += ["  " + " ".join(f"{v:10.4g}" for v in row) for row in K]
    lines.append(f"poles of the position modes: {_poles(lam[~yaw])}")
    lines.append(f"poles of the yaw modes:      {_poles(lam[yaw])}")
    lines.append(
        f"slowest |pole| of the position modes {position_bandwidth(Acl):.6g} rad/s, target "
        f"(paper's gains) {paper_bandwidths()[0]:.6g} rad/s; slowest yaw |pole| "
        f"{np.min(np.abs(lam[yaw])):.6g} rad/s (paper's {paper_bandwidths()[1]:.6g})"
    )
    lines.append(
        f"fastest |pole| {np.max(np.abs(lam)):.4g} rad/s (times the 1 ms sample period: "
        f"{1e-3 * np.max(np.abs(lam)):.3g})"
    )
    lines.append(
        "steady position error per unit force, -(A - B K)^-1 E (m/N, diagonal x y z): "
        + ", ".join(f"{dc[i, i]:.4g}" for i in range(3))
    )
    lines.append("steady yaw error per unit yaw moment (rad/(N m)): " + f"{dc[8, 5]:.4g}")
    lines.append("```")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m heliafc.control.controllers.lqr_tuning [--write [PATH]] [--report]``."""
    from heliafc.control.controllers.tuning import tuning_cli

    prog = "python -m heliafc.control.controllers.lqr_tuning"
    return tuning_cli("lqr", prog, write_tuning, design_report, argv)


if __name__ == "__main__":
    sys.exit(main())
