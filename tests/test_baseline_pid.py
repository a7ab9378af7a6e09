"""Tests of the baseline ``pid`` (docs/baselines.md, "pid: cascaded PID"): tuning rule,
the compiled loop against the hover model, integral action, anti-windup, derivative on
the measurement, statuses and tuning files."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from baseline_helpers import StateRecorder, tuning_file
from heliafc import SimConfig, load_helicopter, simulate
from heliafc.control.controllers import controller_spec, pid, pid_design
from heliafc.control.controllers.codes import carrier
from heliafc.control.controllers.dispatch import controller_update
from heliafc.control.controllers.interface import WORK_SIZE
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.experiments.reference_tables import same_text
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.advance import advance_held
from heliafc.sim.reference import reference_at
from heliafc.sim.simulate import prepare
from heliafc.sim.status import Status

HELI = load_helicopter("paper")
QUIET = dict(controller="pid", plant="design", accel_noise_variance=0.0, record_every=0)
AT_REST = dict(initial_position=(0.0, 0.0, 0.0), initial_yaw=0.0)
FORCE = DisturbanceSpec("force_step", 1.0, (30.0, -20.0, 15.0))
MOMENT = DisturbanceSpec("moment_step", 1.0, (1.0, -1.5, 2.0))


def _tuning_file(tmp_path: Path, **changes: object) -> str:
    return tuning_file(tmp_path, pid_design, "pid", **changes)


# ------------------------------------------------------------------ design and tuning file


def test_shipped_tuning_is_what_the_design_writes() -> None:
    """The shipped file is the design's text, its numbers to 1e-12 (their last bits move
    with the linear-algebra libraries)."""
    shipped = shipped_tuning_path("pid").read_text()
    assert same_text(pid_design.tuning_text(pid_design.design_tuning()), shipped, 1e-12, 0.0)


def test_tuning_rule_slowest_poles_are_the_papers_bandwidths() -> None:
    t = pid_design.design_tuning()
    w_pos, w_yaw = paper_bandwidths()
    p = pid_design.poles(t, HELI.g)
    for name, bw in (("horizontal", w_pos), ("vertical", w_pos), ("yaw", w_yaw)):
        assert np.all(p[name].real < 0.0)
        assert np.min(np.abs(p[name])) == pytest.approx(bw, rel=1e-9)
    # the stated ratios between the loops' gains
    assert t.velocity_p_xy / t.position_p_xy == pytest.approx(pid_design.VELOCITY_FACTOR)
    assert t.attitude_p_rp / t.velocity_p_xy == pytest.approx(pid_design.ATTITUDE_FACTOR)
    assert t.rate_p_rp / t.attitude_p_rp == pytest.approx(pid_design.RATE_FACTOR)
    assert t.rate_p_yaw / t.attitude_p_yaw == pytest.approx(pid_design.RATE_FACTOR)


def _sample_map(run: object, cp: np.ndarray, X: np.ndarray, xc: np.ndarray) -> tuple:
    """One controller sample and the plant over it (the compiled pieces the kernel runs,
    driven from here), from plant state X and controller state xc."""
    r: object = run
    X, xc = X.copy(), xc.copy()
    R = np.zeros((3, 3))
    quat_to_rot(X[6:10], R)
    phi, theta, psi = euler_from_rot(R)
    ref = np.zeros(18)
    reference_at(r.ref0, r.ref_sines, 0.0, ref)  # type: ignore[attr-defined]
    u = np.zeros(4)
    applied = xc[pid.X_UPREV : pid.X_UPREV + 4].copy()  # no limits: applied = commanded
    h = r.steps_per_sample * r.config.dt  # type: ignore[attr-defined]
    work, B, W45 = np.zeros(WORK_SIZE), np.zeros((4, 4)), np.zeros((4, 5))
    ctrl = carrier(controller_spec("pid").code, cp)
    acc = np.zeros(6)
    Pc = r.Pc  # type: ignore[attr-defined]
    assert controller_update(
        ctrl, 0.0, h, X, R, phi, theta, psi, acc, ref, Pc, xc, applied, u, work, B, W45
    )
    args = (r.ref0, r.ref_sines, r.dist, r.air, r.wind)  # type: ignore[attr-defined]
    out, metrics = np.zeros((0, 1)), np.zeros(64)
    sps = r.steps_per_sample  # type: ignore[attr-defined]
    advance_held(r.P, r.opts, r.config.dt, 0, sps, X, u, *args, acc, out, metrics, 0)  # type: ignore[attr-defined]
    return X, xc


def _rotate(q: np.ndarray, d: np.ndarray) -> np.ndarray:
    """q (x) [1, d / 2], normalized: the attitude q turned by a small body rotation d."""
    q0, q1, q2, q3 = q
    a, b, c = 0.5 * d
    out = np.array(
        [
            q0 - q1 * a - q2 * b - q3 * c,
            q1 + q0 * a + q2 * c - q3 * b,
            q2 + q0 * b + q3 * a - q1 * c,
            q3 + q0 * c + q1 * b - q2 * a,
        ]
    )
    return out / np.linalg.norm(out)


def test_compiled_loop_on_the_design_plant_has_the_hover_models_poles() -> None:
    """Finite-difference linearization of the sampled closed loop (compiled controller and
    design plant, 10 kHz) about hover: log(mu)/h of its eigenvalues mu meets every pole of
    the hover model (horizontal twice, vertical, yaw) slower than 150 rad/s within 2 %."""
    cfg = SimConfig(**QUIET, **AT_REST, duration=1.0, dt=1e-4, control_rate=1e4)
    run, data = prepare(HELI, cfg)
    h, cp = run.steps_per_sample * cfg.dt, data.params
    X0, xc0 = _sample_map(run, cp, run.x0, data.state)  # the first sample starts the filters
    X1, xc1 = _sample_map(run, cp, X0, xc0)
    assert np.allclose(X1, X0, atol=1e-12) and np.allclose(xc1, xc0, atol=1e-12)  # hover
    free = [i for i in range(pid.X_STARTED + 1, pid.X_UPREV)]  # integrators, filters
    n = 12 + len(free)
    R0 = np.zeros((3, 3))
    quat_to_rot(X0[6:10], R0)

    def perturbed(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X, xc = X0.copy(), xc0.copy()
        X[0:6] += d[0:6]
        X[6:10] = _rotate(X0[6:10], d[6:9])
        X[10:13] += d[9:12]
        xc[free] += d[12:]
        return X, xc

    def coordinates(X: np.ndarray, xc: np.ndarray) -> np.ndarray:
        R = np.zeros((3, 3))
        quat_to_rot(X[6:10], R)
        E = R0.T @ R  # small body rotation from hover
        turn = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
        return np.concatenate([X[0:6] - X0[0:6], turn, X[10:13] - X0[10:13], xc[free] - xc0[free]])

    eps = 1e-6
    J = np.zeros((n, n))
    for j in range(n):
        d = eps * np.eye(n)[j]
        plus = coordinates(*_sample_map(run, cp, *perturbed(d)))
        minus = coordinates(*_sample_map(run, cp, *perturbed(-d)))
        J[:, j] = (plus - minus) / (2.0 * eps)
    mu = np.linalg.eigvals(J)
    s = np.log(mu[np.abs(mu) > 1e-6].astype(complex)) / h
    p = pid_design.poles(pid_design.design_tuning(), HELI.g)
    expected = np.concatenate([p["horizontal"], p["horizontal"], p["vertical"], p["yaw"]])
    for pole in expected[np.abs(expected) < 150.0]:
        assert np.min(np.abs(s - pole)) < 0.02 * abs(pole), pole


# ------------------------------------------------------------------ closed loop, design plant


def test_zero_steady_error_under_step_force_and_moment() -> None:
    """Integral action in the velocity and rate loops: the error returns to zero; the same
    run with ``hinf`` (no integral action) keeps an offset, so the check can fail."""
    cfg = SimConfig(**QUIET, **AT_REST, duration=30.0, disturbances=(FORCE, MOMENT))
    r = simulate(HELI, cfg)
    assert r.status is Status.OK
    assert r.metrics["final_position_error_m"] < 1e-6
    assert r.metrics["final_yaw_error_rad"] < 1e-6
    h = simulate(HELI, replace(cfg, controller="hinf"))
    assert h.metrics["final_position_error_m"] > 1e-3


def test_anti_windup_bounds_the_integrator_and_recovers_without_overshoot(
    tmp_path: Path,
) -> None:
    """An upward force larger than the collective can cancel (theta_M at its lower limit of
    Eq. 75) for 3 s, then removed: with clamping the vertical-velocity integral term stays
    within its limit and the vehicle returns to the set-point from above without passing
    it; without anti-windup the integrator winds up and the vehicle overshoots far below."""
    lift = DisturbanceSpec("force_step", 1.0, (0.0, 0.0, -80.0), end=4.0)
    out = {}
    for mode in ("clamping", "none"):
        rec = StateRecorder("pid")
        cfg = SimConfig(
            **{**QUIET, "record_every": 10},
            **AT_REST,
            duration=15.0,
            saturate=True,
            disturbances=(lift,),
            tunings=(("pid", _tuning_file(tmp_path, anti_windup=mode)),),
        )
        r = simulate(HELI, cfg, controller=rec)
        assert r.metrics["inputs_min"]["theta_M"] == HELI.limits.lower[2]  # it saturated
        t = pid_design.design_tuning()
        integral = np.array([s[pid.X_IV + 2] for s in rec.states]) * t.velocity_i_z
        after = r.state[r.t > 4.0, 2]
        out[mode] = (r, float(np.max(np.abs(integral))), float(np.max(after)))
    r, peak, below = out["clamping"]
    assert r.status is Status.OK and r.metrics["final_position_error_m"] < 1e-3
    assert peak <= pid_design.design_tuning().velocity_i_limit_z * (1.0 + 1e-12)
    assert below < 0.01  # m below the set-point (NED z down)
    _, peak_none, below_none = out["none"]
    assert peak_none > 10.0 * peak
    assert below_none > 1.0


def test_derivative_acts_on_the_measurement_only(tmp_path: Path) -> None:
    """With derivative gains, a set-point jump leaves the derivative states (and terms)
    unchanged: they see the measured velocity and rates, not the errors. The loop still
    has zero steady error."""
    path = _tuning_file(tmp_path, velocity_d_xy=0.05, velocity_d_z=0.05, rate_d_rp=0.05)
    cfg = SimConfig(**QUIET, **AT_REST, duration=1.0, tunings=(("pid", path),))
    run, data = prepare(HELI, cfg)
    X = run.x0.copy()
    X[3:6] = (0.3, -0.2, 0.1)  # moving, turning
    X[10:13] = (0.05, -0.04, 0.02)
    states = []
    for ref_offset in (0.0, 5.0):
        run.ref0[0] = ref_offset  # the set-point's x
        xc = data.state.copy()
        _sample_map(run, data.params, run.x0, xc)  # start the filters at rest
        xc = _sample_map(run, data.params, run.x0, xc)[1]
        X1, xc1 = _sample_map(run, data.params, X, xc)
        states.append(xc1)
    d = slice(pid.X_DV, pid.X_DV + 3)
    dw = slice(pid.X_DW, pid.X_DW + 3)
    assert np.array_equal(states[0][d], states[1][d]) and np.any(states[0][d] != 0.0)
    assert np.array_equal(states[0][dw], states[1][dw]) and np.any(states[0][dw] != 0.0)
    assert not np.array_equal(
        states[0][pid.X_IV : pid.X_IV + 3], states[1][pid.X_IV : pid.X_IV + 3]
    )
    r = simulate(HELI, replace(cfg, duration=30.0, disturbances=(FORCE, MOMENT)))
    assert r.status is Status.OK and r.metrics["final_position_error_m"] < 1e-6


def test_paper_offset_overshoot_is_bounded_by_the_square_root_position_law(
    tmp_path: Path,
) -> None:
    """From the paper's initial offset (1 m per axis, yaw 0.1 rad) on the design plant the
    acceleration demand is far beyond the tilt limit; the square-root position law keeps
    the overshoot of every axis under 20 % of the offset. With the linear position P
    (accelerations 0) the same run passes the set-point by more than twice that, so the
    check can fail."""
    out = {}
    for name, changes in (
        ("sqrt", {}),
        ("linear", {"position_accel_xy": 0.0, "position_accel_z": 0.0}),
    ):
        path = _tuning_file(tmp_path, **changes)
        cfg = SimConfig(**{**QUIET, "record_every": 10}, duration=10.0, tunings=(("pid", path),))
        r = simulate(HELI, cfg)
        assert r.status is Status.OK
        out[name] = np.max(-r.state[:, :3], axis=0)  # past the set-point 0, per axis
    assert np.all(out["sqrt"] < 0.2)
    assert np.max(out["linear"]) > 0.4


# ------------------------------------------------------------------ statuses and files


def test_divergence_gives_a_status_not_a_crash() -> None:
    """At 50 Hz the rate loop (above 100 rad/s) is far beyond the sample rate."""
    r = simulate(HELI, SimConfig(**QUIET, duration=5.0, control_rate=50.0))
    assert r.status is Status.DIVERGED
    assert 0.0 < r.t_end < 5.0 and r.reason


def test_truth_plant_paper_scenario_runs() -> None:
    from heliafc import load_scenario

    cfg = replace(load_scenario("exp1").sim_config("hinf"), controller="pid", duration=5.0)
    for rotor in ("bemt", "linear"):
        r = simulate(HELI, replace(cfg, rotor=rotor, record_every=0))
        assert r.status in (Status.OK, Status.HEADING_LOST, Status.DIVERGED)
        assert r.t_end > 0.0


def test_no_continuous_form() -> None:
    assert controller_spec("pid").continuous is False
    assert controller_spec("pid").needs_accel is False
    with pytest.raises(ValueError, match="continuous"):
        prepare(HELI, SimConfig(**QUIET, control_rate=None))


def test_bad_tuning_names_the_file_and_field(tmp_path: Path) -> None:
    good = pid_design.tuning_text(pid_design.design_tuning())
    bad = tmp_path / "pid.toml"
    bad.write_text("\n".join(line for line in good.splitlines() if "rate_p_yaw" not in line))
    with pytest.raises(ValueError, match=r"pid\.toml: field 'rate_p_yaw' is required"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("pid", str(bad)),)))
    bad.write_text(good.replace("max_tilt = ", "max_tilt = 2.0 #"))
    with pytest.raises(ValueError, match=r"pid\.toml: field 'max_tilt' must lie in"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("pid", str(bad)),)))
    bad.write_text(good.replace('anti_windup = "clamping"', 'anti_windup = "back"'))
    with pytest.raises(ValueError, match=r"pid\.toml: field 'anti_windup' must be one of"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("pid", str(bad)),)))
    bad.write_text(good.replace("velocity_p_z = ", "velocity_p_z = -"))
    with pytest.raises(ValueError, match=r"pid\.toml: field 'velocity_p_z' must be"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("pid", str(bad)),)))


def test_design_report_block_is_current() -> None:
    from heliafc.control.controllers import pid_report
    from heliafc.support.text import read_block

    doc = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"
    block = read_block(doc, "baseline: pid")
    assert block is not None
    body = block.split("\n", 1)[1].strip("\n")  # without the stamp line
    # the round-off columns (below 1e-10) move with the linear-algebra libraries
    assert same_text(pid_report.design_report(), body, rel=1e-9, abs_tol=1e-10)
