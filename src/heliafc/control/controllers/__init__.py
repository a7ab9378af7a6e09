"""Controllers as components: the registry of built-in controllers.

Each controller is a module of this package with a Python ``build``
function and compiled update functions (the interface of
:mod:`heliafc.control.controllers.interface`), registered below with its
dispatch code (:mod:`heliafc.control.controllers.codes`). Controllers
written in Python (any object with ``reset`` and ``update``) need no
registration: pass them to :func:`heliafc.sim.simulate.simulate`.
"""

from __future__ import annotations

from heliafc.control.controllers import codes
from heliafc.control.controllers.adrc import adrc_build
from heliafc.control.controllers.hinf_build import hinf_build
from heliafc.control.controllers.hinf_i import hinf_i_build
from heliafc.control.controllers.indi import indi_build
from heliafc.control.controllers.interface import (
    WORK_SIZE,
    ControllerData,
    ControllerSetup,
    ControllerSpec,
)
from heliafc.control.controllers.lqr import lqr_build
from heliafc.control.controllers.pid import pid_build
from heliafc.control.controllers.trim import trim_build

__all__ = [
    "CONTROLLERS",
    "REGISTRY",
    "WORK_SIZE",
    "ControllerData",
    "ControllerSetup",
    "ControllerSpec",
    "controller_spec",
]

REGISTRY: dict[str, ControllerSpec] = {
    spec.name: spec
    for spec in (
        ControllerSpec(
            "trim",
            codes.TRIM,
            "hover trim held open loop plus a PD attitude hold (a placeholder)",
            trim_build,
            continuous=True,
        ),
        ControllerSpec(
            "hinf",
            codes.HINF,
            "H-infinity state feedback on the feedback-linearized plant, Eq. (19), (66)-(67)",
            lambda s: hinf_build(s, afc=False),
            continuous=True,
        ),
        ControllerSpec(
            "afc_hinf",
            codes.AFC_HINF,
            "H-infinity plus acceleration feedback, Eq. (59), (63), (68)",
            lambda s: hinf_build(s, afc=True),
            continuous=True,
            needs_accel=True,
        ),
        ControllerSpec(
            "hinf_i",
            codes.HINF_I,
            "H-infinity state feedback with integral action on the position and yaw errors",
            hinf_i_build,
        ),
        ControllerSpec(
            "indi",
            codes.INDI,
            "incremental nonlinear dynamic inversion on the measured accelerations",
            indi_build,
            needs_accel=True,
        ),
        ControllerSpec(
            "adrc",
            codes.ADRC,
            "linear ADRC: extended state observers on the feedback-linearized chains (Eq. 19)",
            adrc_build,
        ),
        ControllerSpec(
            "pid",
            codes.PID,
            "cascaded PID of flight firmware: position, velocity, attitude and rate loops",
            pid_build,
        ),
        ControllerSpec(
            "lqr",
            codes.LQR,
            "LQR on the hover linearization of the design model (no integral action)",
            lqr_build,
        ),
    )
}
if len({s.code for s in REGISTRY.values()}) != len(REGISTRY):
    raise RuntimeError("two registered controllers share a dispatch code")

#: Names of the registered controllers, in registration order.
CONTROLLERS: tuple[str, ...] = tuple(REGISTRY)


def controller_spec(name: str) -> ControllerSpec:
    """The registered controller ``name``; ValueError listing the allowed names otherwise."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise ValueError(
            f"unknown controller {name!r} (allowed: {', '.join(CONTROLLERS)})"
        ) from None
