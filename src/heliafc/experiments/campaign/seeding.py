"""Parameter ranges (``--vary``) and the seeds and draws of each run.

Everything derives from one integer ``seed`` through
:class:`numpy.random.SeedSequence` spawn keys, so a run's inputs depend only on
``(seed, run id)``, never on the number of runs, workers or chunking:

* noise seed of run ``i``: ``SeedSequence(seed, spawn_key=(0, i))``, i.e. the
  ``i``-th child of the first child of ``SeedSequence(seed)``, reduced to a
  32-bit integer (recorded in the table);
* parameter draw of run ``i``, parameter ``p``:
  ``SeedSequence(seed, spawn_key=(1, i, crc32(p)))``, one uniform variate
  ``u`` in [-1, 1), value ``nominal * (1 + range * u)``. Adding or removing
  another ``--vary`` leaves the draws of ``p`` unchanged.
"""

from __future__ import annotations

import re
import zlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from heliafc.experiments.campaign.errors import CampaignError
from heliafc.params import Helicopter, scalar_parameter_names

__all__ = [
    "ALIASES",
    "VarySpec",
    "as_vary",
    "draw_parameters",
    "get_parameter",
    "parse_vary",
    "run_seed",
]

#: Friendly names accepted by ``--vary`` besides :func:`heliafc.params.scalar_parameter_names`.
ALIASES: dict[str, str] = {"mass": "m"}

_VARY_RE = re.compile(
    r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*%\s*$"
)


@dataclass(frozen=True)
class VarySpec:
    """A relative uniform range of one scalar helicopter parameter.

    Parameters
    ----------
    name : str
        Canonical parameter name (an entry of :func:`~heliafc.params.scalar_parameter_names`).
    rel : float
        Half-width relative to the nominal value: the value is drawn uniformly
        in ``nominal * [1 - rel, 1 + rel)``; ``0 < rel < 1``.
    """

    name: str
    rel: float

    def __str__(self) -> str:
        return f"{self.name}={self.rel * 100.0:.12g}%"


def parse_vary(text: str) -> VarySpec:
    """Parse one ``--vary`` argument such as ``"mass=10%"``, ``"Ixx=20%"``, ``"S_TM1=5%"``.

    Parameters
    ----------
    text : str
        ``NAME=PCT%`` with ``NAME`` a scalar parameter name (or ``mass``) and
        ``0 < PCT < 100``.

    Returns
    -------
    VarySpec

    Raises
    ------
    CampaignError
        One line naming the argument and what is allowed.
    """
    m = _VARY_RE.match(text)
    if m is None:
        raise CampaignError(
            f"--vary {text!r}: expected NAME=PCT% with 0 < PCT < 100, e.g. mass=10% or Ixx=20%"
        )
    raw, pct = m.group(1), float(m.group(2))
    names = scalar_parameter_names()
    name = ALIASES.get(raw, raw)
    if name not in names:
        allowed = ", ".join([*ALIASES, *names])
        raise CampaignError(f"--vary {text!r}: unknown parameter {raw!r} (allowed: {allowed})")
    if not 0.0 < pct < 100.0:
        raise CampaignError(f"--vary {text!r}: range must satisfy 0 < PCT < 100, got {pct:g}%")
    return VarySpec(name=name, rel=pct / 100.0)


def as_vary(vary: Iterable[str | VarySpec]) -> tuple[VarySpec, ...]:
    """Ranges from ``--vary`` texts or :class:`VarySpec` objects; each parameter at most once.

    Raises
    ------
    CampaignError
        A malformed range, or a parameter given twice (``mass`` and ``m`` count as one).
    """
    specs = tuple(v if isinstance(v, VarySpec) else parse_vary(v) for v in vary)
    seen: set[str] = set()
    for s in specs:
        if s.name in seen:
            raise CampaignError(f"--vary {s}: parameter {s.name!r} is given more than once")
        seen.add(s.name)
    return specs


def get_parameter(helicopter: Helicopter, name: str) -> float:
    """Nominal value of a scalar parameter, by the names of :meth:`Helicopter.replace`.

    Raises
    ------
    CampaignError
        ``name`` is no scalar parameter of the helicopter.
    """
    if name == "g":
        return float(helicopter.g)
    for group, prefix in (("main_rotor", "main_"), ("tail_rotor", "tail_")):
        if name.startswith(prefix) and hasattr(getattr(helicopter, group), name[len(prefix) :]):
            return float(getattr(getattr(helicopter, group), name[len(prefix) :]))
    for group in ("body", "simplified_aero"):
        if hasattr(getattr(helicopter, group), name):
            return float(getattr(getattr(helicopter, group), name))
    raise CampaignError(f"unknown helicopter parameter {name!r}")


def run_seed(seed: int, run_id: int) -> int:
    """Noise seed of run ``run_id`` of a campaign seeded with ``seed`` (32-bit integer).

    ``SeedSequence(seed, spawn_key=(0, run_id))``: the ``run_id``-th child of
    ``SeedSequence(seed).spawn(2)[0]``.
    """
    ss = np.random.SeedSequence(seed, spawn_key=(0, run_id))
    return int(ss.generate_state(1, np.uint32)[0])


def draw_parameters(
    seed: int, run_id: int, vary: Sequence[VarySpec], nominal: Mapping[str, float]
) -> dict[str, float]:
    """Parameter values of run ``run_id``: ``nominal * (1 + rel * u)``, ``u ~ U[-1, 1)``.

    Parameters
    ----------
    seed, run_id : int
        Campaign seed and run id.
    vary : sequence of VarySpec
        The ranges; each parameter has its own stream,
        ``SeedSequence(seed, spawn_key=(1, run_id, crc32(name)))``.
    nominal : mapping
        Nominal value of each varied parameter.

    Returns
    -------
    dict
        ``{name: value}`` in the order of ``vary``.
    """
    out: dict[str, float] = {}
    for spec in vary:
        key = zlib.crc32(spec.name.encode())
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1, run_id, key)))
        u = float(rng.uniform(-1.0, 1.0))
        out[spec.name] = float(nominal[spec.name]) * (1.0 + spec.rel * u)
    return out
