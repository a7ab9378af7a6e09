"""``simulate``: build the flat inputs of the compiled loop, run it, wrap the result."""

from __future__ import annotations

from typing import Any

from heliafc.control.controllers import ControllerData, controller_spec
from heliafc.control.controllers.codes import carrier
from heliafc.params import Helicopter
from heliafc.sim import kernel_layout as L
from heliafc.sim.config import SimConfig
from heliafc.sim.devices_loop import run_devices
from heliafc.sim.kernel import continuous_scratch, kernel_scratch, run_continuous, run_kernel
from heliafc.sim.python_controller import simulate_python
from heliafc.sim.result import Result, make_result
from heliafc.sim.run_inputs import MAX_RECORDED_ROWS, MAX_STEPS, RunInputs, steps

__all__ = [
    "MAX_RECORDED_ROWS",
    "MAX_STEPS",
    "RunInputs",
    "prepare",
    "run_prepared",
    "simulate",
    "steps",
]


def prepare(
    helicopter: Helicopter, config: SimConfig, design: Helicopter | None = None
) -> tuple[RunInputs, ControllerData]:
    """The kernel inputs and the built registered controller of ``config.controller``."""
    spec = controller_spec(config.controller)
    run = RunInputs(helicopter, config, design, spec.code)
    if run.continuous and not spec.continuous:
        raise ValueError(f"controller {spec.name!r} has no continuous form: give a control_rate")
    return run, spec.build(run.setup())


def simulate(
    helicopter: Helicopter,
    config: SimConfig,
    design: Helicopter | None = None,
    controller: Any = None,
) -> Result:
    """Simulate one closed-loop run.

    Parameters
    ----------
    helicopter : Helicopter
        Parameters (Table 1, Sec. V, Eq. 75).
    config : SimConfig
        The run: controller, plant, rotor model, step, rate, scenario.
    design : Helicopter, optional
        The parameters the controller believes (its design model, Eq. 12,
        30, 31, 62). Default: the same as ``helicopter``. Give the nominal
        helicopter here and a perturbed one as ``helicopter`` to study
        parameter errors the controller does not know about.
    controller : object, optional
        A controller written in Python, used instead of ``config.controller``:
        any object with ``reset(setup)`` and ``update(t, m) -> 4 inputs``
        (:mod:`heliafc.sim.python_controller`), run at ``config.control_rate``.

    Returns
    -------
    Result
        Never raises for a run that diverges: ``status`` says so, with the
        reason and the time.
    """
    if controller is not None:
        return simulate_python(helicopter, config, design, controller)
    run, data = prepare(helicopter, config, design)
    return run_prepared(config, run, data)


def run_prepared(config: SimConfig, run: RunInputs, data: ControllerData) -> Result:
    """Run the kernel on the prepared inputs of :func:`prepare` (the per-run path)."""
    args = (
        run.P,
        run.Pc,
        run.opts,
        config.dt,
        run.x0,
        data.initial_inputs,
        run.ref0,
        run.ref_sines,
        run.dist,
        run.air,
        run.wind,
        run.noise,
        carrier(int(run.opts[L.O_CTRL]), data.params),
        data.state,
        run.out,
        run.metrics,
    )
    # numba dispatchers, typed by their Python signatures; the devices loop only when a
    # run has servos, first-order flapping or an IMU, the continuous loop only for a
    # continuous run (chosen once per run, so neither is compiled for runs without them)
    if run.devices:
        devices: Any = run_devices
        status, t_end, n_done = devices(*args, run.dev, run.dev_noise)
    elif run.continuous:
        continuous: Any = run_continuous
        scratch = continuous_scratch(run.x0, data.state, data.initial_inputs)
        status, t_end, n_done = continuous(*args, scratch)
    else:
        kernel: Any = run_kernel
        scratch = kernel_scratch(run.x0, data.state, data.initial_inputs)
        status, t_end, n_done = kernel(*args, scratch)
    return make_result(
        config, int(status), float(t_end), run.out[:n_done], run.metrics, run.recorded_wind(n_done)
    )
