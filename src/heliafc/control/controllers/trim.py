"""``trim``: the hover trim held open loop plus a PD attitude hold through Eq. (31).

A placeholder that exercises the loop (and the truth model's trim, which it
holds): no position control. Parameters ``cp`` = [u_trim (4)], the hover
trim inputs of the simulated helicopter; no state.
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit_inline
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.model.layout import P_IXX, P_IYY, P_IZZ, S_L1, S_M1, S_N2, S_TT1, X_OMEGA

__all__ = ["trim_build", "trim_output"]

# PD attitude hold: natural frequency (rad/s), damping.
_TRIM_WN, _TRIM_ZETA = 6.0, 0.8


@jit_inline
def trim_output(
    x: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    u_cmd: np.ndarray,
) -> bool:
    """Trim inputs plus PD moments mapped by the design constants of Eq. (30)."""
    w = x[X_OMEGA : X_OMEGA + 3]
    wn2, c = _TRIM_WN * _TRIM_WN, 2.0 * _TRIM_ZETA * _TRIM_WN
    L = -Pc[P_IXX] * (wn2 * phi + c * w[0])
    M = -Pc[P_IYY] * (wn2 * theta + c * w[1])
    N = -Pc[P_IZZ] * (wn2 * wrap_angle(psi - ref[3]) + c * w[2])
    u_cmd[0] = cp[0] + M / Pc[S_M1]
    u_cmd[1] = cp[1] + L / Pc[S_L1]
    u_cmd[2] = cp[2]
    u_cmd[3] = cp[3] + N / (Pc[S_N2] * Pc[S_TT1])
    return True


def trim_build(setup: ControllerSetup) -> ControllerData:
    """The truth model's hover trim (:func:`heliafc.model.trim.hover_trim`)."""
    from heliafc.model.trim import hover_trim

    cfg = setup.config
    u_trim = np.array(hover_trim(setup.helicopter, cfg.plant, cfg.rotor).inputs, dtype=float)
    return ControllerData(u_trim.copy(), np.zeros(0), u_trim.copy())
