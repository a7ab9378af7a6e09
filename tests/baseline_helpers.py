"""Helpers shared by the baseline tests: a built-in controller that keeps its state after each
sample, and a tuning file written from a design with some fields changed."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from heliafc.sim.python_controller import BuiltinController


class StateRecorder(BuiltinController):
    """A registered controller's compiled update driven from Python, keeping its state after
    each sample."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.states: list[np.ndarray] = []

    def update(self, t: float, m: Any) -> np.ndarray:
        u = super().update(t, m)
        self.states.append(self.xc.copy())
        return u


def tuning_file(tmp_path: Path, design: ModuleType, name: str, **changes: object) -> str:
    """A tuning file of ``name`` in ``tmp_path``: ``design``'s tuning with ``changes``."""
    path = tmp_path / f"{name}.toml"
    path.write_text(design.tuning_text(replace(design.design_tuning(), **changes)))
    return str(path)
