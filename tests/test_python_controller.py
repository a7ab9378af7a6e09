"""Controllers written in Python (heliafc.sim.python_controller) and the heading status."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from heliafc import SimConfig, load_helicopter, simulate
from heliafc.control.controllers import CONTROLLERS, REGISTRY, ControllerSetup, controller_spec
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.sim import ExitReason, Status
from heliafc.sim.python_controller import BuiltinController, Measurement

H = load_helicopter("paper")


class Hover:
    """A hand-written PD hover controller on the design model: a test controller that shares
    no code with the built-in ones (small-angle hover, Eq. 12 and 30 inverted by hand)."""

    def reset(self, setup: ControllerSetup) -> None:
        self.setup = setup
        self.calls = 0
        a = setup.design.simplified_aero
        self.a, self.u0 = a, setup.hover_inputs.copy()
        self.m, self.g = setup.design.body.m, setup.design.g
        self.I = (setup.design.body.Ixx, setup.design.body.Iyy, setup.design.body.Izz)

    def update(self, t: float, m: Measurement) -> np.ndarray:
        self.calls += 1
        assert m.t == t
        e = m.position - m.ref_position
        ev = m.velocity - m.ref_velocity
        # desired NED acceleration, then tilt and thrust for it (small angles, yaw ~ 0)
        acc = -4.0 * e - 3.0 * ev
        thrust = self.m * (self.g - acc[2])
        theta_d, phi_d = -acc[0] / self.g, acc[1] / self.g
        phi, theta, psi = m.euler
        p, q, r = m.omega
        L = self.I[0] * (-100.0 * (phi - phi_d) - 20.0 * p)
        M = self.I[1] * (-100.0 * (theta - theta_d) - 20.0 * q)
        N = self.I[2] * (-9.0 * (psi - m.ref_yaw) - 6.0 * r)
        a = self.a
        thM = (thrust - a.S_TM2) / a.S_TM1  # Eq. (30) inverted by hand, as (31)
        QM = a.S_QM1 * thM + a.S_QM2
        b1s = (L - a.S_L2 * QM) / a.S_L1
        thT = ((N - a.S_N1 * QM) / a.S_N2 - a.S_TT2) / a.S_TT1
        a1s = (M - a.S_M2 * thrust - a.S_M3 * (a.S_QT1 * thT + a.S_QT2)) / a.S_M1
        return np.array([a1s, b1s, thM, thT])


def _cfg(**kw: Any) -> SimConfig:
    base: dict[str, Any] = {"plant": "design", "duration": 6.0, "accel_noise_variance": 0.0}
    base.update(kw)
    return SimConfig(**base)


def test_python_controller_hovers_to_the_set_point() -> None:
    ctl = Hover()
    r = simulate(H, _cfg(initial_position=(0.5, -0.3, 0.2), initial_yaw=0.2), controller=ctl)
    assert r.status is Status.OK
    assert r.metrics["final_position_error_m"] < 0.02
    assert r.metrics["final_yaw_error_rad"] < 0.02
    assert ctl.calls == 6000  # one update per 1 ms sample


def test_python_controller_setup_carries_the_design_model() -> None:
    ctl = Hover()
    heavy = H.replace(m=11.0)
    simulate(heavy, _cfg(duration=0.01, control_rate=200.0, dt=1e-3), design=H, controller=ctl)
    s = ctl.setup
    assert s.helicopter is heavy and s.design is H
    assert s.control_period == pytest.approx(5e-3)
    # hover inputs of the design model: Eq. (31) at T_M = m g (checked by Eq. 30 forward)
    a = H.simplified_aero
    assert a.S_TM1 * s.hover_inputs[2] + a.S_TM2 == pytest.approx(H.body.m * H.g, rel=1e-12)


@pytest.mark.parametrize("name", ["hinf", "afc_hinf", "trim"])
def test_builtin_through_the_python_loop_equals_the_kernel_wiring(name: str) -> None:
    """Wiring: the same compiled controller, driven by the Python loop or by the kernel's
    loop (two loop implementations), gives the same run bit for bit."""
    cfg = SimConfig(
        controller=name,
        duration=3.0,
        disturbances=(DisturbanceSpec("force_step", 1.0, (2.0, -1.0, 1.0)),),
        saturate=True,
    )
    a = simulate(H, cfg)
    b = simulate(H, cfg, controller=BuiltinController(name))
    assert a.status is b.status
    assert a.metrics == b.metrics
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.inputs, b.inputs)
    np.testing.assert_array_equal(a.accel_measured, b.accel_measured)


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [math.nan, 0.0, 0.0, 0.0], "abcd"])
def test_malformed_output_is_a_status(bad: Any) -> None:
    class Bad(Hover):
        def update(self, t: float, m: Measurement) -> Any:
            return bad if t > 0.5 else super().update(t, m)

    r = simulate(H, _cfg(duration=2.0), controller=Bad())
    assert r.status is Status.DIVERGED and r.exit is ExitReason.CONTROLLER_ERROR
    assert 0.5 < r.t_end < 0.51


def test_controller_exceptions_propagate_and_bad_objects_are_refused() -> None:
    class Raises(Hover):
        def update(self, t: float, m: Measurement) -> Any:
            raise RuntimeError("my bug")

    with pytest.raises(RuntimeError, match="my bug"):
        simulate(H, _cfg(), controller=Raises())
    with pytest.raises(TypeError, match="reset"):
        simulate(H, _cfg(), controller=object())
    with pytest.raises(ValueError, match="control_rate"):
        simulate(H, _cfg(control_rate=None), controller=Hover())


def test_registry() -> None:
    assert CONTROLLERS == tuple(REGISTRY)
    assert {"trim", "hinf", "afc_hinf"} <= set(CONTROLLERS)
    assert len({s.code for s in REGISTRY.values()}) == len(REGISTRY)
    with pytest.raises(ValueError, match="allowed: .*afc_hinf"):
        controller_spec("nope")
    with pytest.raises(ValueError, match="unknown controller"):
        simulate(H, SimConfig(controller="nope", duration=1.0))


def test_heading_lost_against_the_unwrapped_recorded_heading() -> None:
    """H-infinity alone on the bemt rotor turns away from its heading: the kernel's running
    unwrapped error against numpy's unwrap of the recorded heading."""
    r = simulate(H, SimConfig(controller="hinf", rotor="bemt", duration=8.0))
    assert r.exit is ExitReason.COMPLETED and r.status is Status.HEADING_LOST
    err = np.unwrap(r.euler[:, 2] - r.reference[:, 3])
    first = r.t[np.argmax(np.abs(err) > math.pi)]
    assert r.metrics["heading_lost_time_s"] == pytest.approx(first, abs=1.5e-3)
    assert r.metrics["max_abs_heading_error_rad"] == pytest.approx(np.max(np.abs(err)), rel=1e-9)
    ok = simulate(H, SimConfig(controller="afc_hinf", rotor="bemt", duration=8.0))
    assert ok.status is Status.OK and ok.metrics["heading_lost_time_s"] is None
    assert r.summary()["status"] == "heading_lost"


def test_the_example_of_docs_controllers_runs() -> None:
    from pathlib import Path

    text = (Path(__file__).parents[1] / "docs" / "controllers.md").read_text()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    namespace: dict[str, Any] = {}
    exec(
        compile(code.replace("duration=10.0", "duration=0.5"), "controllers.md", "exec"), namespace
    )
    assert namespace["result"].exit is ExitReason.COMPLETED
