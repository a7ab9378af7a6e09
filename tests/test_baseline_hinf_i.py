"""``hinf_i``: H-infinity with integral action (docs/baselines.md, section hinf_i)."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace

import control
import numpy as np
import pytest

from heliafc import SimConfig, load_helicopter, load_scenario, simulate
from heliafc.control import hinf, hinf_integral
from heliafc.control.controllers import hinf_i, hinf_i_tuning
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.control.hover_linearization import euler_rhs, jacobian, plant_state
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.layout import P_LIM_HI, P_LIM_LO, pack_params
from heliafc.model.rigid_body import quat_to_rot
from heliafc.sim.simulate import prepare
from heliafc.sim.status import Status

HELI = load_helicopter("paper")
FORCE_MOMENT = (
    DisturbanceSpec("force_step", 0.5, (2.0, -1.5, 1.0)),
    DisturbanceSpec("moment_step", 0.5, (0.05, -0.05, 0.1)),
)


def _shipped() -> dict:
    with open(shipped_tuning_path("hinf_i"), "rb") as fh:
        return tomllib.load(fh)


def _designs() -> list[tuple[hinf.Channel, np.ndarray, float, float]]:
    """(augmented channel, shipped K_a, target bandwidth, shipped decay) per channel."""
    data = _shipped()
    out = []
    for base, key, target, decay in (
        (hinf.position_channel(), "position_gain", paper_bandwidths()[0], "position_decay"),
        (hinf.yaw_channel(), "yaw_gain", paper_bandwidths()[1], "yaw_decay"),
    ):
        ch = hinf_integral.augmented_channel(base)
        out.append((ch, hinf_integral.axis_gain(ch, data[key]), target, float(data[decay])))
    return out


def _python_control_norm(ch: hinf.Channel, K: np.ndarray) -> float:
    """control.norm (Hamiltonian bisection) of (A + B K + shift I, D, C), padded square (its
    ``scipy`` method needs as many inputs as outputs)."""
    A = ch.A + ch.B @ K + ch.shift * np.eye(ch.n)
    k = max(ch.mbar, ch.nbar)
    B = np.hstack([ch.D, np.zeros((ch.n, k - ch.mbar))])
    C = np.vstack([ch.C, np.zeros((k - ch.nbar, ch.n))])
    return float(control.norm(control.ss(A, B, C, np.zeros((k, k))), p="inf", method="scipy"))


def test_shipped_tuning_is_what_the_design_writes() -> None:
    # The LMI solver's point fixes the gain to about 2e-4 relative (docs/baselines.md,
    # hinf_i, "Tuning rule"); 1e-3 allows for that and catches a design change or a hand edit.
    regenerated = tomllib.loads(hinf_i_tuning.tuning_text())
    shipped = _shipped()
    assert regenerated.keys() == shipped.keys()
    for key, value in shipped.items():
        if isinstance(value, str):
            assert regenerated[key] == value
        else:
            np.testing.assert_allclose(regenerated[key], value, rtol=1e-3, err_msg=key)


def test_verifier_certifies_the_shipped_gains_at_the_fairness_bandwidth() -> None:
    for ch, K, target, decay in _designs():
        v = hinf.verify(ch, K, gamma=1.0)
        assert v.passes and v.stable, ch.name
        # python-control's own H-infinity norm of the shifted loop (54), independent of verify
        assert _python_control_norm(ch, K) == pytest.approx(v.norm_hamiltonian, rel=1e-5)
        assert v.norm_hamiltonian < 1.0
        assert hinf_integral.slowest_pole(ch, K) == pytest.approx(target, rel=1e-4)
        # the decay constraint the LMI was solved with: every pole left of -alpha
        assert np.max(v.poles.real) < -decay
        # integral action: no steady error per unit constant Delta (Eq. 56)
        assert np.max(np.abs(hinf.dc_gain(ch, K))) < 1e-9


def test_augmented_channel_is_the_chain_with_the_error_integral() -> None:
    base = hinf.position_channel()
    ch = hinf_integral.augmented_channel(base)
    assert (ch.n, ch.nbar, ch.nblocks, ch.sigma) == (15, 3, 5, base.sigma)
    np.testing.assert_array_equal(ch.A, np.kron(np.eye(5, k=1), np.eye(3)))
    np.testing.assert_array_equal(ch.D[3:], base.D)
    np.testing.assert_array_equal(ch.C[:, 3:6], np.eye(3))  # output: the error e1
    np.testing.assert_array_equal(ch.D[:3], 0.0)


def test_zero_steady_error_under_step_force_and_moment_on_the_design_plant() -> None:
    def run(controller: str) -> tuple[float, float]:
        cfg = SimConfig(
            controller=controller,
            plant="design",
            duration=30.0,
            initial_position=(0.0, 0.0, 0.0),
            initial_yaw=0.0,
            disturbances=FORCE_MOMENT,
            record_every=0,
        )
        r = simulate(HELI, cfg)
        assert r.status is Status.OK
        return r.metrics["final_position_error_m"], r.metrics["final_yaw_error_rad"]

    pos, yaw = run("hinf_i")
    assert pos < 1e-9 and yaw < 1e-9
    pos_h, yaw_h = run("hinf")  # the same run without the integrators keeps an offset
    assert pos_h > 1e-2 and yaw_h > 1e-2


def _closed_loop_field(psi0: float) -> tuple[np.ndarray, object]:
    """The sampled law's vector field [xi', T_M', T_M'', zeta'] about hover at yaw psi0."""
    cfg = SimConfig(
        controller="hinf_i", plant="design", reference_yaw=psi0, initial_yaw=psi0, duration=1.0
    )
    _, data = prepare(HELI, cfg)
    P = pack_params(HELI)
    ref = np.zeros(18)
    ref[3] = psi0
    work, B, w45, u, R = (
        np.zeros(256),
        np.zeros((4, 4)),
        np.zeros((4, 5)),
        np.zeros(4),
        np.zeros((3, 3)),
    )

    def field(s: np.ndarray) -> np.ndarray:
        x = plant_state(s[:12])
        quat_to_rot(x[6:10], R)
        xc = s[12:].copy()
        # h = 1: the update is forward Euler (zeta, T_M') so new - old is the derivative
        assert hinf_i.hinf_i_update(
            1.0, x, R, s[6], s[7], s[8], ref, P, data.params, xc, u, work, B, w45
        )
        return np.concatenate([euler_rhs(P, s[:12], u), [s[13]], xc[1:] - s[13:]])

    s0 = np.zeros(18)
    s0[8] = psi0
    s0[12] = data.state[0]
    return s0, field


@pytest.mark.parametrize("psi0", [0.0, 1.0])
def test_closed_loop_poles_of_the_simulated_law_are_the_design_poles(psi0: float) -> None:
    s0, field = _closed_loop_field(psi0)
    assert np.max(np.abs(field(s0))) < 1e-9  # hover is an equilibrium
    lam = np.linalg.eigvals(jacobian(field, s0, step=1e-7))
    design = np.concatenate(
        [np.linalg.eigvals(hinf.closed_loop(ch, K)) for ch, K, _, _ in _designs()]
    )
    assert lam.size == design.size == 18
    for z in design:  # every design pole (multiplicity 3 for position) is found
        assert np.min(np.abs(lam - z)) < 1e-4 * abs(z), z


def test_conditional_integration_freezes_the_integrals_at_a_limit() -> None:
    cfg = SimConfig(controller="hinf_i", plant="design", saturate=True, duration=1.0)
    _, data = prepare(HELI, cfg)
    P = pack_params(HELI)
    s = np.zeros(12)
    s[0] = -5.0  # 5 m behind the set-point: a1s far beyond its limit (75)
    x = plant_state(s)
    R = np.eye(3)
    ref, work, B, w45 = np.zeros(18), np.zeros(256), np.zeros((4, 4)), np.zeros((4, 5))
    frozen, free = data.params, data.params.copy()
    free[hinf_i.C_AW] = 0.0  # anti_windup = "none"
    zeta = {}
    for label, cp in (("conditional", frozen), ("none", free)):
        xc, u = data.state.copy(), np.zeros(4)
        assert hinf_i.hinf_i_update(1e-3, x, R, 0.0, 0.0, 0.0, ref, P, cp, xc, u, work, B, w45)
        assert not P[P_LIM_LO] < u[0] < P[P_LIM_HI]
        zeta[label] = xc[2:5].copy()
    np.testing.assert_array_equal(zeta["conditional"], 0.0)
    assert zeta["none"][0] == pytest.approx(-5e-3)


def test_anti_windup_only_under_the_limits() -> None:
    for saturate, flag in ((False, 0.0), (True, 1.0)):
        _, data = prepare(HELI, SimConfig(controller="hinf_i", saturate=saturate, duration=1.0))
        assert data.params[hinf_i.C_AW] == flag


def test_a_diverging_run_ends_with_a_status() -> None:
    cfg = SimConfig(
        controller="hinf_i",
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
    cfg = replace(load_scenario("exp3").sim_config("hinf_i"), record_every=0)
    r = simulate(HELI, cfg)
    assert r.status is Status.OK
    assert math.isfinite(r.metrics["E_position_m"])


def test_a_bad_tuning_file_names_the_file_and_the_field(tmp_path) -> None:  # noqa: ANN001
    text = shipped_tuning_path("hinf_i").read_text(encoding="utf-8")
    bad = tmp_path / "hinf_i.toml"
    bad.write_text(text.replace("position_gain = [", "position_gain = [1.0, "), encoding="utf-8")
    cfg = SimConfig(controller="hinf_i", duration=1.0, tunings=(("hinf_i", str(bad)),))
    with pytest.raises(
        ValueError, match=r"hinf_i\.toml: field 'position_gain' must be a list of 5"
    ):
        simulate(HELI, cfg)
    bad.write_text(text.replace('"conditional"', '"sometimes"'), encoding="utf-8")
    with pytest.raises(ValueError, match="field 'anti_windup' must be one of conditional, none"):
        simulate(HELI, cfg)
