"""Helicopter parameters: Table 1, the S constants of Sec. V and the input limits (75).

Values live in TOML files; :func:`load_helicopter` reads the shipped ``paper``
file or a user's own, validates every field and returns frozen dataclasses.
Every field carries its unit and source in ``dataclasses.field(metadata=...)``.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010: Table 1, Sec. V, Eq. (30), Eq. (75).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "Body",
    "Helicopter",
    "InputLimits",
    "ParameterError",
    "Rotor",
    "SimplifiedAero",
    "load_helicopter",
    "read_toml",
]


class ParameterError(ValueError):
    """A helicopter parameter file is invalid; the message names file and field."""


def _f(unit: str, source: str, positive: bool = False) -> Any:
    return field(metadata={"unit": unit, "source": source, "positive": positive})


@dataclass(frozen=True)
class Body:
    """Rigid-body and geometry parameters (Table 1)."""

    m: float = _f("kg", "Table 1", positive=True)
    Ixx: float = _f("kg m^2", "Table 1", positive=True)
    Iyy: float = _f("kg m^2", "Table 1", positive=True)
    Izz: float = _f("kg m^2", "Table 1", positive=True)
    h_M: float = _f("m", "Table 1: main hub above c.g.")
    y_M: float = _f("m", "Table 1: main hub right of c.g.")
    l_M: float = _f("m", "Table 1: main hub behind c.g.")
    h_T: float = _f("m", "Table 1: tail hub above c.g.")
    l_T: float = _f("m", "Table 1: tail hub behind c.g.")

    @property
    def inertia(self) -> np.ndarray:
        """Diagonal inertia matrix I_b, kg m^2, shape (3, 3)."""
        return np.diag([self.Ixx, self.Iyy, self.Izz])


@dataclass(frozen=True)
class Rotor:
    """Blade-element rotor parameters (Table 1), Eq. (7)-(10)."""

    rho: float = _f("kg/m^3", "Table 1", positive=True)
    Omega: float = _f("rad/s", "Table 1", positive=True)
    a: float = _f("1/rad", "Table 1: lift-curve slope", positive=True)
    b: float = _f("-", "Table 1: number of blades", positive=True)
    c: float = _f("m", "Table 1: chord", positive=True)
    R1: float = _f("m", "Table 1: outer radius", positive=True)
    R0: float = _f("m", "Table 1: inner radius")
    cd: float = _f("-", "chosen: profile drag coefficient (docs/rotor.md)")
    K_flap: float = _f("N m/rad", "Sec. V: |S_L1| = S_M1 (main rotor only)")


@dataclass(frozen=True)
class SimplifiedAero:
    """Constants of the simplified aerodynamics, Eq. (30), Sec. V."""

    S_L1: float = _f("N m/rad", "Sec. V")
    S_L2: float = _f("m", "Sec. V")
    S_M1: float = _f("N m/rad", "Sec. V")
    S_M2: float = _f("m", "Sec. V")
    S_M3: float = _f("-", "Sec. V")
    S_N1: float = _f("-", "Sec. V")
    S_N2: float = _f("m", "Sec. V")
    S_TM1: float = _f("N/rad", "Sec. V")
    S_TM2: float = _f("N", "Sec. V")
    S_TT1: float = _f("N/rad", "Sec. V")
    S_TT2: float = _f("N", "Sec. V")
    S_QM1: float = _f("N m/rad", "Sec. V")
    S_QM2: float = _f("N m", "Sec. V")
    S_QT1: float = _f("N m/rad", "Sec. V")
    S_QT2: float = _f("N m", "Sec. V")


INPUT_NAMES = ("a1s", "b1s", "theta_M", "theta_T")


@dataclass(frozen=True)
class InputLimits:
    """Input limits of Eq. (75), rad, as (lower, upper) pairs."""

    a1s: tuple[float, float] = _f("rad", "Eq. (75)")
    b1s: tuple[float, float] = _f("rad", "Eq. (75)")
    theta_M: tuple[float, float] = _f("rad", "Eq. (75)")
    theta_T: tuple[float, float] = _f("rad", "Eq. (75)")

    @property
    def lower(self) -> np.ndarray:
        """Lower limits in the order (a1s, b1s, theta_M, theta_T), rad."""
        return np.array([getattr(self, n)[0] for n in INPUT_NAMES])

    @property
    def upper(self) -> np.ndarray:
        """Upper limits in the order (a1s, b1s, theta_M, theta_T), rad."""
        return np.array([getattr(self, n)[1] for n in INPUT_NAMES])


@dataclass(frozen=True)
class Helicopter:
    """A complete helicopter: body, both rotors, simplified aerodynamics, limits."""

    name: str
    g: float
    body: Body
    main_rotor: Rotor
    tail_rotor: Rotor
    simplified_aero: SimplifiedAero
    limits: InputLimits
    source: str = "paper"

    def replace(self, **changes: float) -> Helicopter:
        """Return a copy with scalar fields changed, e.g. ``m=10.0`` or ``S_TM1=1700``.

        Names are looked up in body, main rotor (``main_<name>``), tail rotor
        (``tail_<name>``) and simplified aerodynamics; ``g`` is top level.
        """
        import dataclasses

        groups: dict[str, dict[str, float]] = {
            "body": {},
            "main_rotor": {},
            "tail_rotor": {},
            "simplified_aero": {},
        }
        top: dict[str, float] = {}
        for key, value in changes.items():
            if key == "g":
                top["g"] = value
            elif key in _names(Body):
                groups["body"][key] = value
            elif key in _names(SimplifiedAero):
                groups["simplified_aero"][key] = value
            elif key.startswith("main_") and key[5:] in _names(Rotor):
                groups["main_rotor"][key[5:]] = value
            elif key.startswith("tail_") and key[5:] in _names(Rotor):
                groups["tail_rotor"][key[5:]] = value
            else:
                raise ParameterError(f"unknown helicopter parameter '{key}'")
        kwargs: dict[str, Any] = dict(top)
        for g, ch in groups.items():
            if ch:
                kwargs[g] = dataclasses.replace(getattr(self, g), **ch)
        new = dataclasses.replace(self, **kwargs)
        _validate(new, self.source)
        return new


def _names(cls: type) -> set[str]:
    return {f.name for f in fields(cls)}


def scalar_parameter_names() -> list[str]:
    """Names accepted by :meth:`Helicopter.replace` (and Monte Carlo ``--vary``)."""
    return (
        ["g"]
        + sorted(_names(Body))
        + [f"main_{n}" for n in sorted(_names(Rotor))]
        + [f"tail_{n}" for n in sorted(_names(Rotor)) if n != "K_flap"]
        + sorted(_names(SimplifiedAero))
    )


def _number(src: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{src}: field '{key}' must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ParameterError(f"{src}: field '{key}' must be finite, got {value!r}")
    return x


def _table(src: str, data: dict[str, Any], key: str) -> dict[str, Any]:
    if key not in data:
        raise ParameterError(f"{src}: missing table [{key}]")
    t = data[key]
    if not isinstance(t, dict):
        raise ParameterError(f"{src}: '{key}' must be a table")
    return t


def _build(
    src: str, cls: type, table: dict[str, Any], prefix: str, defaults: dict[str, Any]
) -> Any:
    allowed = _names(cls)
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ParameterError(
            f"{src}: unknown key '{prefix}.{unknown[0]}' (allowed: {', '.join(sorted(allowed))})"
        )
    values: dict[str, Any] = {}
    for f in fields(cls):
        if f.name in table:
            raw = table[f.name]
        elif f.name in defaults:
            raw = defaults[f.name]
        else:
            raise ParameterError(f"{src}: missing field '{prefix}.{f.name}'")
        if cls is InputLimits:
            if not isinstance(raw, list | tuple) or len(raw) != 2:
                raise ParameterError(
                    f"{src}: field '{prefix}.{f.name}' must be [lower, upper], got {raw!r}"
                )
            lo = _number(src, f"{prefix}.{f.name}[0]", raw[0])
            hi = _number(src, f"{prefix}.{f.name}[1]", raw[1])
            values[f.name] = (lo, hi)
        else:
            values[f.name] = _number(src, f"{prefix}.{f.name}", raw)
    return cls(**values)


def _validate(h: Helicopter, src: str) -> None:
    for group in ("body", "main_rotor", "tail_rotor"):
        obj = getattr(h, group)
        for f in fields(obj):
            v = getattr(obj, f.name)
            if not math.isfinite(v):
                raise ParameterError(f"{src}: field '{group}.{f.name}' must be finite, got {v}")
            if f.metadata["positive"] and v <= 0.0:
                raise ParameterError(f"{src}: field '{group}.{f.name}' must be > 0, got {v}")
    for group in ("main_rotor", "tail_rotor"):
        r: Rotor = getattr(h, group)
        if not 0.0 <= r.R0 < r.R1:
            raise ParameterError(
                f"{src}: field '{group}.R0' must satisfy 0 <= R0 < R1 = {r.R1}, got {r.R0}"
            )
        if r.cd < 0.0:
            raise ParameterError(f"{src}: field '{group}.cd' must be >= 0, got {r.cd}")
    if not (math.isfinite(h.g) and h.g > 0.0):
        raise ParameterError(f"{src}: field 'g' must be > 0, got {h.g}")
    for n in INPUT_NAMES:
        lo, hi = getattr(h.limits, n)
        if not lo < hi:
            raise ParameterError(f"{src}: field 'limits.{n}' needs lower < upper, got [{lo}, {hi}]")
    s = h.simplified_aero
    if s.S_TM1 == 0.0 or s.S_L1 == 0.0 or s.S_M1 == 0.0 or s.S_N2 * s.S_TT1 == 0.0:
        raise ParameterError(
            f"{src}: simplified_aero constants make Eq. (31) singular "
            "(S_L1, S_M1, S_TM1 and S_N2*S_TT1 must be non-zero)"
        )


def parse_helicopter(data: dict[str, Any], src: str) -> Helicopter:
    """Build and validate a :class:`Helicopter` from parsed TOML ``data``."""
    allowed_top = {"name", "g", "body", "main_rotor", "tail_rotor", "simplified_aero", "limits"}
    unknown = sorted(set(data) - allowed_top)
    if unknown:
        raise ParameterError(
            f"{src}: unknown key '{unknown[0]}' (allowed: {', '.join(sorted(allowed_top))})"
        )
    name = data.get("name", Path(src).stem)
    if not isinstance(name, str):
        raise ParameterError(f"{src}: field 'name' must be a string")
    h = Helicopter(
        name=name,
        g=_number(src, "g", data.get("g", 9.81)),
        body=_build(src, Body, _table(src, data, "body"), "body", {}),
        main_rotor=_build(src, Rotor, _table(src, data, "main_rotor"), "main_rotor", {}),
        tail_rotor=_build(
            src, Rotor, _table(src, data, "tail_rotor"), "tail_rotor", {"K_flap": 0.0}
        ),
        simplified_aero=_build(
            src, SimplifiedAero, _table(src, data, "simplified_aero"), "simplified_aero", {}
        ),
        limits=_build(src, InputLimits, _table(src, data, "limits"), "limits", {}),
        source=src,
    )
    for group in ("main_rotor", "tail_rotor"):
        blades = getattr(h, group).b
        if not (blades >= 1.0 and blades == math.floor(blades)):
            raise ParameterError(
                f"{src}: field '{group}.b' (number of blades) must be a positive integer, "
                f"got {blades:g}"
            )
    _validate(h, src)
    return h


def read_toml(
    source: str | Path, src: str, error: type[ValueError] = ParameterError
) -> dict[str, Any]:
    """Parse a TOML document: a file (``Path``) or its text (``str``).

    ``src`` names the document in messages. Every problem raises ``error``
    with one line: ``"<src>: cannot read file (...)"``, ``"<src>: not a UTF-8
    text file"`` or ``"<src>: invalid TOML (...)"``.
    """
    if isinstance(source, Path):
        try:
            raw = source.read_bytes()
        except OSError as exc:
            raise error(f"{src}: cannot read file ({exc.strerror})") from None
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise error(f"{src}: not a UTF-8 text file") from None
    else:
        text = source
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{src}: invalid TOML ({' '.join(str(exc).split())})") from None


def load_helicopter(source: str | Path = "paper") -> Helicopter:
    """Load a helicopter: ``"paper"`` (shipped Table 1 data) or a path to a TOML file.

    Raises
    ------
    ParameterError
        With a one-line message naming the file and the offending field.
    """
    if str(source) == "paper":
        text = resources.files("heliafc").joinpath("data/paper.toml").read_text()
        return parse_helicopter(read_toml(text, "paper.toml"), "paper.toml")
    path = Path(source)
    return parse_helicopter(read_toml(path, str(path)), str(path))
