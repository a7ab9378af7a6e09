"""``simulate_batch``: many runs in one call, each result equal to :func:`simulate`'s.

The runs of a campaign differ only in their seed and in the parameters of the plant; this
is the entry point campaigns, ``compare`` and the studies use for them. Runs that share a
configuration go through the batched kernel (:mod:`heliafc.sim.batch_kernel`), up to
:data:`~heliafc.sim.batch_lanes.LANES` at a time with the plant vectorized across them; the
others (continuous mode, wind, servos / flapping / IMU, the printed rotor, a run with no
partner) through the per-run kernel. Either way ``result[i]`` is bit for bit what
:func:`simulate` returns (docs/architecture.md, "The batched kernel").
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from heliafc.control.controllers import ControllerData
from heliafc.control.controllers.codes import carrier
from heliafc.control.controllers.hinf import C_AFC
from heliafc.model.air import StillAir
from heliafc.model.layout import N_PARAM
from heliafc.model.loads import DESIGN, ROTOR_BEMT, ROTOR_LINEAR
from heliafc.params import Helicopter
from heliafc.sim import kernel_layout as L
from heliafc.sim.batch_kernel import batch_scratch, run_batch_kernel
from heliafc.sim.batch_lanes import LANES, N_ROWS, lanes_full_bemt
from heliafc.sim.config import SimConfig
from heliafc.sim.result import Result, make_result
from heliafc.sim.run_inputs import RunInputs
from heliafc.sim.simulate import prepare, run_prepared

__all__ = ["LANES", "batchable", "simulate_batch", "vectorization_report"]

Prepared = tuple[int, RunInputs, ControllerData]


def batchable(run: RunInputs) -> bool:
    """Whether the batched kernel takes a run: sampled mode, still air, no servos,
    first-order flapping or IMU, the bemt or linear rotor or the design plant."""
    plant, rotor = int(run.opts[L.O_PLANT]), int(run.opts[L.O_ROTOR])
    return (
        not run.continuous
        and not run.devices
        and isinstance(run.air, StillAir)
        and (plant == DESIGN or rotor in (ROTOR_BEMT, ROTOR_LINEAR))
    )


def _key(run: RunInputs, data: ControllerData) -> tuple[Any, ...]:
    """What the runs of one batch share (everything but the plant's parameters, the initial
    state and inputs, the controller's state and the noise)."""

    def b(a: np.ndarray) -> tuple[tuple[int, ...], bytes]:
        return a.shape, np.ascontiguousarray(a).tobytes()

    return (
        run.config.dt,
        b(run.opts),
        b(run.Pc),
        b(run.ref0),
        b(run.ref_sines),
        b(run.dist),
        b(data.params),
        data.state.shape,
        run.noise.shape,
        run.out.shape,
    )


#: The noise tables last stacked for a batch, and their stack: a campaign runs each batch of
#: seeds through every controller in turn, and the kernel only reads the stack.
_last_stack: dict[tuple[int, ...], tuple[list[np.ndarray], np.ndarray]] = {}


def _stacked_noise(tables: list[np.ndarray]) -> np.ndarray:
    """``np.stack(tables)``, the previous stack again when the same table objects come
    again in the same order (the run inputs keep each seed's table, :mod:`heliafc.sim.run_inputs`)."""
    key = tuple(id(t) for t in tables)
    kept = _last_stack.get(key)
    if kept is None:
        _last_stack.clear()
        kept = _last_stack[key] = (tables, np.stack(tables))  # the tables held: ids stay theirs
    return kept[1]


def _run_group(group: list[Prepared], results: list[Result | None]) -> None:
    """The runs of ``group`` (one key, at most LANES) through the batched kernel."""
    if len(group) == 1:
        i, run, data = group[0]
        results[i] = run_prepared(run.config, run, data)
        return
    first, firstd = group[0][1], group[0][2]
    n = len(group)
    out = np.zeros((n, *first.out.shape))
    metrics = np.zeros((n, L.N_METRICS))
    result = np.zeros((n, 3))
    xc = np.stack([d.state for _, _, d in group])
    kernel: Any = run_batch_kernel
    kernel(
        np.stack([r.P for _, r, _ in group]),
        first.Pc,
        first.opts,
        first.config.dt,
        np.stack([r.x0 for _, r, _ in group]),
        np.stack([d.initial_inputs for _, _, d in group]),
        first.ref0,
        first.ref_sines,
        first.dist,
        first.air,
        _stacked_noise([r.noise for _, r, _ in group]),
        carrier(int(first.opts[L.O_CTRL]), firstd.params),
        xc,
        out,
        metrics,
        result,
        batch_scratch(n),
    )
    for b, (i, run, _) in enumerate(group):
        n_rec = int(result[b, 2])
        results[i] = make_result(
            run.config,
            int(result[b, 0]),
            float(result[b, 1]),
            out[b, :n_rec],
            metrics[b],
            run.recorded_wind(n_rec),
        )


def simulate_batch(
    helicopters: Sequence[Helicopter],
    configs: Sequence[SimConfig],
    design: Helicopter | None = None,
) -> list[Result]:
    """Simulate the runs ``(helicopters[i], configs[i])``, all with the design model
    ``design``; ``result[i]`` equals ``simulate(helicopters[i], configs[i], design)``.

    Parameters
    ----------
    helicopters : sequence of Helicopter
        The plant of each run (truth).
    configs : sequence of SimConfig
        The configuration of each run, as long as ``helicopters``.
    design : Helicopter, optional
        The model every run's controller believes; default: each run's own plant.

    Returns
    -------
    list of Result
        In the order of the runs; a run that diverges has its status, as with
        :func:`simulate`.

    Notes
    -----
    Runs are prepared (noise drawn, controller built) as they are met and handed to the
    kernel :data:`LANES` at a time, so memory stays that of a few runs. Invalid input raises
    as :func:`simulate` does, before any run of its group is simulated.
    """
    if len(helicopters) != len(configs):
        raise ValueError(
            f"simulate_batch: {len(helicopters)} helicopters for {len(configs)} configs"
        )
    results: list[Result | None] = [None] * len(configs)
    pending: dict[tuple[Any, ...], list[Prepared]] = {}
    for i, (h, c) in enumerate(zip(helicopters, configs, strict=True)):
        run, data = prepare(h, c, design)
        if not batchable(run):
            results[i] = run_prepared(c, run, data)
            continue
        key = _key(run, data)
        group = pending.setdefault(key, [])
        group.append((i, run, data))
        if len(group) == LANES:
            _run_group(pending.pop(key), results)
    for group in pending.values():
        _run_group(group, results)
    return [r for r in results if r is not None]


_PACKED = re.compile(r"\bv(?:add|sub|mul|div|sqrt|min|max|fn?m(?:add|sub)\d+)pd\b")
_SCALAR = re.compile(r"\bv(?:add|sub|mul|div|sqrt|min|max|fn?m(?:add|sub)\d+)sd\b")


def _count(func: Any, *args: Any) -> dict[str, Any]:
    """Packed and scalar double-precision arithmetic in the assembly of an uncached
    compilation of ``func`` (whose assembly numba keeps) for ``args``."""
    from numba import njit

    fresh: Any = njit(error_model="numpy")(getattr(func, "py_func", func))
    fresh(*args)
    asm = "\n".join(fresh.inspect_asm().values())
    packed, scalar = len(_PACKED.findall(asm)), len(_SCALAR.findall(asm))
    name = f"{func.__module__}.{getattr(func, '__name__', repr(func))}"
    return {"function": name, "packed": packed, "scalar": scalar, "vectorized": packed > scalar}


def vectorization_report() -> dict[str, Any]:
    """Whether the batched kernel's loops over the runs vectorized: the double-precision
    arithmetic instructions of their assembly, packed (``v...pd``) against scalar
    (``v...sd``), for the truth plant's right-hand side with the bemt rotor, the
    ``hinf`` / ``afc_hinf`` control law and disturbance estimate and the AFC prefilter.

    Returns
    -------
    dict
        ``lanes`` (runs per batch), ``functions`` (per loop: ``function``, ``packed``,
        ``scalar`` instruction counts and ``vectorized``: packed instructions outnumber
        the scalar ones) and ``vectorized`` (every loop did).
    """
    from heliafc.model.air import STILL
    from heliafc.sim.batch_control import lanes_estimate, lanes_fl_law
    from heliafc.sim.batch_prefilter import N_POS, lanes_prefilter

    S = np.zeros(N_ROWS * LANES)
    Pt = (1.0,) * N_PARAM
    rows = [
        _count(lanes_full_bemt, S, STILL, (0.0,) * 9),
        _count(lanes_estimate, S, Pt),
        _count(lanes_fl_law, S, Pt, (0.0,) * 18, (0.0,) * C_AFC),
        _count(lanes_prefilter, S, (0.0,) * N_POS, (0.0,) * 3),
    ]
    return {"lanes": LANES, "functions": rows, "vectorized": all(r["vectorized"] for r in rows)}
