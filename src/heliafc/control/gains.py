"""The paper's gains and prefilters (Sec. V, Eq. 66-69), and gain files.

``PAPER_K1``, ``PAPER_K2``: the H-infinity gains of Eq. (66)-(67).
``POSITION_PREFILTERS``: Eq. (68), ``-125/(s+5)^3`` on each Delta1 axis and
``-10/(s+10)`` on each Delta2 axis. ``YAW_PREFILTERS``: designed by the rule
(63)-(64) with a 10 rad/s cutoff, ``xi' = -10 xi - 10 Delta3``, because Eq. (69)
as printed (``xi' = -xi - 10 Delta3``, ``v~2 = -xi``) leaves a DC residual of
``-9`` (or ``+11`` with its sign of v~2) times a constant Delta3 instead of
rejecting it (docs/control.md, "Yaw prefilter, Eq. (69)").
``PRINTED_EQ69_PREFILTER`` keeps the printed filter for comparison.

Gain files (``.json`` or ``.npz``) hold ``K1`` (shape (3, 12), or the per-axis
row of 4 numbers, expanded with ``kron(k, I3)``) and/or ``K2`` (2 numbers);
a missing one is taken from the paper and the :class:`GainSet` says so.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (63)-(69).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from heliafc.control.afc import AfcSystem, Prefilter, build_afc

__all__ = [
    "GainFileError",
    "GainSet",
    "PAPER_K1",
    "PAPER_K1_AXIS",
    "PAPER_K2",
    "POSITION_PREFILTERS",
    "PRINTED_EQ69_PREFILTER",
    "YAW_PREFILTERS",
    "COUNTER_EXAMPLES",
    "chain_gain",
    "expand_axis_gain",
    "load_gains",
    "paper_afc_position",
    "paper_afc_yaw",
    "paper_gains",
    "save_gains",
]

FloatArray = npt.NDArray[np.float64]


def expand_axis_gain(k: npt.ArrayLike, nbar: int = 3) -> FloatArray:
    """``kron(k, I_nbar)``: a per-axis gain row ``[k_1 .. k_n]`` as the block gain of Eq. (66)."""
    row = np.atleast_2d(np.asarray(k, dtype=float))
    if row.shape[0] != 1:
        raise ValueError(f"per-axis gain must be one row, got shape {row.shape}")
    return np.kron(row, np.eye(nbar))


def _ro(a: FloatArray) -> FloatArray:
    a.setflags(write=False)
    return a


#: Per-axis position gain of Eq. (66), ``[k_1, k_2, k_3, k_4]``.
PAPER_K1_AXIS: FloatArray = _ro(np.array([[-4173.8, -1980.8, -347.9, -24.2]]))  # Eq. (66)
#: Position gain of Eq. (66), shape (3, 12).
PAPER_K1: FloatArray = _ro(expand_axis_gain(PAPER_K1_AXIS, 3))  # Eq. (66)
#: Yaw gain of Eq. (67), shape (1, 2).
PAPER_K2: FloatArray = _ro(np.array([[-2.53, -1.85]]))  # Eq. (67)

#: Eq. (68): xi''' = -15 xi'' - 75 xi' - 125 xi - 125 Delta1 (x3); xi' = -10 xi - 10 Delta2 (x3).
POSITION_PREFILTERS: tuple[Prefilter, ...] = (
    *(Prefilter((125.0, 75.0, 15.0), -125.0) for _ in range(3)),  # Eq. (68), -125/(s+5)^3
    *(Prefilter((10.0,), -10.0) for _ in range(3)),  # Eq. (68), -10/(s+10)
)
#: Yaw prefilter by the rule (63)-(64), 10 rad/s: xi' = -10 xi - 10 Delta3 (replaces Eq. 69).
YAW_PREFILTERS: tuple[Prefilter, ...] = (Prefilter((10.0,), -10.0),)  # Eq. (63)-(64)
#: Eq. (69) as printed, xi' = -xi - 10 Delta3 (with v~2 = +xi its DC residual is -9).
PRINTED_EQ69_PREFILTER: Prefilter = Prefilter((1.0,), -10.0)  # Eq. (69), printed


def paper_afc_position(K: npt.ArrayLike | None = None) -> AfcSystem:
    """Position AFC of Eq. (68) (paper gain K1 unless K is given).

    References
    ----------
    Eq. (66), (68).
    """
    from heliafc.control.hinf import position_channel

    K_ = PAPER_K1 if K is None else K
    return build_afc(position_channel(), K_, POSITION_PREFILTERS)


def paper_afc_yaw(K: npt.ArrayLike | None = None) -> AfcSystem:
    """Yaw AFC with the prefilter designed by (63)-(64), not Eq. (69) as printed.

    Why: docs/control.md, "Yaw prefilter, Eq. (69)".

    References
    ----------
    Eq. (63), (64), (67), (69).
    """
    from heliafc.control.hinf import yaw_channel

    K_ = PAPER_K2 if K is None else K
    return build_afc(yaw_channel(), K_, YAW_PREFILTERS)


class GainFileError(ValueError):
    """A gain file is invalid; the message names the file and the field."""


@dataclass(frozen=True, eq=False)
class GainSet:
    """Position and yaw H-infinity gains.

    Attributes
    ----------
    K1 : ndarray, shape (3, 12)
        Position gain (Eq. 66 layout).
    K2 : ndarray, shape (1, 2)
        Yaw gain (Eq. 67 layout).
    gamma : float
        The L2 gain bound they were designed for.
    source : str
        Where they came from (``"paper"``, a file name, notes on defaults).
    """

    K1: FloatArray
    K2: FloatArray
    gamma: float = 1.0
    source: str = "paper"


def paper_gains() -> GainSet:
    """The gains of Eq. (66)-(67)."""
    return GainSet(PAPER_K1.copy(), PAPER_K2.copy(), 1.0, "paper Eq. (66)-(67)")


def _check_numeric(value: Any, where: str, name: str) -> None:
    """Refuse booleans, strings, null and other non-numbers anywhere in a gain entry.

    ``np.asarray(..., dtype=float)`` alone would turn ``true`` into 1.0 and
    ``"2"`` into 2.0.
    """
    if isinstance(value, np.ndarray | np.generic):  # from .npz
        if value.dtype.kind not in "iuf":
            raise GainFileError(
                f"{where}: {name} must hold real numbers, got an array of dtype {value.dtype}"
            )
        return
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, list | tuple):
            stack.extend(item)
        elif isinstance(item, bool) or not isinstance(item, int | float):
            shown = json.dumps(item) if isinstance(item, bool | str | None) else repr(item)
            raise GainFileError(f"{where}: {name} must hold numbers only, got {shown}")


def _as_K1(value: Any, where: str) -> FloatArray:
    _check_numeric(value, where, "K1")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GainFileError(f"{where}: K1 is not a numeric array") from exc
    if a.size == 4:
        a = expand_axis_gain(a.reshape(1, 4), 3)
    if a.shape != (3, 12):
        raise GainFileError(f"{where}: K1 must have 4 (per axis) or 3x12 entries, got {a.shape}")
    return a


def _as_K2(value: Any, where: str) -> FloatArray:
    _check_numeric(value, where, "K2")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GainFileError(f"{where}: K2 is not a numeric array") from exc
    if a.size != 2:
        raise GainFileError(f"{where}: K2 must have 2 entries, got shape {a.shape}")
    return a.reshape(1, 2)


def save_gains(path: str | Path, gains: GainSet) -> Path:
    """Write a gain set to ``.json`` (readable) or ``.npz``.

    Parameters
    ----------
    path : str or Path
        Target file; the suffix picks the format.
    gains : GainSet
        Gains to write.

    Returns
    -------
    Path
        The file written.
    """
    p = Path(path)
    if p.suffix == ".json":
        doc = {
            "K1": gains.K1.tolist(),
            "K2": gains.K2.tolist(),
            "gamma": gains.gamma,
            "source": gains.source,
        }
        p.write_text(json.dumps(doc, indent=2) + "\n")
    elif p.suffix == ".npz":
        np.savez(p, K1=gains.K1, K2=gains.K2, gamma=gains.gamma, source=gains.source)
    else:
        raise GainFileError(f"{p}: gain files must end in .json or .npz")
    return p


def load_gains(path: str | Path) -> GainSet:
    """Read a gain file written by :func:`save_gains` or by hand.

    Keys: ``K1`` (4 or 3x12 numbers), ``K2`` (2 numbers), optional ``gamma``
    and ``source``. At least one of K1, K2 is required; a missing one is the
    paper's, and ``source`` records it.

    Raises
    ------
    GainFileError
        Unreadable file, unknown suffix, or a field of the wrong shape; the
        message names the file and the field.
    """
    p = Path(path)
    where = str(p)
    data: dict[str, Any]
    try:
        if p.suffix == ".json":
            raw = json.loads(p.read_text())
            if not isinstance(raw, dict):
                raise GainFileError(f"{where}: expected a JSON object with K1 and/or K2")
            data = raw
        elif p.suffix == ".npz":
            with np.load(p, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        else:
            raise GainFileError(f"{where}: gain files must end in .json or .npz")
    except (OSError, json.JSONDecodeError, ValueError) as exc:
        if isinstance(exc, GainFileError):
            raise
        raise GainFileError(f"{where}: cannot read gain file ({exc})") from exc
    unknown = set(data) - {"K1", "K2", "gamma", "source"}
    if unknown:
        raise GainFileError(f"{where}: unknown field(s) {sorted(unknown)}")
    if "K1" not in data and "K2" not in data:
        raise GainFileError(f"{where}: needs K1 and/or K2")
    notes = []
    K1 = _as_K1(data["K1"], where) if "K1" in data else PAPER_K1.copy()
    K2 = _as_K2(data["K2"], where) if "K2" in data else PAPER_K2.copy()
    if "K1" not in data:
        notes.append("K1 from paper")
    if "K2" not in data:
        notes.append("K2 from paper")
    for name, K in (("K1", K1), ("K2", K2)):
        if not np.all(np.isfinite(K)):
            raise GainFileError(f"{where}: {name} has non-finite entries")
    if "gamma" in data:
        _check_numeric(data["gamma"], where, "gamma")
    try:
        gamma = float(data.get("gamma", 1.0))
    except (TypeError, ValueError) as exc:
        raise GainFileError(f"{where}: gamma is not a number") from exc
    if not (math.isfinite(gamma) and gamma > 0.0):
        raise GainFileError(f"{where}: gamma must be positive, got {gamma}")
    source = str(data.get("source", where))
    if notes:
        source += f" ({', '.join(notes)})"
    return GainSet(K1, K2, gamma, source)


def chain_gain(poles: npt.ArrayLike) -> FloatArray:
    """Per-axis gain row ``[k_1 .. k_n]`` placing the poles of ``A + B K`` of a scalar chain.

    ``s^n - k_n s^(n-1) - ... - k_1 = prod (s - p_i)`` (companion form of Eq. 36).
    """
    poly = np.real(np.poly(np.asarray(poles)))
    return np.asarray(-poly[:0:-1], dtype=np.float64).reshape(1, -1)


#: Counter-examples to Theorem 1 (gamma = 1), used in tests and in the report.
#: Each is stable (A + B K Hurwitz) but fails the shifted test of Eq. (54).
COUNTER_EXAMPLES: dict[str, tuple[str, FloatArray]] = {
    "position, poles -1, -1.5, -2.5, -3: shifted loop not Hurwitz": (
        "position",
        _ro(expand_axis_gain(chain_gain([-1.0, -1.5, -2.5, -3.0]), 3)),
    ),
    "position, poles -3, -3.5, -4, -4.5: shifted Hurwitz, norm > 1": (
        "position",
        _ro(expand_axis_gain(chain_gain([-3.0, -3.5, -4.0, -4.5]), 3)),
    ),
    "yaw, K = [-0.5, -0.8]: shifted loop not Hurwitz": ("yaw", _ro(np.array([[-0.5, -0.8]]))),
    "yaw, K = [-2, -1.2]: shifted Hurwitz, norm > 1": ("yaw", _ro(np.array([[-2.0, -1.2]]))),
}
