"""The compiled dispatch over the registered controllers: one branch per controller.

The kernel calls only these three functions; a new controller adds its
branch here (one line each) and its :class:`ControllerSpec` in
:mod:`heliafc.control.controllers`. The codes are compile-time constants,
so numba folds the dispatch and inlines the controller's functions.

Signatures (every controller's compiled functions follow them):

- ``controller_update(code, t, h, x, R, phi, theta, psi, acc, ref, Pc, cp,
  xc, u_applied, u_cmd, work, B, work45) -> ok``: one sample of period
  ``h``: write ``u_cmd``, advance ``xc``;
- ``controller_output(code, t, x, R, phi, theta, psi, ref, Pc, cp, xc,
  u_cmd, dxc, work, B, work45) -> ok``: continuous form, output ``u_cmd``
  and the part of ``xc'`` that does not need the measured accelerations;
- ``controller_measure(code, t, x, R, phi, theta, acc, Pc, cp, xc,
  u_applied, dxc, work)``: continuous form, the part of ``xc'`` that does.

``ok`` False ends the run as singular (the control law has no solution).
``Pc`` is the design model's parameter vector, ``work`` has
:data:`~heliafc.control.controllers.interface.WORK_SIZE` floats, ``B`` is a
(4, 4) and ``work45`` a (4, 5) scratch.
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.adrc import adrc_update
from heliafc.control.controllers.codes import ADRC, AFC_HINF, HINF, HINF_I, INDI, LQR, PID, TRIM
from heliafc.control.controllers.hinf import (
    afc_hinf_update,
    hinf_output,
    hinf_prefilter_rhs,
    hinf_update,
)
from heliafc.control.controllers.hinf_i import hinf_i_update
from heliafc.control.controllers.indi import indi_update
from heliafc.control.controllers.lqr import lqr_update
from heliafc.control.controllers.pid import pid_update
from heliafc.control.controllers.trim import trim_output

__all__ = ["controller_measure", "controller_output", "controller_update"]


@jit_inline
def controller_update(
    code: int,
    t: float,
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    acc: np.ndarray,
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
    """One sample of the controller ``code`` (sampled mode)."""
    if code == HINF:
        return hinf_update(h, x, R, phi, theta, psi, ref, Pc, cp, xc, u_cmd, work, B, work45)
    if code == AFC_HINF:
        return afc_hinf_update(
            h, x, R, phi, theta, psi, acc, ref, Pc, cp, xc, u_applied, u_cmd, work, B, work45
        )
    if code == TRIM:
        return trim_output(x, phi, theta, psi, ref, Pc, cp, u_cmd)
    if code == INDI:
        return indi_update(
            h, x, R, phi, theta, psi, acc, ref, Pc, cp, xc, u_applied, u_cmd, work, B, work45
        )
    if code == ADRC:
        return adrc_update(
            h, x, R, phi, theta, psi, ref, Pc, cp, xc, u_applied, u_cmd, work, B, work45
        )
    if code == PID:
        return pid_update(h, x, R, psi, ref, Pc, cp, xc, u_applied, u_cmd, work)
    if code == HINF_I:
        return hinf_i_update(h, x, R, phi, theta, psi, ref, Pc, cp, xc, u_cmd, work, B, work45)
    if code == LQR:
        return lqr_update(x, phi, theta, psi, ref, cp, u_cmd, work)
    return False


@jit
def controller_output(
    code: int,
    t: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_cmd: np.ndarray,
    dxc: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """Continuous form of the controller ``code``: output and measurement-free derivative."""
    if code == HINF:
        return hinf_output(
            False, x, R, phi, theta, psi, ref, Pc, cp, xc, u_cmd, dxc, work, B, work45
        )
    if code == AFC_HINF:
        return hinf_output(
            True, x, R, phi, theta, psi, ref, Pc, cp, xc, u_cmd, dxc, work, B, work45
        )
    if code == TRIM:
        return trim_output(x, phi, theta, psi, ref, Pc, cp, u_cmd)
    return False


@jit
def controller_measure(
    code: int,
    t: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    acc: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    dxc: np.ndarray,
    work: np.ndarray,
) -> None:
    """Continuous form of the controller ``code``: the derivative part fed by ``acc``."""
    if code == AFC_HINF:
        hinf_prefilter_rhs(x, R, phi, theta, acc, Pc, cp, xc, u_applied, dxc, work)
