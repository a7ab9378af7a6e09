"""Reference trajectories: a set-point plus sums of sines (and a waypoint trajectory, when
given), with the derivatives Eq. (19) needs.

The feedback linearization (19) takes p_d and its derivatives up to the
fourth, and psi_d up to the second. A reference here is the constant
set-point of the scenario plus any number of sines
``amplitude * sin(omega * t + phase)`` on x, y, z (m, NED) or yaw (rad), so
circles, figure-eights and oscillations are exact and their derivatives are
closed-form: d^k/dt^k a sin(w t + f) = a w^k sin(w t + f + k pi / 2). A
minimum-snap waypoint trajectory (:mod:`heliafc.sim.trajectory`) adds to them;
with one, the set-point vector ``base`` becomes a table that also holds the
trajectory (:mod:`heliafc.sim.waypoints`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heliafc import _trig
from heliafc._jit import jit
from heliafc.sim.waypoints import add_waypoints, setpoint

__all__ = ["AXES", "ReferenceSine", "circle", "pack_reference", "reference_at"]

AXES = ("x", "y", "z", "yaw")


@dataclass(frozen=True)
class ReferenceSine:
    """One sine added to the set-point: ``amplitude * sin(omega * t + phase)``.

    Parameters
    ----------
    axis : {"x", "y", "z", "yaw"}
    amplitude : float
        m (x, y, z; NED) or rad (yaw).
    omega : float
        rad/s.
    phase : float
        rad.
    """

    axis: str
    amplitude: float
    omega: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        if self.axis not in AXES:
            raise ValueError(f"unknown reference axis {self.axis!r} (allowed: {', '.join(AXES)})")


def circle(radius: float, period: float) -> tuple[ReferenceSine, ...]:
    """A horizontal circle of ``radius`` m flown once per ``period`` s around the set-point,
    starting ``radius`` north of it and turning towards the west (counter-clockwise seen from
    above)."""
    w = 2.0 * math.pi / period
    return (
        ReferenceSine("x", radius, w, math.pi / 2.0),
        ReferenceSine("y", -radius, w, 0.0),
    )


def pack_reference(
    position: tuple[float, float, float], yaw: float, sines: tuple[ReferenceSine, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """(base (4,), sines table (n, 4) of [axis index, amplitude, omega, phase])."""
    base = np.array([*position, yaw], dtype=float)
    table = np.array(
        [[AXES.index(s.axis), s.amplitude, s.omega, s.phase] for s in sines], dtype=float
    ).reshape(len(sines), 4)
    return base, table


@jit
def reference_at(base: np.ndarray, sines: np.ndarray, t: float, ref: np.ndarray) -> None:
    """The 18 reference values of the controller at time ``t``, written into ``ref``: the
    set-point of ``base``, plus the ``sines``, plus the waypoint trajectory when ``base`` is
    a table (:mod:`heliafc.sim.waypoints`).

    Layout (as :func:`heliafc.control.feedback_linearization.error_states` reads it):
    [p_d (3), psi_d, p_d' (3), psi_d', p_d'' (3), psi_d'', p_d''' (3), p_d'''' (3)].
    """
    for i in range(18):
        ref[i] = 0.0
    for i in range(4):
        ref[i] = setpoint(base, i)
    for j in range(sines.shape[0]):
        ax = int(sines[j, 0])
        a, w, f = sines[j, 1], sines[j, 2], sines[j, 3]
        arg = w * t + f
        s, c = _trig.sin(arg), _trig.cos(arg)
        ref[ax] += a * s  # value
        ref[4 + ax] += a * w * c  # first derivative
        ref[8 + ax] -= a * w * w * s  # second
        if ax < 3:
            ref[12 + ax] -= a * w * w * w * c  # third
            ref[15 + ax] += a * w * w * w * w * s  # fourth
    add_waypoints(base, t, ref)
