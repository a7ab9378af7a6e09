"""The controller component interface (docs/controllers.md).

A controller is data plus compiled functions:

- **parameters** ``cp``: a flat float64 vector with a layout of the
  controller's own (gains, filter matrices, tunings), built once per run by
  its Python ``build`` function;
- **state** ``xc``: a flat float64 vector (thrust states of the dynamic
  extension, prefilter or observer states, integrators), initialised by
  ``build`` and advanced by the compiled functions;
- **update** at each sample: from the measurement and the reference (with
  its derivatives) it writes the commanded inputs ``u_cmd`` =
  (a1s, b1s, theta_M, theta_T), rad, and advances ``xc`` over the sample
  period ``h``;
- optionally a **continuous form** for the continuous mode: an output
  ``u = h(xc, y)`` and a state derivative ``xc' = f(xc, y, a)``, integrated
  with the plant's state by RK4.

The compiled functions of every controller have the signatures of
:mod:`heliafc.control.controllers.dispatch`; the Python side is a
:class:`ControllerSpec` registered in :mod:`heliafc.control.controllers`.
Adding a controller is one module (its build function and compiled update)
and one registration; the kernel is not edited.

Measurement passed to a controller (the paper assumes full-state feedback,
Sec. III, plus measured accelerations, Sec. IV):

- ``x`` (13): plant state [position NED (m), velocity NED (m/s), quaternion
  body->NED, body rates (rad/s)], the layout of :mod:`heliafc.model.layout`;
- ``R`` (3, 3): rotation body->NED of that quaternion; ``phi, theta, psi``:
  its ZYX Euler angles, rad;
- ``acc`` (6): the measured accelerations [p'' NED (m/s^2), w' body
  (rad/s^2)] with the scenario's sensor model and noise, taken at the
  inputs held over the previous sample (sampled mode).

Reference ``ref`` (18): [p_d (3), psi_d, p_d' (3), psi_d', p_d'' (3),
psi_d'', p_d''' (3), p_d'''' (3)] (:func:`heliafc.sim.reference.reference_at`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from heliafc.params import Helicopter
    from heliafc.sim.config import SimConfig

__all__ = ["ControllerData", "ControllerSetup", "ControllerSpec", "WORK_SIZE"]

#: Size of the scratch vector ``work`` every compiled controller function receives.
WORK_SIZE = 256


@dataclass(frozen=True)
class ControllerSetup:
    """What a controller is built from (and what a Python controller's ``reset`` gets).

    Attributes
    ----------
    helicopter : Helicopter
        The simulated helicopter (truth).
    design : Helicopter
        The model the controller believes (its design model); ``helicopter``
        unless the run studies model error.
    config : SimConfig
        The run.
    hover_inputs : ndarray (4,)
        Hover inputs (a1s, b1s, theta_M, theta_T), rad, of the design model:
        Eq. (31) at T_M = m g and zero moments.
    control_period : float or None
        Sample period, s; None in the continuous mode.
    """

    helicopter: Helicopter
    design: Helicopter
    config: SimConfig
    hover_inputs: np.ndarray
    control_period: float | None


@dataclass(frozen=True)
class ControllerData:
    """A built controller: its parameter vector, its initial state, its initial inputs."""

    params: np.ndarray
    state: np.ndarray
    initial_inputs: np.ndarray


@dataclass(frozen=True)
class ControllerSpec:
    """A registered controller.

    Attributes
    ----------
    name : str
        The name scenarios and the command line use.
    code : int
        Its branch in the compiled dispatch (unique).
    summary : str
        One line for listings and ``--help``.
    build : callable
        ``build(setup) -> ControllerData``.
    continuous : bool
        Whether it has a continuous form (``control_rate = None``).
    needs_accel : bool
        Whether it uses the measured accelerations.
    """

    name: str
    code: int
    summary: str
    build: Callable[[ControllerSetup], ControllerData] = field(repr=False)
    continuous: bool = False
    needs_accel: bool = False
