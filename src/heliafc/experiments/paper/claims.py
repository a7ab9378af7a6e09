"""The claims of the paper's text (Sec. V) and the rules by which each is judged.

Each claim is an object that holds its rule's numbers, evaluates the rule on
the rows of a reproduction (:func:`check_claims`) and writes the rule's text
(:meth:`Claim.rule`) from those same numbers, so the rule shown beside a
verdict is the rule the verdict came from.

A row is a dict with ``rotor``, ``scenario``, ``controller``, ``status``,
``time`` (last simulated s), ``E_position_m``, ``E_yaw_rad`` (Eq. 72) and
``steady`` (the statistics of :mod:`heliafc.experiments.paper.stats`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

__all__ = [
    "CLAIMS",
    "STEADY_WINDOW",
    "TILT",
    "Bound",
    "Claim",
    "RatioClaim",
    "SaturationClaim",
    "SteadyClaim",
    "TiltClaim",
    "check_claims",
    "fmt",
    "ratio",
]

#: Length of the window at the end of a run over which steady errors are taken
#: (:func:`~heliafc.experiments.paper.stats.steady_stats`), s.
STEADY_WINDOW = 10.0


# ---------------------------------------------------------------------------
# Helpers on rows


def ratio(a: float | None, b: float | None) -> float:
    """``a / b``; nan when either is missing or not finite, or ``b`` is 0."""
    if a is None or b is None or not math.isfinite(a) or not math.isfinite(b) or b == 0.0:
        return math.nan
    return a / b


def fmt(x: Any, digits: int = 4) -> str:
    """``x`` with ``digits`` decimals; ``"-"`` for a missing or non-finite number."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def _get(rows: Sequence[dict], rotor: str, scenario: str, controller: str) -> dict | None:
    for r in rows:
        if r["rotor"] == rotor and r["scenario"] == scenario and r["controller"] == controller:
            return r
    return None


def _ok(r: dict | None) -> bool:
    return r is not None and r["status"] != "diverged"  # completed (heading lost or not)


def _pair(rows: Sequence[dict], rotor: str, exp: str) -> tuple[dict | None, dict | None]:
    """The H-inf and AFC rows of one experiment; (None, None) unless both finished."""
    h, a = _get(rows, rotor, exp, "hinf"), _get(rows, rotor, exp, "afc_hinf")
    return (h, a) if _ok(h) and _ok(a) else (None, None)


@dataclass(frozen=True)
class Bound:
    """``lo <= x <= hi``; an infinite side is no bound."""

    lo: float = -math.inf
    hi: float = math.inf

    def holds(self, x: float) -> bool:
        """Whether ``x`` is within the bound (never for nan)."""
        return self.lo <= x <= self.hi

    def text(self) -> str:
        """The bound as text: ``"within [lo, hi]"``, ``">= lo"`` or ``"<= hi"``."""
        if math.isfinite(self.lo) and math.isfinite(self.hi):
            return f"within [{self.lo:g}, {self.hi:g}]"
        if math.isfinite(self.lo):
            return f">= {self.lo:g}"
        return f"<= {self.hi:g}"


# ---------------------------------------------------------------------------
# Claims


class Claim(Protocol):
    """A claim of the paper's text with the rule that judges it: ``key`` (short name),
    ``text`` (the claim, in the paper's words), ``anchor`` (the section of
    docs/reproduction.md that discusses it)."""

    @property
    def key(self) -> str: ...

    @property
    def text(self) -> str: ...

    @property
    def anchor(self) -> str: ...

    def rule(self) -> str:
        """The rule, written from the numbers :meth:`check` uses."""
        ...

    def check(self, rows: Sequence[dict], rotor: str) -> dict[str, Any]:
        """The verdict on one rotor model's runs (see :func:`verdict`)."""
        ...


def verdict(claim: Claim, ok: bool | None, measured: str, rotor: str) -> dict[str, Any]:
    """A verdict entry: ``reproduced``, ``not reproduced`` or ``n/a`` (``ok`` None: the
    runs the rule needs are missing or diverged), with what was measured."""
    word = "n/a" if ok is None else ("reproduced" if ok else "not reproduced")
    return {
        "rotor": rotor,
        "key": claim.key,
        "claim": claim.text,
        "verdict": word,
        "measured": measured,
        "rule": claim.rule(),
        "anchor": claim.anchor,
    }


@dataclass(frozen=True)
class SteadyClaim:
    """AFC removes the steady error H-infinity leaves in one experiment."""

    key: str
    text: str
    anchor: str
    experiment: str
    notable: float = 0.01  # m (rad): H-inf leaves a steady error above this
    removed: float = 0.2  # AFC removes it below this share of H-inf's

    def rule(self) -> str:
        """The rule as text."""
        return (
            f"steady error = mean over the last {STEADY_WINDOW:g} s of |position error| (m) "
            f"and |yaw error| (rad); H-inf leaves a steady error when it exceeds "
            f"{self.notable:g} m ({self.notable:g} rad); AFC removes it when its own steady "
            f"error is below {100 * self.removed:g} % of H-inf's, for each of position and yaw "
            "where H-inf leaves one (not reproduced when H-inf leaves none)"
        )

    def check(self, rows: Sequence[dict], rotor: str) -> dict[str, Any]:
        """The verdict on one rotor model's runs."""
        h, a = _pair(rows, rotor, self.experiment)
        if h is None or a is None:
            return verdict(self, None, "a run diverged", rotor)
        parts, verdicts = [], []
        for key, label, unit in (("ss_position_m", "position", "m"), ("ss_yaw_rad", "yaw", "rad")):
            hv, av = h["steady"][key], a["steady"][key]
            parts.append(f"steady {label}: H-inf {fmt(hv)} {unit}, AFC {fmt(av)} {unit}")
            if hv > self.notable:
                verdicts.append(av < self.removed * hv)
        if not verdicts:
            return verdict(self, False, "; ".join(parts) + " (H-inf leaves no steady error)", rotor)
        return verdict(self, all(verdicts), "; ".join(parts), rotor)


@dataclass(frozen=True)
class RatioClaim:
    """AFC's index E (Eq. 72) is smaller than H-infinity's by ratios within bounds."""

    key: str
    text: str
    anchor: str
    experiment: str
    position: Bound
    yaw: Bound
    basis: str  # what the bounds stand for, in the paper's words

    @classmethod
    def fraction_of_paper(
        cls,
        key: str,
        text: str,
        anchor: str,
        experiment: str,
        paper: tuple[float, float],
        share: float,
    ) -> RatioClaim:
        """Both ratios at least ``share`` of the paper's ``(position, yaw)`` ratios."""
        basis = f"at least {100 * share:g} % of the paper's {paper[0]:g}x and {paper[1]:g}x"
        return cls(
            key,
            text,
            anchor,
            experiment,
            Bound(lo=paper[0] * share),
            Bound(lo=paper[1] * share),
            basis,
        )

    def rule(self) -> str:
        """The rule as text."""
        return (
            f"E_pos(H-inf)/E_pos(AFC) {self.position.text()} and "
            f"E_yaw(H-inf)/E_yaw(AFC) {self.yaw.text()} ({self.basis})"
        )

    def check(self, rows: Sequence[dict], rotor: str) -> dict[str, Any]:
        """The verdict on one rotor model's runs."""
        h, a = _pair(rows, rotor, self.experiment)
        if h is None or a is None:
            return verdict(self, None, "a run diverged", rotor)
        rp = ratio(h["E_position_m"], a["E_position_m"])
        ry = ratio(h["E_yaw_rad"], a["E_yaw_rad"])
        ok = bool(
            math.isfinite(rp)
            and math.isfinite(ry)
            and self.position.holds(rp)
            and self.yaw.holds(ry)
        )
        measured = (
            f"position ratio {fmt(rp, 2)}x (E {fmt(h['E_position_m'])} vs "
            f"{fmt(a['E_position_m'])} m), yaw ratio {fmt(ry, 2)}x (E {fmt(h['E_yaw_rad'])} "
            f"vs {fmt(a['E_yaw_rad'])} rad)"
        )
        return verdict(self, ok, measured, rotor)


@dataclass(frozen=True)
class TiltClaim:
    """Roll and pitch near a value while step forces act (both controllers)."""

    key: str
    text: str
    anchor: str
    experiment: str
    window: tuple[float, float]  # s
    angles: Bound  # rad, for the mean |roll| and the mean |pitch|
    why: str  # why this window and these angles

    def rule(self) -> str:
        """The rule as text."""
        w = f"{self.window[0]:g}-{self.window[1]:g} s"
        return (
            f"mean |roll| and mean |pitch| over {w} of experiment {self.experiment[-1]} "
            f"({self.why}) {self.angles.text()} rad for both controllers"
        )

    def check(self, rows: Sequence[dict], rotor: str) -> dict[str, Any]:
        """The verdict on one rotor model's runs."""
        rs = [_get(rows, rotor, self.experiment, c) for c in ("hinf", "afc_hinf")]
        if not all(_ok(r) for r in rs):
            return verdict(self, None, "a run diverged", rotor)
        parts, ok = [], True
        w = f"{self.window[0]:g}-{self.window[1]:g} s"
        for r in rs:
            assert r is not None
            roll, pitch = r["steady"]["tilt_abs_roll_rad"], r["steady"]["tilt_abs_pitch_rad"]
            angles = f"mean |roll| {fmt(roll, 3)}, |pitch| {fmt(pitch, 3)} rad"
            parts.append(f"{r['controller']}: {angles} over {w}")
            ok = ok and self.angles.holds(roll) and self.angles.holds(pitch)
        return verdict(self, ok, "; ".join(parts), rotor)


@dataclass(frozen=True)
class SaturationClaim:
    """With the input limits (75) AFC keeps its steady errors (the inputs suffice)."""

    key: str
    text: str
    anchor: str
    experiments: tuple[str, ...]
    factor: float = 2.0  # saturated steady error at most factor x unsaturated + slack
    slack_position: float = 0.01  # m
    slack_yaw: float = 0.01  # rad

    def rule(self) -> str:
        """The rule as text."""
        first, last = self.experiments[0][-1], self.experiments[-1][-1]
        return (
            f"each saturated AFC run (exp{first}-{last}) stays ok, its steady position error is "
            f"at most {self.factor:g}x the unsaturated AFC run's + {self.slack_position:g} m and "
            f"its steady yaw error at most {self.factor:g}x + {self.slack_yaw:g} rad "
            "(n/a when an unsaturated run is missing or diverged and no saturated one failed)"
        )

    def check(self, rows: Sequence[dict], rotor: str) -> dict[str, Any]:
        """The verdict on one rotor model's runs."""
        parts, ok_all, any_missing = [], True, False
        for exp in self.experiments:
            s, u = _get(rows, rotor, f"{exp}-sat", "afc_hinf"), _get(rows, rotor, exp, "afc_hinf")
            if s is None or u is None:
                any_missing = True
                continue
            if not _ok(s):
                parts.append(f"{exp}: diverged at {fmt(s['time'], 2)} s")
                ok_all = False
                continue
            if not _ok(u):
                parts.append(f"{exp}: unsaturated run diverged")
                any_missing = True
                continue
            sp, up = s["steady"]["ss_position_m"], u["steady"]["ss_position_m"]
            sy, uy = s["steady"]["ss_yaw_rad"], u["steady"]["ss_yaw_rad"]
            good = (
                sp <= self.factor * up + self.slack_position
                and sy <= self.factor * uy + self.slack_yaw
            )
            ok_all = ok_all and good
            parts.append(
                f"{exp}: steady pos {fmt(sp)} m (unsat. {fmt(up)}), yaw {fmt(sy)} rad "
                f"(unsat. {fmt(uy)}), an input at a limit in "
                f"{fmt(100 * s['steady']['at_limit_fraction_run'], 1)} % of the samples "
                f"({fmt(100 * s['steady']['at_limit_fraction'], 1)} % of the last "
                f"{STEADY_WINDOW:g} s)"
            )
        return verdict(self, None if any_missing and ok_all else ok_all, "; ".join(parts), rotor)


#: Experiment 2's tilt claim; the reproduction takes
#: :func:`~heliafc.experiments.paper.stats.tilt_stats` over its window.
TILT = TiltClaim(
    "tilt",
    "Exp. 2: roll and pitch near 0.5 rad under the 50 N step forces",
    "experiment-2-roll-and-pitch-near-05-rad",
    "exp2",
    window=(50.0, 60.0),
    angles=Bound(0.35, 0.65),
    why="the x and y 50 N steps on, the z step not yet: holding them needs a pitch of "
    "atan(50/(m g)) = 0.49 rad and a roll of about 0.43 rad",
)

_STEADY_ANCHOR = "experiments-1-2-and-4-afc-removes-the-steady-error"

#: Every claim checked, in the order of the reports.
CLAIMS: tuple[Claim, ...] = (
    SteadyClaim(
        "steady-exp1",
        "Exp. 1: AFC removes the steady error H-inf leaves (model error)",
        _STEADY_ANCHOR,
        "exp1",
    ),
    SteadyClaim(
        "steady-exp2", "Exp. 2: AFC removes the steady error of step forces", _STEADY_ANCHOR, "exp2"
    ),
    SteadyClaim(
        "steady-exp4",
        "Exp. 4: AFC removes the steady error of step moments",
        _STEADY_ANCHOR,
        "exp4",
    ),
    RatioClaim(
        "exp3",
        "Exp. 3 (Table 3): AFC position E several times smaller (paper 6.8x), yaw about equal",
        "experiment-3-table-3-yaw-almost-the-same",
        "exp3",
        position=Bound(lo=3.0),
        yaw=Bound(0.5, 2.0),
        basis="'several times', the paper's ratio is 6.8x; 'almost the same'",
    ),
    RatioClaim.fraction_of_paper(
        "exp5",
        "Exp. 5 (Table 4): AFC position E ~4.5x and yaw E ~17.8x smaller",
        "experiment-5-table-4-ratios",
        "exp5",
        paper=(4.5, 17.8),
        share=0.5,
    ),
    TILT,
    SaturationClaim(
        "saturation",
        "Figs. 11-14: with the limits (75) the inputs suffice (exp. 2-5)",
        "figures-11-14-the-inputs-suffice-under-the-limits-75",
        ("exp2", "exp3", "exp4", "exp5"),
    ),
)


def check_claims(
    rows: Sequence[dict], rotor: str, claims: Sequence[Claim] = CLAIMS
) -> list[dict[str, Any]]:
    """The verdict of each claim on one rotor model's runs."""
    return [c.check(rows, rotor) for c in claims]
