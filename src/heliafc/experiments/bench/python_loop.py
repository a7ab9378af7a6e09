"""The cost of a controller written in Python: the loop of
:mod:`heliafc.sim.python_controller` per sample, beside the compiled kernel's.

Three runs of the paper scenario (exp3, bemt, 1 ms, 1 kHz): a Python controller
that only returns the hover inputs (the loop's own cost: measurement, reference,
limits, the compiled plant advance), the built-in ``afc_hinf`` wrapped as a Python
controller (``BuiltinController``: the same loop plus one compiled controller call),
and ``afc_hinf`` in the compiled kernel.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

import numpy as np

from heliafc.control.controllers import ControllerSetup
from heliafc.experiments.bench.configs import headline_config
from heliafc.experiments.bench.measure import Context, stats, timed
from heliafc.sim.python_controller import BuiltinController, Measurement
from heliafc.sim.simulate import simulate

__all__ = ["HoldHover", "python_section", "python_stage"]


class HoldHover:
    """A Python controller that holds the design model's hover inputs (no control work; on
    the bemt truth model the vehicle then leaves the envelope: the samples it ran count)."""

    def reset(self, setup: ControllerSetup) -> None:
        self.u = np.array(setup.hover_inputs, dtype=float)

    def update(self, t: float, m: Measurement) -> np.ndarray:
        return self.u


def python_stage(ctx: Context) -> dict[str, Any]:
    """Per-sample cost of the Python loop, with and without a controller call."""
    h, duration, repeat = ctx.helicopter, ctx.plan.headline_s, ctx.plan.repeat
    cfg = headline_config(duration, controller="afc_hinf")
    rate = float(cfg.control_rate or 0.0)
    out: dict[str, Any] = {"duration_s": duration}
    runs: dict[str, Callable[[], Any]] = {
        "python_hold": lambda: simulate(h, cfg, controller=HoldHover()),
        "python_afc_hinf": lambda: simulate(h, cfg, controller=BuiltinController("afc_hinf")),
        "kernel_afc_hinf": functools.partial(simulate, h, cfg),
    }
    warm = dataclasses.replace(cfg, duration=0.01)
    simulate(h, warm, controller=HoldHover())
    simulate(h, warm)
    for name, fn in runs.items():
        ctx.progress(name)
        walls, res = timed(fn, repeat)
        samples = max(1, round(res.t_end * rate))  # a run that ends early has fewer samples
        out[name] = {
            **stats(walls),
            "samples": samples,
            "status": res.status.value,
            "per_sample_us": min(walls) / samples * 1e6,
        }
    return out


def python_section(res: dict[str, Any]) -> list[str]:
    """The Python controller loop beside the kernel."""
    p = res["python"]
    rows = (
        ("Python controller holding the hover inputs (the loop alone)", "python_hold"),
        ("built-in afc_hinf as a Python controller", "python_afc_hinf"),
        ("afc_hinf in the compiled kernel", "kernel_afc_hinf"),
    )
    lines = [
        f"### Controllers written in Python (exp3, bemt, {p['duration_s']:g} s at 1 kHz)",
        "",
        "| loop | best run | samples | status | per sample |",
        "|---|---|---|---|---|",
    ]
    for label, key in rows:
        e = p[key]
        lines.append(
            f"| {label} | {e['best_s']:.3g} s | {e['samples']} | {e['status']} "
            f"| {e['per_sample_us']:.3g} us |"
        )
    return [*lines, ""]
