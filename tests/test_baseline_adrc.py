"""Tests of the baseline ``adrc`` (docs/baselines.md, "adrc: linear active disturbance
rejection"): design, discrete ESO, disturbance estimate, closed loop on the design and
truth plants, tuning files."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from baseline_helpers import StateRecorder, tuning_file
from heliafc import SimConfig, load_helicopter, simulate
from heliafc.control.controllers import adrc, adrc_design, controller_spec
from heliafc.control.controllers.tuning import paper_bandwidths, shipped_tuning_path
from heliafc.experiments.reference_tables import same_text
from heliafc.model.disturbance import DisturbanceSpec
from heliafc.sim.simulate import prepare
from heliafc.sim.status import ExitReason, Status

HELI = load_helicopter("paper")
QUIET = dict(controller="adrc", plant="design", accel_noise_variance=0.0, record_every=0)
FORCE = DisturbanceSpec("force_step", 1.0, (30.0, -20.0, 15.0))
MOMENT = DisturbanceSpec("moment_step", 1.0, (1.0, -1.5, 2.0))


def _tuning_file(tmp_path: Path, **changes: object) -> str:
    return tuning_file(tmp_path, adrc_design, "adrc", **changes)


# ------------------------------------------------------------------ design and tuning file


def test_shipped_tuning_is_what_the_design_writes() -> None:
    """The shipped file is the design's text, its numbers to 1e-12 (their last bits move
    with the linear-algebra libraries)."""
    shipped = shipped_tuning_path("adrc").read_text()
    assert same_text(adrc_design.tuning_text(adrc_design.design_tuning()), shipped, 1e-12, 0.0)


def test_tuning_rule_controller_bandwidths_are_the_papers() -> None:
    t = adrc_design.design_tuning()
    assert (t.omega_c_position, t.omega_c_yaw) == paper_bandwidths()
    assert 3.0 <= t.observer_ratio <= 5.0


def test_continuous_gains_are_the_binomial_polynomials() -> None:
    w = 2.5
    assert np.allclose(np.r_[1.0, adrc_design.controller_gains(4, w)[::-1]], np.poly([-w] * 4))
    # det(sI - A + l c) of the ESO: A the shift (n + 1), c = e_1
    n = 4
    l_gains = adrc_design.observer_gains(n, w)
    A = np.eye(n + 1, k=1) - np.outer(l_gains, np.eye(n + 1)[0])
    assert np.allclose(np.poly(A), np.poly([-w] * (n + 1)))


def _built_params(rate: float) -> tuple[np.ndarray, float]:
    run, data = prepare(HELI, SimConfig(**QUIET, control_rate=rate, duration=1.0))
    return data.params, 1.0 / rate


@pytest.mark.parametrize("rate", [1000.0, 100.0])
def test_observer_error_poles_are_where_designed(rate: float) -> None:
    """The ESO error matrix Ad - Ad L c built from the parameters the run uses has every
    eigenvalue at exp(-omega_o h): its characteristic polynomial and trace, which are well
    conditioned, and the eigenvalues of the cluster."""
    cp, h = _built_params(rate)
    t = adrc_design.design_tuning()
    for n, wo, o_ad, o_l in (
        (4, t.omega_o_position, adrc.C_ADP, adrc.C_LP),
        (2, t.omega_o_yaw, adrc.C_ADY, adrc.C_LY),
    ):
        m = n + 1
        Ad = cp[o_ad : o_ad + m * m].reshape(m, m)
        L = cp[o_l : o_l + m]
        E = Ad - np.outer(Ad @ L, np.eye(m)[0])
        target = math.exp(-wo * h)
        assert np.allclose(np.poly(E), np.poly([target] * m), rtol=0.0, atol=1e-10)
        eig = np.linalg.eigvals(E)
        assert abs(np.mean(eig) - target) < 1e-12  # the trace: well conditioned
        # a defective cluster spreads by about eps^(1 / m) in floating point
        assert np.max(np.abs(eig - target)) < 0.1 * (1.0 - target)


def test_controller_poles_of_the_sampled_chain_are_where_designed() -> None:
    cp, h = _built_params(1000.0)
    t = adrc_design.design_tuning()
    for n, wc, o_k in ((4, t.omega_c_position, adrc.C_KP), (2, t.omega_c_yaw, adrc.C_KY)):
        Ad, bd = adrc_design.chain_discrete(n, h)
        K = cp[o_k : o_k + n]
        closed = Ad[:n, :n] - np.outer(bd[:n], K)
        assert np.allclose(np.poly(closed), np.poly([math.exp(-wc * h)] * n), atol=1e-11)


def test_sampled_loop_separates_into_controller_and_observer_poles() -> None:
    t = adrc_design.design_tuning()
    h = 1e-3
    A, *_ = adrc_design.closed_loop_matrix(4, t.omega_c_position, t.omega_o_position, h)
    roots = [math.exp(-t.omega_c_position * h)] * 4 + [math.exp(-t.omega_o_position * h)] * 5
    assert np.allclose(np.poly(A), np.poly(roots), atol=1e-11)


def test_gain_range_widens_and_noise_gain_grows_with_the_observer_ratio() -> None:
    wc, h = paper_bandwidths()[0], 1e-3
    ranges = [adrc_design.gain_margins(4, wc, k * wc, h) for k in (2.0, 5.0, 10.0)]
    assert ranges[0][0] > ranges[1][0] > ranges[2][0]
    assert ranges[0][1] < ranges[1][1] < ranges[2][1]
    assert all(lo < 1.0 < hi for lo, hi in ranges)
    activity = [adrc_design.noise_gains(4, wc, k * wc, h)[1] for k in (2.0, 5.0, 10.0)]
    assert activity[0] < activity[1] < activity[2]


# ------------------------------------------------------------------ closed loop, design plant


def test_zero_steady_error_under_step_force_and_moment() -> None:
    """The ESO's extended state acts as integral action: the error returns to zero; the
    same run with ``hinf`` (no integral action) keeps an offset, so the check can fail."""
    cfg = SimConfig(
        **QUIET,
        duration=30.0,
        initial_position=(0.0, 0.0, 0.0),
        initial_yaw=0.0,
        disturbances=(FORCE, MOMENT),
    )
    r = simulate(HELI, cfg)
    assert r.status is Status.OK
    assert r.metrics["final_position_error_m"] < 1e-6
    assert r.metrics["final_yaw_error_rad"] < 1e-6
    h = simulate(HELI, replace(cfg, controller="hinf"))
    assert h.metrics["final_position_error_m"] > 1e-3


def test_f_hat_converges_to_a_constant_moment_disturbance() -> None:
    """At the steady hover (level, T_M = m g) a body moment M_d gives the constant lumped
    disturbances of Eq. (34): Delta2 = -g [dw_y, -dw_x, 0], Delta3 = dw_z, dw = M_d / I."""
    rec = StateRecorder("adrc")
    cfg = SimConfig(
        **QUIET,
        duration=15.0,
        initial_position=(0.0, 0.0, 0.0),
        initial_yaw=0.0,
        disturbances=(MOMENT,),
    )
    r = simulate(HELI, cfg, controller=rec)
    assert r.status is Status.OK
    b = HELI.body
    dw = np.array(MOMENT.amplitude) / np.array([b.Ixx, b.Iyy, b.Izz])
    expected = [-HELI.g * dw[1], HELI.g * dw[0], 0.0, dw[2]]
    xc = rec.states[-1]
    f_hat = [xc[adrc.X_ZP + 5 * i + 4] for i in range(3)] + [xc[adrc.X_ZY + 2]]
    assert np.allclose(f_hat, expected, rtol=1e-6, atol=1e-6)


def test_f_hat_tracks_the_true_disturbance_under_saturation_when_told_the_applied_input(
    tmp_path: Path,
) -> None:
    """A large step saturates the cyclic on the design plant with no disturbance at all:
    told the applied input the ESO sees almost none and the loop recovers; told the
    commanded one it takes the saturation deficit for a disturbance and winds up."""
    peaks = {}
    for told in ("applied", "commanded"):
        rec = StateRecorder("adrc")
        cfg = SimConfig(
            **{**QUIET, "record_every": 1},
            duration=6.0,
            saturate=True,
            initial_position=(8.0, -8.0, 0.0),
            initial_yaw=0.0,
            tunings=(("adrc", _tuning_file(tmp_path, eso_input=told)),),
        )
        r = simulate(HELI, cfg, controller=rec)
        u = r.inputs
        lim = HELI.limits
        assert np.any(u[:, 0] >= lim.upper[0]) or np.any(u[:, 0] <= lim.lower[0])
        f_pos = np.array([[s[adrc.X_ZP + 5 * i + 4] for i in range(2)] for s in rec.states])
        peaks[told] = float(np.max(np.abs(f_pos)))
        if told == "applied":
            assert r.status is Status.OK and r.metrics["final_position_error_m"] < 1e-3
        if told == "applied":
            assert r.status is Status.OK and r.metrics["final_position_error_m"] < 1e-3
    assert peaks["applied"] < 0.1 * peaks["commanded"]


def test_accelerations_are_not_read() -> None:
    base = SimConfig(controller="adrc", plant="design", duration=3.0, record_every=50)
    quiet = simulate(HELI, replace(base, accel_noise_variance=0.0))
    noisy = simulate(HELI, replace(base, accel_noise_variance=0.5, seed=3))
    assert np.array_equal(quiet.state, noisy.state)
    assert not np.array_equal(quiet.accel_measured, noisy.accel_measured)


# ------------------------------------------------------------------ statuses and files


def test_divergence_gives_a_status_not_a_crash() -> None:
    """On the truth model with the bemt rotor the input-gain error of the design model
    exceeds the loop's range (docs/baselines.md, "adrc"): the run ends with a status."""
    r = simulate(HELI, SimConfig(controller="adrc", duration=5.0, record_every=0))
    assert r.status is Status.DIVERGED
    assert r.exit in (
        ExitReason.ATTITUDE_ENVELOPE,
        ExitReason.NONFINITE,
        ExitReason.POSITION_ENVELOPE,
    )
    assert 0.0 < r.t_end < 5.0 and r.reason


def test_truth_plant_paper_scenario_runs() -> None:
    from heliafc import load_scenario

    cfg = replace(load_scenario("exp1").sim_config("hinf"), controller="adrc", duration=5.0)
    for rotor in ("bemt", "linear"):
        r = simulate(HELI, replace(cfg, rotor=rotor))
        assert r.status in (Status.OK, Status.DIVERGED)
    assert r.status is Status.OK  # the linear rotor: the design model's aerodynamics


def test_no_continuous_form() -> None:
    assert controller_spec("adrc").continuous is False
    assert controller_spec("adrc").needs_accel is False
    with pytest.raises(ValueError, match="continuous"):
        prepare(HELI, SimConfig(**QUIET, control_rate=None))


def test_bad_tuning_names_the_file_and_field(tmp_path: Path) -> None:
    bad = tmp_path / "adrc.toml"
    bad.write_text("omega_c_position = 1.0\nomega_c_yaw = 1.0\n")
    with pytest.raises(ValueError, match=r"adrc\.toml: field 'observer_ratio' is required"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("adrc", str(bad)),)))
    bad.write_text(
        'omega_c_position = 1.0\nomega_c_yaw = 1.0\nobserver_ratio = -2.0\neso_input = "applied"\n'
    )
    with pytest.raises(ValueError, match=r"adrc\.toml: field 'observer_ratio' must be"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("adrc", str(bad)),)))
    bad.write_text(
        'omega_c_position = 1.0\nomega_c_yaw = 1.0\nobserver_ratio = 2.0\neso_input = "both"\n'
    )
    with pytest.raises(ValueError, match=r"adrc\.toml: field 'eso_input' must be one of"):
        prepare(HELI, SimConfig(**QUIET, tunings=(("adrc", str(bad)),)))


def test_design_report_block_is_current() -> None:
    from heliafc.control.controllers import adrc_report
    from heliafc.support.text import read_block

    doc = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"
    block = read_block(doc, "baseline: adrc")
    assert block is not None
    body = block.split("\n", 1)[1].strip("\n")  # without the stamp line
    # the round-off columns (below 1e-10) move with the linear-algebra libraries
    assert same_text(adrc_report.design_report(), body, rel=1e-9, abs_tol=1e-10)
