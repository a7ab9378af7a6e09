"""Codes and carrier types of the built-in controllers: the one table the compiled
dispatch (:mod:`heliafc.control.controllers.dispatch`) and the registry
(:mod:`heliafc.control.controllers`) both read.

A controller's parameter vector reaches the kernel wrapped in its own carrier,
a one-field named tuple. numba compiles (and caches) the kernel once per
argument type, so the type of the carrier selects the controller at compile
time: a run compiles the kernel with its own controller only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "ADRC",
    "AFC_HINF",
    "CARRIERS",
    "CODE_OF",
    "HINF",
    "HINF_I",
    "INDI",
    "LQR",
    "PID",
    "TRIM",
    "carrier",
]

TRIM = 0
HINF = 1
AFC_HINF = 2
HINF_I = 3
INDI = 4
ADRC = 5
PID = 6
LQR = 7


class TrimParams(NamedTuple):
    cp: np.ndarray


class HinfParams(NamedTuple):
    cp: np.ndarray


class AfcHinfParams(NamedTuple):
    cp: np.ndarray


class HinfIParams(NamedTuple):
    cp: np.ndarray


class IndiParams(NamedTuple):
    cp: np.ndarray


class AdrcParams(NamedTuple):
    cp: np.ndarray


class PidParams(NamedTuple):
    cp: np.ndarray


class LqrParams(NamedTuple):
    cp: np.ndarray


#: The carrier type of each code.
CARRIERS: dict[int, type] = {
    TRIM: TrimParams,
    HINF: HinfParams,
    AFC_HINF: AfcHinfParams,
    HINF_I: HinfIParams,
    INDI: IndiParams,
    ADRC: AdrcParams,
    PID: PidParams,
    LQR: LqrParams,
}
#: The code of each carrier type.
CODE_OF: dict[type, int] = {cls: code for code, cls in CARRIERS.items()}


def carrier(code: int, params: np.ndarray) -> tuple[np.ndarray]:
    """The parameter vector of controller ``code`` in its carrier, as the kernel takes it."""
    return CARRIERS[code](params)
