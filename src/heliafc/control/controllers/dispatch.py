"""The compiled dispatch over the registered controllers, selected by the carrier's type.

The kernel calls only these three functions. A controller's parameters reach
them in its carrier (:mod:`heliafc.control.controllers.codes`); numba types
the call by the carrier and compiles only that controller's branch, so a run
compiles (and caches) the kernel with its own controller only. With
``NUMBA_DISABLE_JIT=1`` the same branches run as plain Python.

Signatures (every controller's compiled functions follow them):

- ``controller_update(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc,
  u_applied, u_cmd, work, B, work45) -> ok``: one sample of period ``h``:
  write ``u_cmd``, advance ``xc``;
- ``controller_output(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd,
  dxc, work, B, work45) -> ok``: continuous form, output ``u_cmd`` and the
  part of ``xc'`` that does not need the measured accelerations;
- ``controller_measure(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied,
  dxc, work)``: continuous form, the part of ``xc'`` that does.

``ctrl.cp`` is the controller's parameter vector. ``ok`` False ends the run
as singular (the control law has no solution). ``Pc`` is the design model's
parameter vector, ``work`` has
:data:`~heliafc.control.controllers.interface.WORK_SIZE` floats, ``B`` is a
(4, 4) and ``work45`` a (4, 5) scratch. A new controller adds one branch to
:func:`_update_impl` (and to the continuous ones if it has that form).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba.extending import overload

from heliafc.control.controllers.adrc import adrc_update
from heliafc.control.controllers.codes import (
    ADRC,
    AFC_HINF,
    CODE_OF,
    HINF,
    HINF_I,
    INDI,
    LQR,
    PID,
    TRIM,
)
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

Impl = Callable[..., Any]


def _update_impl(code: int) -> Impl:
    """``controller_update`` of the controller ``code``."""
    # fmt: off
    if code == HINF:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return hinf_update(h, x, R, phi, theta, psi, ref, Pc, ctrl.cp, xc, u_cmd, work, B, work45)
    elif code == AFC_HINF:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return afc_hinf_update(h, x, R, phi, theta, psi, acc, ref, Pc, ctrl.cp, xc, u_applied, u_cmd, work, B, work45)
    elif code == TRIM:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return trim_output(x, phi, theta, psi, ref, Pc, ctrl.cp, u_cmd)
    elif code == INDI:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return indi_update(h, x, R, phi, theta, psi, acc, ref, Pc, ctrl.cp, xc, u_applied, u_cmd, work, B, work45)
    elif code == ADRC:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return adrc_update(h, x, R, phi, theta, psi, ref, Pc, ctrl.cp, xc, u_applied, u_cmd, work, B, work45)
    elif code == PID:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return pid_update(h, x, R, psi, ref, Pc, ctrl.cp, xc, u_applied, u_cmd, work)
    elif code == HINF_I:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return hinf_i_update(h, x, R, phi, theta, psi, ref, Pc, ctrl.cp, xc, u_cmd, work, B, work45)
    elif code == LQR:
        def impl(ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45):
            return lqr_update(x, phi, theta, psi, ref, ctrl.cp, u_cmd, work)
    else:
        raise ValueError(f"no compiled update for controller code {code}")
    # fmt: on
    return impl


def _output_impl(code: int) -> Impl:
    """``controller_output`` of the controller ``code`` (False: no continuous form)."""
    # fmt: off
    if code == HINF:
        def impl(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45):
            return hinf_output(False, x, R, phi, theta, psi, ref, Pc, ctrl.cp, xc, u_cmd, dxc, work, B, work45)
    elif code == AFC_HINF:
        def impl(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45):
            return hinf_output(True, x, R, phi, theta, psi, ref, Pc, ctrl.cp, xc, u_cmd, dxc, work, B, work45)
    elif code == TRIM:
        def impl(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45):
            return trim_output(x, phi, theta, psi, ref, Pc, ctrl.cp, u_cmd)
    else:
        def impl(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45):
            return False
    # fmt: on
    return impl


def _measure_impl(code: int) -> Impl:
    """``controller_measure`` of the controller ``code`` (nothing for most)."""
    # fmt: off
    if code == AFC_HINF:
        def impl(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied, dxc, work):
            hinf_prefilter_rhs(x, R, phi, theta, acc, Pc, ctrl.cp, xc, u_applied, dxc, work)
    else:
        def impl(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied, dxc, work):
            return None
    # fmt: on
    return impl


def controller_update(
    ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45
):
    """One sample of the controller carried by ``ctrl`` (sampled mode)."""
    return _update_impl(CODE_OF[type(ctrl)])(
        ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45
    )


def controller_output(ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45):
    """Continuous form of the controller carried by ``ctrl``: output and the derivative
    part without the accelerations."""
    return _output_impl(CODE_OF[type(ctrl)])(
        ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45
    )


def controller_measure(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied, dxc, work):
    """Continuous form of the controller carried by ``ctrl``: the derivative part fed by
    the accelerations."""
    _measure_impl(CODE_OF[type(ctrl)])(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied, dxc, work)


def _code(ctrl: Any) -> int:
    """The code of a carrier's numba type."""
    return CODE_OF[ctrl.instance_class]


@overload(controller_update, inline="always")
def _controller_update_typed(
    ctrl, t, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u_applied, u_cmd, work, B, work45
):
    return _update_impl(_code(ctrl))


@overload(controller_output, inline="always")
def _controller_output_typed(
    ctrl, t, x, R, phi, theta, psi, ref, Pc, xc, u_cmd, dxc, work, B, work45
):
    return _output_impl(_code(ctrl))


@overload(controller_measure, inline="always")
def _controller_measure_typed(ctrl, t, x, R, phi, theta, acc, Pc, xc, u_applied, dxc, work):
    return _measure_impl(_code(ctrl))
