"""``lqr``: LQR on the hover linearization (docs/baselines.md, section lqr)."""

from __future__ import annotations

import tomllib
from dataclasses import replace

import numpy as np
import pytest

from heliafc import SimConfig, load_helicopter, load_scenario, simulate
from heliafc.control.controllers import lqr, lqr_tuning
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.control.hover_linearization import (
    disturbance_table,
    euler_rhs,
    hover_linearization,
    jacobian,
    plant_state,
)
from heliafc.control.lqr_design import position_bandwidth, yaw_modes
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.layout import pack_params
from heliafc.sim.run_inputs import hover_inputs
from heliafc.sim.simulate import prepare
from heliafc.sim.status import Status

HELI = load_helicopter("paper")
P = pack_params(HELI)
U0 = hover_inputs(HELI)


def _shipped_gain() -> np.ndarray:
    path = shipped_tuning_path("lqr")
    with open(path, "rb") as fh:
        return lqr.read_gain(tomllib.load(fh), path)


def test_hover_linearization_matches_finite_differences_of_the_compiled_design_model() -> None:
    A, B, E = hover_linearization(HELI)
    xi0 = np.zeros(12)
    assert np.max(np.abs(euler_rhs(P, xi0, U0))) < 1e-12  # hover is an equilibrium
    np.testing.assert_allclose(jacobian(lambda xi: euler_rhs(P, xi, U0), xi0), A, atol=1e-7)
    np.testing.assert_allclose(jacobian(lambda u: euler_rhs(P, xi0, u), U0), B, atol=1e-6)
    Ed = jacobian(lambda d: euler_rhs(P, xi0, U0, disturbance_table(d)), np.zeros(6))
    np.testing.assert_allclose(Ed, E, atol=1e-7)


def test_shipped_tuning_is_what_the_design_writes() -> None:
    # A Riccati solution: deterministic to rounding; 1e-8 catches a change of rule or a hand edit.
    regenerated = tomllib.loads(lqr_tuning.tuning_text())
    with open(shipped_tuning_path("lqr"), "rb") as fh:
        shipped = tomllib.load(fh)
    assert regenerated.keys() == shipped.keys()
    for key, value in shipped.items():
        np.testing.assert_allclose(regenerated[key], value, rtol=1e-8, atol=1e-12, err_msg=key)


def test_tuning_rule_position_and_yaw_bandwidths() -> None:
    d = lqr_tuning.design()
    bw_pos, bw_yaw = paper_bandwidths()
    assert d.bandwidth == pytest.approx(bw_pos, rel=1e-9)
    lam, yaw = yaw_modes(d.closed_loop)
    assert yaw.sum() == 2 and np.all(lam.real < 0.0)
    # reported, not tuned: the slowest yaw pole sits at -r_max / psi_max = -bw_yaw
    assert np.min(np.abs(lam[yaw])) == pytest.approx(bw_yaw, rel=1e-3)
    np.testing.assert_allclose(np.sort_complex(d.poles), np.sort_complex(lam), rtol=1e-8)


def _closed_loop_jacobian(psi0: float) -> np.ndarray:
    """Finite-difference Jacobian of the design plant under the compiled law, about hover."""
    cfg = SimConfig(controller="lqr", plant="design", reference_yaw=psi0, duration=1.0)
    _, data = prepare(HELI, cfg)
    ref = np.zeros(18)
    ref[3] = psi0
    work, u = np.zeros(256), np.zeros(4)

    def field(xi: np.ndarray) -> np.ndarray:
        assert lqr.lqr_update(plant_state(xi), xi[6], xi[7], xi[8], ref, data.params, u, work)
        return euler_rhs(P, xi, u)

    xi0 = np.zeros(12)
    xi0[8] = psi0
    assert np.max(np.abs(field(xi0))) < 1e-12
    return jacobian(field, xi0)


@pytest.mark.parametrize("psi0", [0.0, 1.0])
def test_closed_loop_poles_python_control_against_the_simulated_law(psi0: float) -> None:
    d = lqr_tuning.design()  # poles from control.lqr
    lam = np.linalg.eigvals(_closed_loop_jacobian(psi0))
    for z in d.poles:
        assert np.min(np.abs(lam - z)) < 1e-5 * abs(z), z
    A, B, _ = hover_linearization(HELI)
    assert position_bandwidth(A - B @ _shipped_gain()) == pytest.approx(paper_bandwidths()[0])


def _steady_error(d: np.ndarray) -> np.ndarray:
    cfg = SimConfig(
        controller="lqr",
        plant="design",
        duration=20.0,
        initial_position=(0.0, 0.0, 0.0),
        initial_yaw=0.0,
        disturbances=(
            DisturbanceSpec("force_step", 0.5, (d[0], d[1], d[2])),
            DisturbanceSpec("moment_step", 0.5, (d[3], d[4], d[5])),
        ),
        record_every=100,
    )
    r = simulate(HELI, cfg)
    assert r.status is Status.OK
    return np.concatenate([r.position_error[-1], r.euler[-1]])


def test_dc_error_under_step_force_and_moment_is_the_closed_form() -> None:
    A, B, E = hover_linearization(HELI)
    Acl = A - B @ _shipped_gain()
    d = np.array([2.0, -1.5, 1.0, 0.05, -0.05, 0.1])
    rel = []
    for scale in (1.0, 0.5):
        xss = -np.linalg.solve(Acl, E @ (scale * d))  # steady state of the linear closed loop
        sim = _steady_error(scale * d)
        rel.append(np.linalg.norm(sim[:3] - xss[:3]) / np.linalg.norm(xss[:3]))
        # The linearization drops terms of second order in the steady tilt (sin, cos of the
        # attitude in R e_z): relative to the first-order terms they are of the order of
        # the tilt in radians, so the steady errors agree to that relative tolerance.
        tilt = float(np.linalg.norm(xss[6:8]))
        assert rel[-1] < tilt, (rel[-1], tilt)
        assert sim[5] == pytest.approx(xss[8], rel=tilt)  # yaw
    # and the difference is that nonlinearity: it halves with the disturbance
    assert rel[1] < 0.6 * rel[0]


def test_a_diverging_run_ends_with_a_status() -> None:
    cfg = SimConfig(
        controller="lqr",
        plant="design",
        saturate=True,
        duration=20.0,
        disturbances=(DisturbanceSpec("force_step", 1.0, (3000.0, 0.0, -3000.0)),),
        record_every=0,
    )
    r = simulate(HELI, cfg)
    assert r.status is Status.DIVERGED and r.reason
    assert r.t_end < 20.0


def test_paper_experiment_on_the_truth_plant() -> None:
    cfg = replace(load_scenario("exp3").sim_config("lqr"), record_every=0)
    r = simulate(HELI, cfg)
    assert r.status is Status.OK


def test_a_bad_tuning_file_names_the_file_and_the_field(tmp_path) -> None:  # noqa: ANN001
    text = shipped_tuning_path("lqr").read_text(encoding="utf-8")
    bad = tmp_path / "lqr.toml"
    bad.write_text(text.replace("K_theta_T = [", "K_theta_T = [1.0, "), encoding="utf-8")
    cfg = SimConfig(controller="lqr", duration=1.0, tunings=(("lqr", str(bad)),))
    with pytest.raises(ValueError, match=r"lqr\.toml: field 'K_theta_T' must be a list of 12"):
        simulate(HELI, cfg)
    bad.write_text("\n".join(text.splitlines()[:-1]), encoding="utf-8")
    with pytest.raises(ValueError, match="field 'K_theta_T' is required"):
        simulate(HELI, cfg)
