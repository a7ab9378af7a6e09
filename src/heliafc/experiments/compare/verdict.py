"""Whether AFC beats a baseline on an index: the rule, stated and applied.

The runs of the two controllers are paired by seed (seed i gives both the
same measurement noise and gusts). On an index (``E_position_m`` or
``E_yaw_rad``), with ``a`` the AFC run and ``b`` the baseline's:

1. A failed run decides: a run fails on the position index when it diverged,
   on the yaw index when it diverged or lost its heading (its yaw index is
   then no tracking error). AFC failing on some seed and the baseline on
   none: ``worse``; the reverse: ``better``; both on some seed: ``n/a``.
2. Otherwise, with the means ``A``, ``B`` over the seeds and the factor
   ``B / A``: ``better`` when ``B > T A`` and, with two seeds or more, the
   95 % Student-t interval of the paired differences ``b_i - a_i`` lies
   above zero; ``worse`` when ``A > T B`` and that interval lies below zero;
   ``tie`` otherwise. ``T`` = :data:`THRESHOLD`: a difference under 10 % is
   a tie however many seeds, and with the single deterministic seed of the
   paper the factor alone decides.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from heliafc.experiments.compare.stats import t_half_width

__all__ = ["OUTCOMES", "RULE", "THRESHOLD", "Verdict", "failed", "verdict", "verdict_text"]

#: Factor by which one mean must exceed the other for a verdict other than a tie.
THRESHOLD = 1.1
#: Every outcome, in the order tables count them.
OUTCOMES = ("better", "tie", "worse", "n/a")

#: The rule in one paragraph (shown beside every table of verdicts).
RULE = (
    "Verdicts of AFC (afc_hinf) against each baseline, per index E, runs paired by seed: "
    "a failed run decides first (diverged, or for E yaw also heading lost: AFC failing "
    "on some seed and the baseline on none is 'worse', the reverse 'better', both 'n/a'); "
    f"otherwise 'better' when the baseline's mean E exceeds {THRESHOLD:g} times AFC's and "
    "(with two seeds or more) the 95 % Student-t interval of the paired differences "
    "(baseline - AFC) lies above zero, 'worse' in the mirror case, 'tie' otherwise. "
    "The factor shown is the baseline's mean E over AFC's (above 1: AFC lower)."
)


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`verdict`.

    Attributes
    ----------
    outcome : {"better", "tie", "worse", "n/a"}
        AFC against the baseline.
    factor : float or None
        Baseline mean over AFC mean (inf when AFC's is 0 and the baseline's is
        not); None when a failed run decided.
    note : str
        Why a failed run decided (``"baseline diverged"``), else ``""``.
    """

    outcome: str
    factor: float | None
    note: str = ""

    def text(self) -> str:
        """``"better x7.8"``, ``"tie x1.04"``, ``"worse (AFC diverged)"``."""
        return verdict_text(self.to_dict())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (an infinite factor as the string ``"inf"``)."""
        factor = self.factor
        shown = "inf" if factor is not None and math.isinf(factor) else factor
        return {"outcome": self.outcome, "factor": shown, "note": self.note}


def verdict_text(v: dict[str, Any]) -> str:
    """A verdict in its JSON form (:meth:`Verdict.to_dict`) as table text: the outcome and
    the factor (``"better x7.8"``), or the note of a failed run (``"worse (AFC diverged)"``)."""
    if v["factor"] is None:
        return f"{v['outcome']} ({v['note']})" if v["note"] else v["outcome"]
    factor = v["factor"] if isinstance(v["factor"], str) else f"{v['factor']:.3g}"
    return f"{v['outcome']} x{factor}"


def failed(status: str, index: str) -> bool:
    """Whether a run with ``status`` failed on ``index`` (rule 1 of the module)."""
    if status == "diverged":
        return True
    return status == "heading_lost" and index.startswith("E_yaw")


def _failure(runs: Sequence[dict[str, Any]], index: str) -> str:
    """The statuses of the failed runs, ``""`` when none failed."""
    return " and ".join(
        dict.fromkeys(r["status"].replace("_", " ") for r in runs if failed(r["status"], index))
    )


def verdict(
    afc: Sequence[dict[str, Any]], baseline: Sequence[dict[str, Any]], index: str
) -> Verdict:
    """AFC against a baseline on ``index``; ``afc[i]`` and ``baseline[i]`` are the runs
    of seed i (dicts with ``status`` and ``index``). Raises ValueError when the runs do
    not pair up."""
    if len(afc) != len(baseline) or not afc:
        raise ValueError(
            f"verdict needs the same number (>= 1) of runs on each side, "
            f"got {len(afc)} and {len(baseline)}"
        )
    a_fail, b_fail = _failure(afc, index), _failure(baseline, index)
    if a_fail and b_fail:
        return Verdict("n/a", None, f"AFC {a_fail}, baseline {b_fail}")
    if a_fail:
        return Verdict("worse", None, f"AFC {a_fail}")
    if b_fail:
        return Verdict("better", None, f"baseline {b_fail}")
    a = np.array([float(r[index]) for r in afc])
    b = np.array([float(r[index]) for r in baseline])
    A, B = float(np.mean(a)), float(np.mean(b))
    factor = B / A if A > 0.0 else (math.inf if B > 0.0 else 1.0)
    d = b - a
    half = t_half_width(d)  # None with one seed: the factor alone decides
    above = half is None or float(np.mean(d)) - half > 0.0
    below = half is None or float(np.mean(d)) + half < 0.0
    if B > THRESHOLD * A and above:
        return Verdict("better", factor)
    if A > THRESHOLD * B and below:
        return Verdict("worse", factor)
    return Verdict("tie", factor)
