"""``adrc``: linear active disturbance rejection on the feedback-linearized channels.

The feedback linearization (19) with the dynamic extension (14) turns each
position axis into ``e1^(4) = v + f`` and yaw into ``e2'' = v + f``; ``f`` lumps
every disturbance and model error (the Delta terms of Eq. 32-33, which the AFC
controller measures with accelerometers). Here an extended state observer (ESO)
per channel estimates the chain states and ``f`` from the measured output (the
position or yaw error) and the input ``v`` alone, and ``v = -K z - f^``: the
observer counterpart of the acceleration feedback, with no accelerometer (``acc``
is not read). Design and tuning: :mod:`heliafc.control.controllers.adrc_design`,
docs/baselines.md ("adrc: linear active disturbance rejection").

Per sample, with the discrete current-form ESO of the design module: (1) the last
prediction is corrected for the ``v`` the *applied* inputs gave (``eso_input =
"applied"``): where the limits of Eq. (75) clipped an input, the moment deficit
(Eq. 30) mapped by B of Eq. (18), times ``bd``; (2) the measurement correction
``z = z^- + L (y - z^-_1)``; (3) ``v = -K z - f^``; (4) Eq. (19), (31) by
:func:`~heliafc.control.controllers.hinf.fl_law` with zero state gain and
``v~ = v``; (5) the prediction ``z^- = Ad z + bd v`` for the next sample.

State ``xc`` = [T_M, T_M', ESO predictions x, y, z (5 each: e1, e1', e1'', e1''',
f), yaw (3: e2, e2', f), started (1), u_cmd of the last sample (4), the moment
columns of B at the last sample (8)]. Parameters ``cp``: the zero gain block read
by ``fl_law`` (40), K position (4), K yaw (2), then per channel (position,
yaw) Ad (row-major), bd, L, and the use of the applied input (1).

References
----------
Gao (2003); Han (2009); Miklosovic, Radke and Gao (2006); He and Han (2010),
Eq. (14)-(19), (31)-(34).
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import numpy as np

from heliafc._jit import jit_inline, jit_unmanaged
from heliafc.control.controllers.hinf import C_K2, fl_law, put_inputs, thrust_update, trig
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.feedback_linearization import error_states_s, wrap_angle
from heliafc.model.loads import design_loads4
from heliafc.model.rigid_body import rot_tuple

if TYPE_CHECKING:
    from heliafc.control.controllers.adrc_design import AdrcTuning

__all__ = ["adrc_build", "adrc_parameters", "adrc_update", "main"]

# Offsets in ``cp`` (C_K2 + 2: after the zero gain block of fl_law).
C_KP = C_K2 + 2
C_KY = C_KP + 4
C_ADP = C_KY + 2
C_BDP = C_ADP + 25
C_LP = C_BDP + 5
C_ADY = C_LP + 5
C_BDY = C_ADY + 9
C_LY = C_BDY + 3
C_APPLIED = C_LY + 3
N_CP = C_APPLIED + 1
# Offsets in ``xc``.
X_ZP, X_ZY, X_STARTED, X_UPREV, X_BM = 2, 17, 20, 21, 25
N_XC = X_BM + 8
# Scratch ``work`` offset of the ESO prediction (5).
_W_Z = 0


@jit_inline
def _predict(cp: np.ndarray, o_ad: int, o_bd: int, m: int, xc: np.ndarray, oz: int, v: float,
             work: np.ndarray) -> None:  # fmt: skip
    """z <- Ad z + bd v, z = xc[oz : oz + m], with Ad (m x m) at ``o_ad`` and bd (m) at
    ``o_bd`` in ``cp`` (``work`` holds the new z meanwhile)."""
    for i in range(m):
        s = cp[o_bd + i] * v
        for j in range(m):
            s += cp[o_ad + m * i + j] * xc[oz + j]
        work[_W_Z + i] = s
    for i in range(m):
        xc[oz + i] = work[_W_Z + i]


@jit_unmanaged
def _applied_correction(
    Pc: np.ndarray, cp: np.ndarray, xc: np.ndarray, u_applied: np.ndarray
) -> None:
    """Correct the last prediction for the v the applied inputs gave (Eq. 30, B of Eq. 18)."""
    la = design_loads4(Pc, u_applied[0], u_applied[1], u_applied[2], u_applied[3])
    lc = design_loads4(Pc, xc[X_UPREV], xc[X_UPREV + 1], xc[X_UPREV + 2], xc[X_UPREV + 3])
    dL, dM, dN = la[1] - lc[1], la[2] - lc[2], la[3] - lc[3]
    for i in range(3):
        dv = xc[X_BM + i] * dL + xc[X_BM + 3 + i] * dM  # B[i, 1] L + B[i, 2] M (B[i, 3] = 0)
        for j in range(5):
            xc[X_ZP + 5 * i + j] += cp[C_BDP + j] * dv
    dv = xc[X_BM + 6] * dM + xc[X_BM + 7] * dN  # B[3, 2] M + B[3, 3] N
    for j in range(3):
        xc[X_ZY + j] += cp[C_BDY + j] * dv


@jit_inline
def _start_chain(xc: np.ndarray, o: int, e: float, ed: float, edd: float, eddd: float) -> None:
    """ESO of one position axis at the measured chain state, f^ = 0."""
    xc[o] = e
    xc[o + 1] = ed
    xc[o + 2] = edd
    xc[o + 3] = eddd
    xc[o + 4] = 0.0


@jit_inline
def _position_channel(cp: np.ndarray, xc: np.ndarray, o: int, e: float) -> float:
    """Correct the ESO of one position axis (state at ``o`` in ``xc``) by the measured
    error ``e``; returns its v = -K z - f^."""
    innovation = e - xc[o]  # measured e1 minus its prediction
    for j in range(5):
        xc[o + j] += cp[C_LP + j] * innovation
    s = xc[o + 4]
    for j in range(4):
        s += cp[C_KP + j] * xc[o + j]
    return -s


@jit_inline
def adrc_update(
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """One sample of ``adrc``; False when Eq. (19) is singular."""
    sph, cph, cth, tth = trig(phi, theta)
    if xc[X_STARTED] == 0.0:  # the ESO starts at the measured chain state, f^ = 0
        e = error_states_s(Pc, x, rot_tuple(R), sph, cph, cth, psi, xc[0], xc[1], ref)
        _start_chain(xc, X_ZP, e[0], e[3], e[6], e[9])
        _start_chain(xc, X_ZP + 5, e[1], e[4], e[7], e[10])
        _start_chain(xc, X_ZP + 10, e[2], e[5], e[8], e[11])
        xc[X_ZY] = e[12]
        xc[X_ZY + 1] = e[13]
        xc[X_ZY + 2] = 0.0
        xc[X_STARTED] = 1.0
    elif cp[C_APPLIED] != 0.0:
        for i in range(4):
            if u_applied[i] != xc[X_UPREV + i]:
                _applied_correction(Pc, cp, xc, u_applied)
                break
    v0 = _position_channel(cp, xc, X_ZP, x[0] - ref[0])
    v1 = _position_channel(cp, xc, X_ZP + 5, x[1] - ref[1])
    v2 = _position_channel(cp, xc, X_ZP + 10, x[2] - ref[2])
    innovation = wrap_angle(wrap_angle(psi - ref[3]) - xc[X_ZY])  # e2 about its prediction
    for j in range(3):
        xc[X_ZY + j] += cp[C_LY + j] * innovation
    xc[X_ZY] = wrap_angle(xc[X_ZY])
    v3 = -(cp[C_KY] * xc[X_ZY] + cp[C_KY + 1] * xc[X_ZY + 1] + xc[X_ZY + 2])
    solved, TMdd, u, bm = fl_law(
        Pc, x, rot_tuple(R), sph, cph, cth, tth, psi, xc[0], xc[1], v0, v1, v2, v3, ref, cp
    )
    if not solved or not put_inputs(u, u_cmd):
        return False
    _predict(cp, C_ADP, C_BDP, 5, xc, X_ZP, v0, work)
    _predict(cp, C_ADP, C_BDP, 5, xc, X_ZP + 5, v1, work)
    _predict(cp, C_ADP, C_BDP, 5, xc, X_ZP + 10, v2, work)
    _predict(cp, C_ADY, C_BDY, 3, xc, X_ZY, v3, work)
    for i in range(4):
        xc[X_UPREV + i] = u_cmd[i]
    for i in range(8):
        xc[X_BM + i] = bm[i]
    thrust_update(h, TMdd, xc)  # dynamic extension (14), T_M'' held
    return True


# ---------------------------------------------------------------------------
# Build (Python)


def adrc_parameters(tuning: AdrcTuning, period: float) -> np.ndarray:
    """The parameter vector ``cp`` of ``tuning`` at the sample ``period``, s."""
    from heliafc.control.controllers.adrc_design import (
        POSITION_ORDER,
        YAW_ORDER,
        chain_discrete,
        discrete_gains,
    )

    cp = np.zeros(N_CP)
    for n, wc, wo, o_k, o_ad, o_bd, o_l in (
        (
            POSITION_ORDER,
            tuning.omega_c_position,
            tuning.omega_o_position,
            C_KP,
            C_ADP,
            C_BDP,
            C_LP,
        ),
        (YAW_ORDER, tuning.omega_c_yaw, tuning.omega_o_yaw, C_KY, C_ADY, C_BDY, C_LY),
    ):
        Ad, bd = chain_discrete(n, period)
        K, L = discrete_gains(n, wc, wo, period)
        cp[o_k : o_k + n] = K
        cp[o_ad:o_bd] = Ad.ravel()
        cp[o_bd:o_l] = bd
        cp[o_l : o_l + n + 1] = L
    cp[C_APPLIED] = 1.0 if tuning.eso_input == "applied" else 0.0
    return cp


def adrc_build(setup: ControllerSetup) -> ControllerData:
    """Parameters and initial state of ``adrc`` from its tuning file (sampled mode only)."""
    from heliafc.control.controllers.adrc_design import AdrcTuning
    from heliafc.control.controllers.tuning import load_tuning, tuning_path

    if setup.control_period is None:
        raise ValueError("controller 'adrc' has no continuous form: give a control_rate")
    data = load_tuning(setup.config, "adrc", AdrcTuning.field_names())
    tuning = AdrcTuning.from_mapping(data, str(tuning_path(setup.config, "adrc")))
    xc = np.zeros(N_XC)
    xc[0] = setup.design.body.m * setup.design.g  # T_M starts at the hover thrust
    xc[X_UPREV : X_UPREV + 4] = setup.hover_inputs
    return ControllerData(
        adrc_parameters(tuning, setup.control_period), xc, setup.hover_inputs.copy()
    )


def main(argv: list[str] | None = None) -> int:
    """``python -m heliafc.control.controllers.adrc``: write the tuning file, print the design
    report (``python -m heliafc.experiments.adrc_tuning --record`` records it)."""
    from heliafc.control.controllers import adrc_design, adrc_report
    from heliafc.control.controllers.tuning import tuning_cli

    prog = "python -m heliafc.control.controllers.adrc"
    return tuning_cli("adrc", prog, adrc_design.write_tuning, adrc_report.design_report, argv)


if __name__ == "__main__":
    sys.exit(main())
