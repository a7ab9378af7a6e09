"""How a run ends: the one table of exit codes shared by the compiled kernel and results."""

from __future__ import annotations

import enum

__all__ = ["ExitReason", "Status"]


class ExitReason(enum.IntEnum):
    """Every way a run can end; the compiled kernel returns these codes."""

    COMPLETED = 0
    NONFINITE = 1
    POSITION_ENVELOPE = 2
    ATTITUDE_ENVELOPE = 3
    SINGULAR_CONTROL = 4
    CONTROLLER_ERROR = 5

    @property
    def description(self) -> str:
        """Human-readable reason ('' for a completed run)."""
        return _DESCRIPTIONS[self]


_DESCRIPTIONS = {
    ExitReason.COMPLETED: "",
    ExitReason.NONFINITE: "state became NaN or inf",
    ExitReason.POSITION_ENVELOPE: "left the envelope: |x|, |y| or |z| > 1 km",
    ExitReason.ATTITUDE_ENVELOPE: "left the envelope: |roll| or |pitch| >= 85 deg",
    ExitReason.SINGULAR_CONTROL: "feedback linearization singular (B of Eq. 19 not invertible)",
    ExitReason.CONTROLLER_ERROR: "the controller returned non-finite or malformed inputs",
}


class Status(enum.Enum):
    """The verdict on a run, as reported in summaries, tables and campaigns.

    ``ok``: completed, heading held; ``heading_lost``: completed, but the
    unwrapped heading error exceeded pi at some time (the vehicle turned
    away from its reference heading, e.g. spun in yaw), so its yaw index is
    not a tracking error; ``diverged``: ended early (see :class:`ExitReason`).
    """

    OK = "ok"
    HEADING_LOST = "heading_lost"
    DIVERGED = "diverged"
