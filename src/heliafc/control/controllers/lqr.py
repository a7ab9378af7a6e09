"""``lqr``: LQR state feedback on the hover linearization of the design model, no integral action.

``u = u_hover - K (xi - xi_ref)`` with the Euler-angle state ``xi`` of
:mod:`heliafc.control.hover_linearization` and ``K`` from
:mod:`heliafc.control.lqr_design` (docs/baselines.md). The reference state
is the set-point position and yaw with the reference velocity and yaw rate
as feed-forward (zero for a fixed set-point); attitude and the other rates
are regulated to zero. Position and velocity errors are taken in the heading
frame (NED rotated by the measured yaw), where the hover linearization does
not depend on the heading.

Parameters ``cp`` = [u_hover (4), K (4 x 12, row-major)]; no state. The gain
is data (``data/tunings/lqr.toml``), written by
``python -m heliafc.control.controllers.lqr_tuning --write``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from heliafc import _trig
from heliafc._jit import jit_inline
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.controllers.tuning import load_tuning, tuning_path
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.model.layout import X_OMEGA

__all__ = ["GAIN_ROWS", "design_report", "lqr_build", "lqr_update", "read_gain"]

NAME = "lqr"
#: Tuning fields of the gain's rows, one per input.
GAIN_ROWS = ("K_a1s", "K_b1s", "K_theta_M", "K_theta_T")
_C_K = 4

F12 = tuple[float, float, float, float, float, float, float, float, float, float, float, float]


@jit_inline
def _input(cp: np.ndarray, i: int, d: F12) -> float:
    """Input ``i``: u_hover_i - sum_j K[i, j] d[j], term by term in order."""
    o = _C_K + 12 * i
    return (
        cp[i]
        - cp[o] * d[0]
        - cp[o + 1] * d[1]
        - cp[o + 2] * d[2]
        - cp[o + 3] * d[3]
        - cp[o + 4] * d[4]
        - cp[o + 5] * d[5]
        - cp[o + 6] * d[6]
        - cp[o + 7] * d[7]
        - cp[o + 8] * d[8]
        - cp[o + 9] * d[9]
        - cp[o + 10] * d[10]
        - cp[o + 11] * d[11]
    )


@jit_inline
def lqr_update(
    x: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    cp: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
) -> bool:
    """One sample of ``lqr``: u = u_hover - K (xi - xi_ref) (``work`` is not used)."""
    c, s = _trig.cos(psi), _trig.sin(psi)
    ex, ey = x[0] - ref[0], x[1] - ref[1]
    evx, evy = x[3] - ref[4], x[4] - ref[5]  # reference velocity as feed-forward
    d = (
        c * ex + s * ey,  # heading frame
        -s * ex + c * ey,
        x[2] - ref[2],
        c * evx + s * evy,
        -s * evx + c * evy,
        x[5] - ref[6],
        phi,
        theta,
        wrap_angle(psi - ref[3]),
        x[X_OMEGA],
        x[X_OMEGA + 1],
        x[X_OMEGA + 2] - ref[7],  # r ~ psi' at level attitude
    )
    for i in range(4):
        u_cmd[i] = _input(cp, i, d)
    return True


# ---------------------------------------------------------------------------
# Tuning (Python)


def read_gain(data: dict[str, Any], path: Path) -> np.ndarray:
    """K (4, 12) of a tuning's values; ValueError naming the file and field otherwise."""
    rows = []
    for key in GAIN_ROWS:
        v = data[key]
        if (
            not isinstance(v, list)
            or len(v) != 12
            or not all(isinstance(a, int | float) for a in v)
        ):
            raise ValueError(f"{path}: field '{key}' must be a list of 12 numbers")
        rows.append([float(a) for a in v])
    return np.asarray(rows, dtype=float)


def lqr_build(setup: ControllerSetup) -> ControllerData:
    """Parameters of ``lqr`` from its tuning file and the design model's hover inputs."""
    cfg = setup.config
    K = read_gain(load_tuning(cfg, NAME, required=GAIN_ROWS), tuning_path(cfg, NAME))
    cp = np.concatenate([setup.hover_inputs, K.ravel()])
    return ControllerData(cp, np.zeros(0), setup.hover_inputs.copy())


def design_report() -> str:
    """Markdown report of the shipped tuning (:mod:`heliafc.control.controllers.lqr_tuning`)."""
    from heliafc.control.controllers.lqr_tuning import design_report as report

    return report()
