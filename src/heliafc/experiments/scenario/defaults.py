"""The defaults of a scenario, each written once.

What a scenario shares with one closed-loop run (duration, step, rates,
initial state, set-point, noise, gains, AFC cutoffs ...) defaults to the
:class:`~heliafc.sim.config.SimConfig` dataclass, :data:`SIM`; a disturbance's
optional fields default to :class:`~heliafc.model.disturbance.DisturbanceSpec`,
a reference sine's to :class:`~heliafc.sim.reference.ReferenceSine`.
Only what a run does not have is set here.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from heliafc.model.disturbance import DisturbanceSpec
from heliafc.sim.config import SimConfig
from heliafc.sim.reference import ReferenceSine

__all__ = [
    "CONTROLLER_NAMES",
    "DISTURBANCE",
    "HELICOPTER",
    "RECORD_PERIOD",
    "REFERENCE_SINE",
    "SIM",
    "SIMULATED",
    "record_every_for",
]

#: Every setting of a run at its default.
SIM = SimConfig()


def _optional_fields(cls: type) -> dict[str, Any]:
    return {
        f.name: f.default for f in dataclasses.fields(cls) if f.default is not dataclasses.MISSING
    }


#: The defaults of a disturbance's optional fields (omega, phase, end, frame, tau).
DISTURBANCE = _optional_fields(DisturbanceSpec)
#: The defaults of a reference sine's optional fields (phase).
REFERENCE_SINE = _optional_fields(ReferenceSine)
#: The controllers compared when a scenario names none.
CONTROLLER_NAMES = ("hinf", "afc_hinf")
#: The helicopter simulated when a scenario names none: Table 1.
HELICOPTER = "paper"
#: ``[controllers] design`` meaning "the controller's design model is the simulated helicopter".
SIMULATED = "simulated"
#: Interval of the recorded time series when ``record_every`` is omitted, s (100 Hz).
RECORD_PERIOD = 0.01


def record_every_for(dt: float) -> int:
    """The default ``record_every`` at step ``dt``: the steps in :data:`RECORD_PERIOD`, >= 1."""
    return max(1, round(min(RECORD_PERIOD / dt, 2.0**62)))
