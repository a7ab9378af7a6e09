"""Cost of one compiled controller update, and of a whole run, per controller.

Usage: ``python benchmarks/controller_update.py [--calls N] [--repeats K] [CONTROLLER ...]``
(default: every built-in controller).

- *update*: a compiled loop calls
  :func:`~heliafc.control.controllers.dispatch.controller_update` ``N`` times on a
  hover state (the run's initial state, nudged each call so nothing is hoisted out of
  the loop), restoring the controller state each call; the same loop without the call
  is subtracted. Reported: ns per call, the minimum of ``K`` repeats (process time).
- *run*: ``simulate`` of a 100 s run at 1 kHz (exp3-like: bemt rotor, full plant,
  ``record_every=0``), process time, the minimum of ``K`` repeats.

Timings are machine- and load-dependent; nothing here is asserted by the tests.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import numpy as np

from heliafc import SimConfig, load_helicopter, simulate
from heliafc._jit import jit
from heliafc.control.controllers import CONTROLLERS
from heliafc.control.controllers.codes import carrier
from heliafc.control.controllers.dispatch import controller_update
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim import kernel_layout as L
from heliafc.sim.simulate import prepare


@jit
def _loop(
    ctrl: Any,
    n: int,
    h: float,
    x0: np.ndarray,
    xc0: np.ndarray,
    u0: np.ndarray,
    Pc: np.ndarray,
    call: bool,
) -> float:
    """``n`` updates (or none with ``call`` False) on a nudged hover state."""
    x = x0.copy()
    xc = xc0.copy()
    R = np.zeros((3, 3))
    B = np.zeros((4, 4))
    work45 = np.zeros((4, 5))
    work = np.zeros(WORK_SIZE)
    ref = np.zeros(18)
    acc = np.zeros(6)
    u = u0.copy()
    u_cmd = u0.copy()
    x[0] += 0.3
    x[10] = 0.01
    quat_to_rot(x[6:10], R)
    phi, theta, psi = euler_from_rot(R)
    s = 0.0
    for k in range(n):
        x[1] = k * 1e-9
        acc[2] = k * 1e-9
        for i in range(xc.shape[0]):
            xc[i] = xc0[i]
        if call:
            controller_update(
                ctrl, k * h, h, x, R, phi, theta, psi, acc, ref, Pc, xc, u, u_cmd, work, B, work45
            )
        s += u_cmd[0] + xc[0]
    return s


def _best(fn: Any, repeats: int) -> float:
    """Minimum process time of ``repeats`` calls of ``fn``, s."""
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def update_ns(name: str, calls: int, repeats: int) -> float:
    """ns per ``controller_update`` call of controller ``name`` (see the module docstring)."""
    heli = load_helicopter("paper")
    run, data = prepare(heli, SimConfig(controller=name, duration=1.0))
    ctrl = carrier(int(run.opts[L.O_CTRL]), data.params)
    h = run.steps_per_sample * run.config.dt
    args = (h, run.x0, data.state, data.initial_inputs, run.Pc)
    _loop(ctrl, 10, *args, True)
    _loop(ctrl, 10, *args, False)
    full = _best(lambda: _loop(ctrl, calls, *args, True), repeats)
    empty = _best(lambda: _loop(ctrl, calls, *args, False), repeats)
    return (full - empty) / calls * 1e9


def run_s(name: str, repeats: int) -> float:
    """Process time of one 100 s run at 1 kHz of controller ``name``, s."""
    heli = load_helicopter("paper")
    simulate(heli, SimConfig(controller=name, duration=1.0))
    cfg = SimConfig(controller=name, duration=100.0, record_every=0)
    return _best(lambda: simulate(heli, cfg), repeats)


def main(argv: list[str] | None = None) -> int:
    """Print the update cost and the run time of each controller asked for."""
    parser = argparse.ArgumentParser(prog="benchmarks/controller_update.py", description=__doc__)
    parser.add_argument("controllers", nargs="*", default=list(CONTROLLERS))
    parser.add_argument("--calls", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=4)
    args = parser.parse_args(argv)
    print(f"{'controller':<10} {'update ns':>10} {'run 100 s':>10}")
    for name in args.controllers:
        ns = update_ns(name, args.calls, args.repeats)
        print(f"{name:<10} {ns:>10.0f} {run_s(name, args.repeats):>10.4f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
