"""Closed-loop simulation: configuration, compiled kernel, results."""

from heliafc.sim.config import CONTROLLERS, PLANTS, ROTORS, SimConfig
from heliafc.sim.result import ExitReason, Result, Status
from heliafc.sim.simulate import simulate

__all__ = [
    "CONTROLLERS",
    "PLANTS",
    "ROTORS",
    "ExitReason",
    "Result",
    "SimConfig",
    "Status",
    "simulate",
]
