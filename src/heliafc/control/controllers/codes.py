"""Dispatch codes of the built-in controllers: the one table the compiled dispatch
(:mod:`heliafc.control.controllers.dispatch`) and the registry
(:mod:`heliafc.control.controllers`) both read."""

from __future__ import annotations

__all__ = ["ADRC", "AFC_HINF", "HINF", "HINF_I", "INDI", "LQR", "PID", "TRIM"]

TRIM = 0
HINF = 1
AFC_HINF = 2
HINF_I = 3
INDI = 4
ADRC = 5
PID = 6
LQR = 7
