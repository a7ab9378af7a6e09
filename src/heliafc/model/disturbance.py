"""External force and moment disturbances, Eq. (70), (71), (73), (74).

A disturbance is a step or a sine of a 3-vector, switched on at ``start`` and
off at ``end``. Forces are in newtons and act by default in the inertial (NED)
frame, like a wind gust; moments are in newton metres and act in the body
frame. A force may be given in the body frame instead (``frame = "body"``),
which is the literal reading of Eq. (5): Delta-bar_F = (1/m) R Delta_F.

Sines follow the paper literally: ``amplitude * sin(omega * t + phase)`` with the
absolute time t, so Eq. (71), 10 sin(0.2 t) from t = 20 s, switches on at a
value of 10 sin(4) = -7.57 N.

The simulation kernel takes the flat table of :func:`pack_disturbances`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from heliafc._jit import jit

__all__ = ["KINDS", "DisturbanceSpec", "disturbance_at", "pack_disturbances"]

KINDS = ("force_step", "force_sine", "moment_step", "moment_sine")
FRAMES = ("inertial", "body")

# Columns of the packed table.
D_KIND, D_FRAME, D_START, D_END, D_AX, D_AY, D_AZ, D_OMEGA, D_PHASE = range(9)
D_COLS = 9


@dataclass(frozen=True)
class DisturbanceSpec:
    """One step or sine disturbance.

    Parameters
    ----------
    kind : {"force_step", "force_sine", "moment_step", "moment_sine"}
    start : float
        Switch-on time, s.
    amplitude : tuple of 3 floats
        N (forces) or N m (moments); for a step, its value.
    omega : float
        rad/s, sines only.
    phase : float
        rad, sines only.
    end : float
        Switch-off time, s (``inf``: never).
    frame : {"inertial", "body"}
        Frame of a force; moments always act in the body frame.
    """

    kind: str
    start: float
    amplitude: tuple[float, float, float]
    omega: float = 0.0
    phase: float = 0.0
    end: float = math.inf
    frame: str = "inertial"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(
                f"unknown disturbance kind {self.kind!r} (allowed: {', '.join(KINDS)})"
            )
        if self.frame not in FRAMES:
            raise ValueError(f"unknown frame {self.frame!r} (allowed: {', '.join(FRAMES)})")
        if self.kind.startswith("moment") and self.frame != "body":
            object.__setattr__(self, "frame", "body")


def pack_disturbances(specs: tuple[DisturbanceSpec, ...] | list[DisturbanceSpec]) -> np.ndarray:
    """Flat float64 table, one row per disturbance, for the compiled kernel."""
    table = np.zeros((len(specs), D_COLS))
    for i, s in enumerate(specs):
        table[i, D_KIND] = KINDS.index(s.kind)
        table[i, D_FRAME] = FRAMES.index(s.frame)
        table[i, D_START] = s.start
        table[i, D_END] = s.end
        table[i, D_AX : D_AZ + 1] = s.amplitude
        table[i, D_OMEGA] = s.omega
        table[i, D_PHASE] = s.phase
    return table


@jit
def disturbance_at(table: np.ndarray, t: float, out: np.ndarray) -> None:
    """Sum the disturbances at time ``t``.

    ``out[0:3]``: inertial-frame force, N; ``out[3:6]``: body-frame force, N;
    ``out[6:9]``: body-frame moment, N m.
    """
    for k in range(9):
        out[k] = 0.0
    for i in range(table.shape[0]):
        if t < table[i, D_START] or t >= table[i, D_END]:
            continue
        kind = int(table[i, D_KIND])
        scale = 1.0
        if kind == 1 or kind == 3:
            scale = math.sin(table[i, D_OMEGA] * t + table[i, D_PHASE])
        if kind >= 2:
            base = 6
        elif int(table[i, D_FRAME]) == 1:
            base = 3
        else:
            base = 0
        for k in range(3):
            out[base + k] += scale * table[i, D_AX + k]
