"""Tests for the H-infinity synthesis and verification of Sec. IV.A (Eq. 35-55, Theorem 1)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from heliafc.control import gains, gains_report, hinf
from heliafc.control.hinf import (
    bounded_real_certificate,
    closed_loop,
    dc_gain,
    dc_gain_formula,
    format_report,
    hinf_norm_bisection,
    hinf_norm_hamiltonian,
    hinf_norm_sweep,
    position_channel,
    synthesize,
    verify,
    yaw_channel,
)
from heliafc.control.hinf.synthesis import _lmi55

POS = position_channel()
YAW = yaw_channel()
CHANNELS = {"position": POS, "yaw": YAW}


def _python_control_norm(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> float:
    """H-infinity norm of (A, B, C) by python-control's own Hamiltonian bisection.

    Independent of heliafc's norm code, and global (it cannot settle on a local
    peak). python-control 0.10 builds its Hamiltonian for square systems only, so
    B or C is padded with zero columns or rows, which leaves sigma_max unchanged.
    """
    import control

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    k = max(m, p)
    Bp = np.hstack([B, np.zeros((n, k - m))])
    Cp = np.vstack([C, np.zeros((k - p, n))])
    sys = control.ss(A, Bp, Cp, np.zeros((k, k)))
    return float(control.norm(sys, p="inf", tol=1e-9, method="scipy"))


@pytest.fixture(scope="module")
def synthesized() -> dict[str, hinf.SynthesisResult]:
    return {name: synthesize(ch) for name, ch in CHANNELS.items()}


# ---------------------------------------------------------------- channels, Eq. (35)-(41)


def test_position_channel_structure() -> None:
    assert POS.n == 12 and POS.mbar == 6 and POS.nbar == 3
    assert POS.sigma == pytest.approx(math.sqrt(3.0))
    assert POS.shift == pytest.approx(2.0)
    x = np.arange(1.0, 13.0)
    # A x shifts blocks up: x1' = x2, x2' = x3, x3' = x4, x4' = 0
    assert np.array_equal(POS.A @ x, np.r_[x[3:], np.zeros(3)])
    assert np.array_equal(POS.B, np.r_[np.zeros((9, 3)), np.eye(3)])
    assert np.array_equal(POS.C, np.c_[np.eye(3), np.zeros((3, 9))])
    d = np.arange(1.0, 7.0)  # [Delta1, Delta2]
    assert np.array_equal(POS.D @ d, np.r_[np.zeros(3), d[:3], np.zeros(3), d[3:]])
    axis = POS.axis_channel()
    assert axis is not None and axis.nbar == 1 and axis.n == 4


def test_yaw_channel_structure() -> None:
    assert YAW.sigma == 0.0 and YAW.shift == 0.5
    assert np.array_equal(YAW.A, [[0.0, 1.0], [0.0, 0.0]])
    assert np.array_equal(YAW.D, [[0.0], [1.0]])
    assert np.array_equal(YAW.C, [[1.0, 0.0]])


def test_channel_arrays_read_only_and_gain_shape_checked() -> None:
    with pytest.raises(ValueError):
        POS.A[0, 0] = 1.0
    with pytest.raises(ValueError, match="shape"):
        verify(POS, gains.PAPER_K2)


# ---------------------------------------------------------------- H-inf norm methods


@pytest.mark.parametrize("a", [0.1, 1.0, 7.5])
def test_norm_first_order_closed_form(a: float) -> None:
    A, B, C = [[-a]], [[1.0]], [[1.0]]
    exact = 1.0 / a
    assert hinf_norm_hamiltonian(A, B, C)[0] == pytest.approx(exact, rel=1e-6)
    assert hinf_norm_bisection(A, B, C) == pytest.approx(exact, rel=1e-6)
    assert hinf_norm_sweep(A, B, C)[0] == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("zeta", [0.05, 0.3, 0.6])
def test_norm_second_order_resonance_closed_form(zeta: float) -> None:
    wn = 3.0
    A = [[0.0, 1.0], [-(wn**2), -2 * zeta * wn]]
    B, C = [[0.0], [1.0]], [[wn**2, 0.0]]
    exact = 1.0 / (2 * zeta * math.sqrt(1 - zeta**2))  # peak of wn^2/(s^2+2 zeta wn s+wn^2)
    nh, lo, hi = hinf_norm_hamiltonian(A, B, C)
    assert lo <= exact * (1 + 1e-12) and exact <= hi * (1 + 1e-12)
    assert nh == pytest.approx(exact, rel=1e-6)
    ns, w = hinf_norm_sweep(A, B, C)
    assert ns == pytest.approx(exact, rel=1e-9)
    assert w == pytest.approx(wn * math.sqrt(1 - 2 * zeta**2), rel=1e-4)


def test_norm_mimo_against_python_control() -> None:
    import control

    rng = np.random.default_rng(3)
    A = rng.normal(size=(5, 5))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.3) * np.eye(5)
    B, C = rng.normal(size=(5, 2)), rng.normal(size=(3, 5))
    nh = hinf_norm_hamiltonian(A, B, C)[0]
    ns, w = hinf_norm_sweep(A, B, C)
    assert ns == pytest.approx(nh, rel=1e-5)
    assert hinf_norm_bisection(A, B, C) == pytest.approx(nh, rel=1e-5)
    sys = control.ss(A, B, C, np.zeros((3, 2)))
    G = np.asarray(sys(1j * np.array([w]), squeeze=False))[:, :, 0]
    assert np.linalg.svd(G, compute_uv=False)[0] == pytest.approx(ns, rel=1e-9)


def test_norm_rejects_unstable() -> None:
    with pytest.raises(ValueError, match="Hurwitz"):
        hinf_norm_hamiltonian([[0.1]], [[1.0]], [[1.0]])


# ---------------------------------------------------------------- paper gains, Eq. (66)-(67)


def _pole_set(p: np.ndarray) -> list[complex]:
    return sorted({complex(round(z.real, 2), round(abs(z.imag), 2)) for z in p}, key=abs)


def test_paper_poles() -> None:
    """The poles Eq. (66)-(67) place, to the printed digits."""
    vp = verify(POS, gains.PAPER_K1)
    assert _pole_set(vp.poles) == [complex(-4.26, 1.88), complex(-7.84, 11.45)]
    vy = verify(YAW, gains.PAPER_K2)
    assert _pole_set(vy.poles) == [complex(-0.93, 1.29)]
    assert np.allclose(vy.poles.real, -0.925) and np.allclose(abs(vy.poles.imag), 1.294, atol=5e-4)


@pytest.mark.parametrize(("name", "K"), [("position", gains.PAPER_K1), ("yaw", gains.PAPER_K2)])
def test_paper_gains_pass_theorem_1(name: str, K: np.ndarray) -> None:
    ch = CHANNELS[name]
    v = verify(ch, K, certificate=True)
    assert v.stable and v.shifted_hurwitz and v.passes
    assert v.norm_hamiltonian < 1.0
    assert v.norm_relative_difference < 1e-3
    acl_s = closed_loop(ch, K, shifted=True)
    assert hinf_norm_bisection(acl_s, ch.D, ch.C) == pytest.approx(v.norm_hamiltonian, rel=1e-5)
    # independent of heliafc's norm code: python-control's global Hamiltonian bisection
    assert _python_control_norm(acl_s, ch.D, ch.C) == pytest.approx(v.norm_hamiltonian, rel=1e-5)
    # a P > 0 for inequality (42) exists
    assert v.certificate is not None
    assert np.min(np.linalg.eigvalsh(v.certificate)) > 0.0
    assert v.certificate_max_eig < 0.0


def test_lmi55_is_the_bounded_real_lemma() -> None:
    """P from (42) gives a feasible point of LMI (55) with X = gamma^2 (2P)^-1, W = K X."""
    gamma = 1.0
    for ch, K in ((POS, gains.PAPER_K1), (YAW, gains.PAPER_K2)):
        P, resid = bounded_real_certificate(ch, K, gamma)
        assert P is not None and resid < 0.0
        X = np.asarray(gamma**2 * np.linalg.inv(2.0 * P), dtype=np.float64)
        W = K @ X
        As = ch.A + ch.shift * np.eye(ch.n)
        L = _lmi55(As, ch.B, ch.C, ch.D, X, W, gamma)
        assert np.max(np.linalg.eigvalsh(L)) <= 1e-9 * np.max(np.abs(L))


# ---------------------------------------------------------------- synthesis


@pytest.mark.parametrize("name", ["position", "yaw"])
def test_synthesized_gain_passes(name: str, synthesized: dict[str, hinf.SynthesisResult]) -> None:
    ch, res = CHANNELS[name], synthesized[name]
    assert res.solver in ("CLARABEL", "SCS") and res.status == "optimal"
    assert res.K.shape == (ch.nbar, ch.n)
    # Theorem 1 for K, checked without heliafc's closed-loop, norm or LMI code:
    # poles of A + B K + (1 + sigma^2)/2 I by numpy, the norm by python-control
    acl_s = ch.A + ch.B @ res.K + (1.0 + ch.sigma**2) / 2.0 * np.eye(ch.n)
    assert np.max(np.linalg.eigvals(acl_s).real) < 0.0
    pc = _python_control_norm(acl_s, ch.D, ch.C)
    assert pc <= res.gamma * (1 + 1e-6)
    v = verify(ch, res.K, certificate=True)
    assert pc == pytest.approx(v.norm_hamiltonian, rel=1e-5)
    assert v.norm_relative_difference < 1e-3
    assert v.certificate is not None
    # the synthesized gain differs from the paper's: LMI (55) has a large feasible set
    paper = gains.PAPER_K1 if name == "position" else gains.PAPER_K2
    assert not np.allclose(res.K, paper, rtol=0.05)
    # peak objective: the bound holds for the actual energy-to-peak gain of v
    acl = closed_loop(ch, res.K, shifted=True)
    gram = sla.solve_continuous_lyapunov(acl, -ch.D @ ch.D.T)
    e2p = math.sqrt(float(np.max(np.diag(res.K @ gram @ res.K.T))))
    assert e2p <= res.peak_bound * (1 + 1e-6)


def test_structured_equals_full_position(synthesized: dict[str, hinf.SynthesisResult]) -> None:
    full = synthesize(POS, structured=False)
    assert not full.structured and synthesized["position"].structured
    assert full.peak_bound == pytest.approx(synthesized["position"].peak_bound, rel=1e-3)
    assert np.allclose(full.K, synthesized["position"].K, rtol=2e-3, atol=1e-2)
    assert verify(POS, full.K).passes


def test_feasibility_objective_and_gamma_dependence() -> None:
    r = synthesize(YAW, objective="feasibility")
    assert verify(YAW, r.K).passes
    tight = synthesize(YAW, gamma=0.5)
    v = verify(YAW, tight.K, gamma=0.5)
    assert v.passes and v.norm_hamiltonian <= 0.5 * (1 + 1e-6)
    with pytest.raises(ValueError, match="objective"):
        synthesize(YAW, objective="bogus")  # type: ignore[arg-type]


# ---------------------------------------------------------------- failing gains


@pytest.mark.parametrize("label", list(gains.COUNTER_EXAMPLES))
def test_counter_examples_fail(label: str) -> None:
    name, K = gains.COUNTER_EXAMPLES[label]
    ch = CHANNELS[name]
    v = verify(ch, K, certificate=True)
    assert v.stable, "each counter-example is a stabilizing gain"
    assert not v.passes
    assert v.certificate is None  # no P for (42) either
    acl_s = ch.A + ch.B @ K + (1.0 + ch.sigma**2) / 2.0 * np.eye(ch.n)  # numpy, Eq. (54)
    if "not Hurwitz" in label:
        assert not v.shifted_hurwitz and math.isinf(v.norm_hamiltonian)
        assert np.max(np.linalg.eigvals(acl_s).real) >= 0.0
    else:
        assert v.shifted_hurwitz and v.norm_hamiltonian > 1.0
        assert v.norm_relative_difference < 1e-3
        pc = _python_control_norm(acl_s, ch.D, ch.C)
        assert pc > 1.0 and pc == pytest.approx(v.norm_hamiltonian, rel=1e-5)


# ---------------------------------------------------------------- DC gain (docs/control.md, 6)


def test_dc_gain_paper_values() -> None:
    dp = dc_gain(POS, gains.PAPER_K1)
    assert dp.shape == (3, 6)
    assert np.allclose(dp[:, :3], 347.9 / 4173.8 * np.eye(3))
    assert dp[0, 0] == pytest.approx(0.0834, abs=5e-5)
    assert np.allclose(dp[:, 3:], 1.0 / 4173.8 * np.eye(3))  # -1/k1
    assert dc_gain(YAW, gains.PAPER_K2)[0, 0] == pytest.approx(1.0 / 2.53)


@pytest.mark.parametrize(("name", "K"), [("position", gains.PAPER_K1), ("yaw", gains.PAPER_K2)])
def test_dc_gain_formula_and_simulation(name: str, K: np.ndarray) -> None:
    ch = CHANNELS[name]
    G = dc_gain(ch, K)
    assert np.allclose(dc_gain_formula(ch, K), G, rtol=1e-12, atol=1e-15)
    # simulate x' = (A+BK) x + D Delta from rest with a constant Delta: exact via expm
    rng = np.random.default_rng(0)
    delta = rng.normal(size=ch.mbar)
    acl = closed_loop(ch, K)
    M = np.zeros((ch.n + 1, ch.n + 1))
    M[: ch.n, : ch.n] = acl
    M[: ch.n, ch.n] = ch.D @ delta
    T = 60.0
    x_T = sla.expm(M * T)[: ch.n, ch.n]
    assert np.allclose(ch.C @ x_T, G @ delta, rtol=1e-8, atol=1e-12)


# ---------------------------------------------------------------- report and files


def test_format_report() -> None:
    v = verify(POS, gains.PAPER_K1)
    text = format_report(v, nbar=3)
    assert "PASS" in text and "-4173.8" in text and "Hamiltonian" in text
    name, K = next(iter(gains.COUNTER_EXAMPLES.values()))
    assert "FAIL" in format_report(verify(CHANNELS[name], K), nbar=3)


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_gain_file_round_trip(tmp_path: Path, suffix: str) -> None:
    gs = gains.GainSet(gains.PAPER_K1 * 1.5, gains.PAPER_K2 * 2.0, 0.9, "mine")
    p = gains.save_gains(tmp_path / f"g{suffix}", gs)
    back = gains.load_gains(p)
    assert np.array_equal(back.K1, gs.K1) and np.array_equal(back.K2, gs.K2)
    assert back.gamma == 0.9 and back.source == "mine"


def test_gain_file_per_axis_and_errors(tmp_path: Path) -> None:
    p = tmp_path / "k.json"
    p.write_text('{"K1": [-1, -2, -3, -4]}')
    g = gains.load_gains(p)
    assert np.array_equal(g.K1, gains.expand_axis_gain([[-1, -2, -3, -4]]))
    assert np.array_equal(g.K2, gains.PAPER_K2) and "K2 from paper" in g.source
    p.write_text('{"K2": [1, 2, 3]}')
    with pytest.raises(gains.GainFileError, match="K2"):
        gains.load_gains(p)
    p.write_text('{"K3": [1, 2]}')
    with pytest.raises(gains.GainFileError, match="K3"):
        gains.load_gains(p)
    with pytest.raises(gains.GainFileError, match=r"\.json or \.npz"):
        gains.load_gains(tmp_path / "k.txt")


def test_summary_report_runs() -> None:
    text, synth = gains_report.summary_report(certificate=False, counter_examples=True)
    assert text.count("Theorem 1: PASS") == 4
    assert text.count("Theorem 1: FAIL") == len(gains.COUNTER_EXAMPLES)
    assert synth.K1.shape == (3, 12) and synth.K2.shape == (1, 2)


def test_infeasible_gamma_raises_instead_of_returning_an_uncertified_gain() -> None:
    """At gamma = 0.01 the position LMI has no solution; the solver's inaccurate point gives
    an unstable K, which synthesize must refuse."""
    with pytest.raises(RuntimeError, match="no gain is certified"):
        synthesize(position_channel(), gamma=0.01)
