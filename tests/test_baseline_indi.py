"""Tests of the baseline ``indi`` (docs/baselines.md, "indi: incremental nonlinear dynamic
inversion"): design, filter, synchronisation, closed loop on the design and truth plants."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from heliafc import SimConfig, load_helicopter, load_scenario, simulate
from heliafc.control.controllers import indi, indi_design
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.experiments import indi_tuning
from heliafc.experiments.reference_tables import same_text
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M, pack_params
from heliafc.model.plant import design_loads
from heliafc.model.rigid_body import euler_to_quat, quat_to_rot
from heliafc.sim.simulate import prepare
from heliafc.sim.status import ExitReason, Status
from heliafc.support.text import read_block

HELI = load_helicopter("paper")
P = pack_params(HELI)
QUIET = dict(controller="indi", plant="design", accel_noise_variance=0.0)
DOC = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"


def _tuning_file(tmp_path: Path, **changes: float) -> str:
    path = tmp_path / "indi.toml"
    path.write_text(indi_design.tuning_text(replace(indi_design.design_tuning(), **changes)))
    return str(path)


# ------------------------------------------------------------------ design and tuning file


def test_shipped_tuning_is_what_the_design_writes() -> None:
    """The shipped file is the design's text, its numbers to 1e-12 (their last bits move
    with the linear-algebra libraries)."""
    shipped = shipped_tuning_path("indi").read_text()
    assert same_text(indi_design.tuning_text(indi_design.design_tuning()), shipped, 1e-12, 0.0)


def test_nominal_poles_meet_the_fairness_rule() -> None:
    t = indi_design.design_tuning()
    wp, wy = paper_bandwidths()
    hp = indi_design.horizontal_poles(t)
    for poles, bw in (
        (hp, wp),
        (indi_design.vertical_poles(t), wp),
        (indi_design.yaw_poles(t), wy),
    ):
        assert np.all(poles.real < 0.0)
        assert np.min(np.abs(poles)) == pytest.approx(bw, rel=1e-6)
    # the attitude loop's double pole is ATTITUDE_FACTOR times faster
    assert np.max(np.abs(hp)) == pytest.approx(indi_design.ATTITUDE_FACTOR * wp, rel=1e-6)


def test_closed_loop_on_the_design_plant_follows_the_nominal_chains(tmp_path: Path) -> None:
    """From small offsets the simulated loop (1 kHz, filters, full kinematics) matches the
    linear chains of the design, whatever the filter cutoff (the synchronisation)."""
    t = indi_design.design_tuning()
    d0 = 0.02
    wa2 = t.attitude_wn**2
    chains = {
        "x": [
            2 * t.attitude_zeta * t.attitude_wn,
            wa2,
            wa2 * t.horizontal_kd,
            wa2 * t.horizontal_kp,
        ],
        "z": [t.vertical_kd, t.vertical_kp],
        "yaw": [t.yaw_kd, t.yaw_kp],
    }
    for cutoff in (t.filter_cutoff, 10.0):
        cfg = SimConfig(
            **QUIET,
            duration=4.0,
            initial_position=(d0, 0.0, d0),
            initial_yaw=d0,
            tunings=(("indi", _tuning_file(tmp_path, filter_cutoff=cutoff)),),
        )
        r = simulate(HELI, cfg)
        measured = {"x": r.state[:, 0], "z": r.state[:, 2], "yaw": r.euler[:, 2]}
        for name, coeffs in chains.items():
            n = len(coeffs)
            A = np.zeros((n, n))
            A[:-1, 1:] = np.eye(n - 1)
            A[-1, :] = -np.array(coeffs[::-1])
            x0 = np.zeros(n)
            x0[0] = d0
            sys_ = signal.StateSpace(A, np.zeros((n, 1)), np.eye(n)[:1], np.zeros((1, 1)))
            _, y, _ = signal.lsim(sys_, None, r.t, X0=x0)
            assert np.max(np.abs(measured[name] - y)) < 0.01 * d0, (cutoff, name)


def test_zero_steady_error_under_step_force_and_moment() -> None:
    dist = (
        DisturbanceSpec("force_step", 2.0, (30.0, -20.0, 25.0)),
        DisturbanceSpec("moment_step", 8.0, (2.0, -3.0, 2.5)),
    )
    r = simulate(HELI, SimConfig(**QUIET, duration=25.0, disturbances=dist))
    assert r.status is Status.OK
    assert r.metrics["final_position_error_m"] < 1e-6
    assert r.metrics["final_yaw_error_rad"] < 1e-6
    # the disturbances did move it (the test is not trivially met)
    assert np.max(np.linalg.norm(r.position_error, axis=1)[r.t > 2.0]) > 0.01


# ------------------------------------------------------------------ filter


@pytest.mark.parametrize("rate", [1000.0, 100.0])
def test_filter_unit_dc_gain_and_cutoff_against_the_analytic_transfer_function(rate: float) -> None:
    h, wc = 1.0 / rate, indi_design.DEFAULT_CUTOFF
    b, a = indi_design.butterworth(wc, h)

    def analytic(w: np.ndarray) -> np.ndarray:  # wc^2 / (s^2 + sqrt(2) wc s + wc^2)
        s = 1j * w
        return wc**2 / (s**2 + math.sqrt(2.0) * wc * s + wc**2)

    assert indi_design.filter_response(b, a, np.array([0.0]), h)[0] == pytest.approx(1.0, abs=1e-12)
    at_cutoff = indi_design.filter_response(b, a, np.array([wc]), h)[0]
    assert at_cutoff == pytest.approx(-1j / math.sqrt(2.0), abs=1e-9)
    assert at_cutoff == pytest.approx(analytic(np.array([wc]))[0], abs=1e-9)
    # prewarped Tustin: H_d(e^{jwh}) = H(j w') with w' = wc tan(w h / 2) / tan(wc h / 2)
    w = np.linspace(0.1, 0.9 * math.pi / h, 50)
    warped = wc * np.tan(w * h / 2) / math.tan(wc * h / 2)
    assert np.allclose(indi_design.filter_response(b, a, w, h), analytic(warped), atol=1e-9)


def test_compiled_filter_gain_at_the_cutoff() -> None:
    """The compiled direct form passes a sine at the cutoff with gain 1/sqrt(2) on every
    channel, and a constant with gain 1 from its primed start."""
    run, data = prepare(HELI, SimConfig(**QUIET, duration=1.0))
    cp, xc, h = data.params, data.state.copy(), 1e-3
    wc = indi_design.DEFAULT_CUTOFF
    n = 4000
    out = np.zeros((n, indi.N_CH))
    f = np.zeros(indi.N_CH)
    for k in range(n):
        v = math.sin(wc * k * h)
        indi.sync_filter(cp, xc, np.full(6, v), np.full(4, v), v, v, f)
        out[k] = f
    amp = np.max(np.abs(out[n // 2 :]), axis=0)
    assert np.allclose(amp, 1.0 / math.sqrt(2.0), atol=2e-3)
    xc = data.state.copy()
    indi.sync_filter(cp, xc, np.full(6, 0.3), np.full(4, 0.3), 0.3, 0.3, f)
    assert np.allclose(f, 0.3, atol=1e-15)


def test_wiring_measurements_inputs_and_attitude_share_one_filter() -> None:
    """Wiring: the same signal on every channel gives the same output on every channel."""
    _, data = prepare(HELI, SimConfig(**QUIET, duration=1.0))
    xc = data.state.copy()
    rng = np.random.default_rng(1)
    f = np.zeros(indi.N_CH)
    for _ in range(200):
        v = rng.normal()
        indi.sync_filter(data.params, xc, np.full(6, v), np.full(4, v), v, v, f)
        assert np.all(f == f[0])


def test_synchronised_increments_cancel_the_input_history() -> None:
    """At level hover with the accelerations the design model gives at the applied inputs,
    the command does not depend on the history of the applied inputs: it is the hover
    input of Eq. (31), whatever the inputs were (the filter cancels in the increments)."""
    run, data = prepare(HELI, SimConfig(**QUIET, duration=1.0))
    Pc, cp, xc = run.Pc, data.params, data.state.copy()
    x = np.zeros(13)
    x[6] = 1.0
    R = np.eye(3)
    ref = np.zeros(18)
    work, B, work45 = np.zeros(256), np.zeros((4, 4)), np.zeros((4, 5))
    hover = run.setup().hover_inputs
    rng = np.random.default_rng(0)
    loads, u_cmd, acc = np.zeros(4), np.zeros(4), np.zeros(6)
    for _ in range(100):
        u_applied = hover + rng.uniform(-0.02, 0.02, 4)
        design_loads(Pc, u_applied, loads)
        acc[:3] = [0.0, 0.0, Pc[P_G] - loads[0] / Pc[P_M]]
        acc[3:] = loads[1:] / Pc[[P_IXX, P_IYY, P_IZZ]]
        ok = indi.indi_update(
            1e-3, x, R, 0.0, 0.0, 0.0, acc, ref, Pc, cp, xc, u_applied, u_cmd, work, B, work45
        )
        assert ok
        np.testing.assert_allclose(u_cmd, hover, rtol=0.0, atol=1e-12)


# ------------------------------------------------------------------ maps of the design model


def test_control_effectiveness_is_the_jacobian_of_eq30_and_its_inverse() -> None:
    G = indi_design.control_effectiveness(P)
    u0 = np.array([0.05, -0.03, 0.12, 0.08])
    scale = np.array([1.0, P[P_IXX], P[P_IYY], P[P_IZZ]])
    out_p, out_m = np.zeros(4), np.zeros(4)
    for j in range(4):
        du = np.zeros(4)
        du[j] = 1e-6
        design_loads(P, u0 + du, out_p)
        design_loads(P, u0 - du, out_m)
        np.testing.assert_allclose((out_p - out_m) / 2e-6 / scale, G[:, j], rtol=1e-7, atol=1e-7)
    nu = np.array([12.0, -3.0, 4.0, 1.5])
    du = np.zeros(4)
    indi.increment_inputs(P, nu, du)
    np.testing.assert_allclose(du, np.linalg.solve(G, nu), rtol=1e-12)


def test_thrust_vector_jacobian_against_finite_differences() -> None:
    m, T = 9.5, 110.0

    def specific_force(e: np.ndarray) -> np.ndarray:
        q, R = np.zeros(4), np.zeros((3, 3))
        euler_to_quat(e[0], e[1], e[2], q)
        quat_to_rot(q, R)
        return -(e[3] / m) * R[:, 2]

    e0 = np.array([0.3, -0.4, 1.1, T])
    G = np.zeros((4, 4))
    indi.thrust_vector_jacobian(e0[0], e0[1], e0[2], T, m, G)
    for j, col in ((0, 0), (1, 1), (3, 2)):
        d = np.zeros(4)
        d[j] = 1e-6
        fd = (specific_force(e0 + d) - specific_force(e0 - d)) / 2e-6
        np.testing.assert_allclose(G[:3, col], fd, rtol=1e-6, atol=1e-6)


def test_euler_accelerations_map_to_body_accelerations() -> None:
    """alpha from eta'' inverts eta'' = d/dt (E(eta) w), checked by finite differences."""

    def euler_rates(e: np.ndarray, w: np.ndarray) -> np.ndarray:
        sph, cph, tth, cth = math.sin(e[0]), math.cos(e[0]), math.tan(e[1]), math.cos(e[1])
        return np.array(
            [
                w[0] + (w[1] * sph + w[2] * cph) * tth,
                w[1] * cph - w[2] * sph,
                (w[1] * sph + w[2] * cph) / cth,
            ]
        )

    e, w, alpha = np.array([0.4, -0.3, 0.2]), np.array([0.5, -0.7, 0.9]), np.array([1.0, 2.0, -3.0])
    d = 1e-6
    ed = euler_rates(e, w)
    eta_dd = (euler_rates(e + d * ed, w + d * alpha) - euler_rates(e - d * ed, w - d * alpha)) / (
        2 * d
    )
    out = np.zeros(3)
    indi.euler_to_body_accel(e[0], e[1], w, eta_dd, out)
    np.testing.assert_allclose(out, alpha, rtol=1e-6, atol=1e-6)


# ------------------------------------------------------------------ failures and bad input


def test_divergence_gives_a_status_not_a_crash() -> None:
    dist = (DisturbanceSpec("force_step", 1.0, (5000.0, 0.0, 0.0)),)
    r = simulate(HELI, SimConfig(**QUIET, duration=20.0, disturbances=dist))
    assert r.status is Status.DIVERGED
    assert r.exit is not ExitReason.COMPLETED and r.t_end < 20.0


def test_no_thrust_is_singular() -> None:
    run, data = prepare(HELI, SimConfig(**QUIET, duration=1.0))
    x = np.zeros(13)
    x[6] = 1.0
    u_applied = run.setup().hover_inputs.copy()
    u_applied[2] = -1.0  # collective of negative thrust
    ok = indi.indi_update(
        1e-3,
        x,
        np.eye(3),
        0.0,
        0.0,
        0.0,
        np.zeros(6),
        np.zeros(18),
        run.Pc,
        data.params,
        data.state.copy(),
        u_applied,
        np.zeros(4),
        np.zeros(256),
        np.zeros((4, 4)),
        np.zeros((4, 5)),
    )
    assert not ok


@pytest.mark.parametrize(
    ("changes", "rate", "field"),
    [
        ({"filter_cutoff": -5.0}, 1000.0, "filter_cutoff"),
        ({"filter_cutoff": 400.0}, 100.0, "filter_cutoff"),
        ({"attitude_wn": 0.0}, 1000.0, "attitude_wn"),
        ({"max_tilt": 2.0}, 1000.0, "max_tilt"),
    ],
)
def test_bad_tuning_names_the_file_and_field(
    tmp_path: Path, changes: dict[str, float], rate: float, field: str
) -> None:
    path = _tuning_file(tmp_path, **changes)
    cfg = SimConfig(**QUIET, duration=1.0, control_rate=rate, tunings=(("indi", path),))
    with pytest.raises(ValueError, match=f"{path}: field '{field}'"):
        simulate(HELI, cfg)


def test_no_continuous_form() -> None:
    with pytest.raises(ValueError, match="no continuous form"):
        simulate(HELI, SimConfig(**QUIET, duration=1.0, control_rate=None))


# ------------------------------------------------------------------ truth plant and docs


def test_truth_plant_paper_scenario_runs() -> None:
    cfg = replace(load_scenario("exp3").sim_config("indi"), duration=30.0, record_every=0)
    r = simulate(HELI, cfg)
    assert r.status is Status.OK
    assert 0.0 < r.metrics["E_position_m"] < 0.1 and 0.0 < r.metrics["E_yaw_rad"] < 0.1


def test_cutoff_block_row_of_the_default_is_current() -> None:
    block = read_block(DOC, indi_tuning.CUTOFF_BLOCK)
    assert block is not None, f"{DOC} lacks the block {indi_tuning.CUTOFF_BLOCK!r}"
    fresh = indi_tuning.cutoff_tradeoff((indi_design.DEFAULT_CUTOFF,)).splitlines()[-1]
    assert fresh in block.splitlines()
