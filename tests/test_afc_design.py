"""Tests for the acceleration-feedback enhancement of Sec. IV.B (Eq. 56-64, 68, 69)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from heliafc.control import gains
from heliafc.control.afc import AfcSystem, Prefilter, build_afc, discretize
from heliafc.control.gains import paper_afc_position, paper_afc_yaw
from heliafc.control.hinf import Channel, closed_loop, position_channel, synthesize, yaw_channel

S_POINTS = np.array([0.0, 0.3j, 1.0j, 2.5j, 10.0j, 40.0j, 0.5 + 2.0j])


# ---------------------------------------------------------------- prefilters, Eq. (63)-(64)


@pytest.mark.parametrize(
    "pf",
    [*gains.POSITION_PREFILTERS[2:4], *gains.YAW_PREFILTERS, gains.PRINTED_EQ69_PREFILTER],
)
def test_prefilter_state_space_matches_eq63_64(pf: Prefilter) -> None:
    A, b = pf.state_space()
    c = np.zeros((1, pf.order))
    c[0, 0] = 1.0  # xi
    for s in S_POINTS:
        theta = (c @ np.linalg.solve(s * np.eye(pf.order) - A, b))[0, 0]
        assert theta == pytest.approx(pf.theta_response(s), rel=1e-12)
        # Eq. (64): (Theta + Delta)/Delta = (s^l + ... + k_0 + k_l)/(s^l + ... + k_0)
        den = np.polyval([1.0, *pf.den[::-1]], s)
        assert pf.rejection_response(s) == pytest.approx((den + pf.gain) / den, rel=1e-12)
        assert pf.rejection_response(s) == pytest.approx(1.0 + theta, rel=1e-12)


def test_paper_prefilters_reject_constant() -> None:
    for pf in (*gains.POSITION_PREFILTERS, *gains.YAW_PREFILTERS):
        assert pf.dc_rejection == 0.0
        assert abs(pf.rejection_response(0.0)) == 0.0
        # high-pass: passes high frequencies
        assert abs(pf.rejection_response(1e4j)) == pytest.approx(1.0, abs=1e-3)
    # 10 rad/s corner of the designed yaw filter s/(s+10)
    assert abs(gains.YAW_PREFILTERS[0].rejection_response(10j)) == pytest.approx(2**-0.5)


def test_printed_eq69_does_not_reject_constant() -> None:
    """Eq. (69) as printed, xi' = -xi - 10 Delta3, leaves -9 Delta3 (or +11 with v~2 = -xi)
    (docs/control.md, "Yaw prefilter, Eq. (69)")."""
    assert gains.PRINTED_EQ69_PREFILTER.dc_rejection == pytest.approx(-9.0)
    flipped = Prefilter(gains.PRINTED_EQ69_PREFILTER.den, -gains.PRINTED_EQ69_PREFILTER.gain)
    assert flipped.dc_rejection == pytest.approx(11.0)


def test_binomial_reproduces_eq68_and_validation() -> None:
    assert Prefilter.binomial(3, 5.0) == gains.POSITION_PREFILTERS[0]
    assert Prefilter.binomial(1, 10.0) == gains.POSITION_PREFILTERS[3]
    assert Prefilter.binomial(1, 10.0) == gains.YAW_PREFILTERS[0]
    with pytest.raises(ValueError, match="Hurwitz"):
        Prefilter((-1.0,), 1.0)
    with pytest.raises(ValueError):
        Prefilter((), 1.0)


# ---------------------------------------------------------------- build_afc, Eq. (59), (68)


def test_build_afc_reproduces_eq68() -> None:
    afc = paper_afc_position()
    assert afc.nz == 12 and afc.offsets == (0, 3, 6, 9, 10, 11)
    for axis in range(3):
        o = 3 * axis
        row = afc.Cz[axis]
        # v~1 = xi'' + xi_{4..6} + 347.9 xi + 24.2 xi'
        assert row[o] == pytest.approx(347.9)
        assert row[o + 1] == pytest.approx(24.2)
        assert row[o + 2] == pytest.approx(1.0)
        assert row[9 + axis] == pytest.approx(1.0)
        assert np.count_nonzero(row) == 4
        # xi''' = -15 xi'' - 75 xi' - 125 xi - 125 Delta1
        assert np.array_equal(afc.Az[o + 2, o : o + 3], [-125.0, -75.0, -15.0])
        assert afc.Bz[o + 2, axis] == -125.0
        # xi_{4..6}' = -10 xi - 10 Delta2
        assert afc.Az[9 + axis, 9 + axis] == -10.0 and afc.Bz[9 + axis, 3 + axis] == -10.0


def test_build_afc_yaw() -> None:
    afc = paper_afc_yaw()
    assert np.array_equal(afc.Az, [[-10.0]]) and np.array_equal(afc.Bz, [[-10.0]])
    assert np.array_equal(afc.Cz, [[1.0]])  # v~2 = xi (derivation, not -xi of Eq. 69)


def test_build_afc_order_too_low_raises() -> None:
    low = (*[Prefilter((4.0, 4.0), -4.0)] * 3, *gains.POSITION_PREFILTERS[3:])
    with pytest.raises(ValueError, match="derivative 2 of xi_1.*order 2"):
        build_afc(position_channel(), gains.PAPER_K1, low)
    with pytest.raises(ValueError, match="prefilters"):
        build_afc(position_channel(), gains.PAPER_K1, gains.POSITION_PREFILTERS[:3])


def _general_channel() -> Channel:
    """nbar = 2, 3 blocks, disturbances entering blocks 2 and 3 with dense columns."""
    rng = np.random.default_rng(7)
    D = np.zeros((6, 3))
    D[2:, :] = rng.normal(size=(4, 3))
    return Channel.chain("general", 2, 3, D, 0.5)


def _general_gain() -> np.ndarray:
    rng = np.random.default_rng(11)
    ch = _general_channel()
    # an LQR gain plus a small random perturbation: stabilizing, no special structure
    P = sla.solve_continuous_are(ch.A, ch.B, np.eye(6), np.eye(2))
    return -(ch.B.T @ P) + 0.01 * rng.normal(size=(2, 6))


def _closed_loop_tf(ch: Channel, K: np.ndarray, afc: AfcSystem, s: complex) -> np.ndarray:
    """Delta -> y of [x' = (A+BK) x + B v~ + D Delta, z' = Az z + Bz Delta]."""
    acl = closed_loop(ch, K)
    big_a = np.block([[acl, ch.B @ afc.Cz], [np.zeros((afc.nz, ch.n)), afc.Az]])
    big_b = np.vstack([ch.D, afc.Bz])
    big_c = np.hstack([ch.C, np.zeros((ch.nbar, afc.nz))])
    return big_c @ np.linalg.solve(s * np.eye(big_a.shape[0]) - big_a, big_b)


def _cases() -> list[tuple[str, Channel, np.ndarray, tuple[Prefilter, ...]]]:
    gen = _general_channel()
    return [
        ("position-paper", position_channel(), gains.PAPER_K1, gains.POSITION_PREFILTERS),
        ("yaw-paper", yaw_channel(), gains.PAPER_K2, gains.YAW_PREFILTERS),
        ("yaw-printed69", yaw_channel(), gains.PAPER_K2, (gains.PRINTED_EQ69_PREFILTER,)),
        (
            "general",
            gen,
            _general_gain(),
            (
                Prefilter.binomial(2, 3.0),
                Prefilter((6.0, 11.0, 6.0), -6.0),
                Prefilter((2.0, 3.0), 1.0),
            ),
        ),
    ]


@pytest.mark.parametrize("case", _cases(), ids=lambda c: c[0])
def test_eq60_transfer_function(
    case: tuple[str, Channel, np.ndarray, tuple[Prefilter, ...]],
) -> None:
    """y/Delta of the AFC loop = C (sI-(A+BK))^-1 D diag((Theta_j+Delta_j)/Delta_j)."""
    _, ch, K, pfs = case
    afc = build_afc(ch, K, pfs)
    acl = closed_loop(ch, K)
    for s in S_POINTS[1:]:
        lhs = _closed_loop_tf(ch, K, afc, s)
        g = ch.C @ np.linalg.solve(s * np.eye(ch.n) - acl, ch.D)
        rhs = g @ np.diag([p.rejection_response(s) for p in pfs])
        assert np.allclose(lhs, rhs, rtol=1e-9, atol=1e-12 * np.max(np.abs(rhs)))


def test_eq60_with_synthesized_gain() -> None:
    ch = position_channel()
    K = synthesize(ch).K
    afc = build_afc(ch, K, gains.POSITION_PREFILTERS)
    assert afc.Cz[0, 0] == pytest.approx(-K[0, 6]) and afc.Cz[0, 1] == pytest.approx(-K[0, 9])
    acl = closed_loop(ch, K)
    for s in S_POINTS:
        lhs = _closed_loop_tf(ch, K, afc, s)
        g = ch.C @ np.linalg.solve(s * np.eye(ch.n) - acl, ch.D)
        rhs = g @ np.diag([p.rejection_response(s) for p in gains.POSITION_PREFILTERS])
        assert np.allclose(lhs, rhs, atol=1e-12)


def test_afc_removes_steady_error_time_domain() -> None:
    """Constant Delta from rest: H-inf alone leaves dc_gain * Delta, AFC drives y to 0."""
    ch = position_channel()
    afc = paper_afc_position()
    delta = np.array([0.5, -1.0, 2.0, 3.0, -2.0, 1.0])
    acl = closed_loop(ch, gains.PAPER_K1)
    n, nz = ch.n, afc.nz
    M = np.zeros((n + nz + 1, n + nz + 1))
    M[:n, :n] = acl
    M[:n, n : n + nz] = ch.B @ afc.Cz
    M[n : n + nz, n : n + nz] = afc.Az
    M[:n, -1] = ch.D @ delta
    M[n : n + nz, -1] = afc.Bz @ delta
    state = sla.expm(M * 30.0)[:-1, -1]
    assert np.max(np.abs(ch.C @ state[:n])) < 1e-9


# ---------------------------------------------------------------- discretize


def test_discretize_matches_zoh_and_simulation() -> None:
    afc = paper_afc_position()
    h = 0.01
    Phi, Gamma = discretize(afc, h)
    Ad, Bd, *_ = cont2discrete((afc.Az, afc.Bz, afc.Cz, np.zeros((3, 6))), h, method="zoh")
    assert np.allclose(Phi, Ad, atol=1e-12) and np.allclose(Gamma, Bd, atol=1e-12)
    # piecewise-constant Delta over 20 steps, integrated by solve_ivp
    rng = np.random.default_rng(5)
    deltas = rng.normal(size=(20, 6))
    z = np.zeros(afc.nz)
    zc = np.zeros(afc.nz)
    for d in deltas:
        z = Phi @ z + Gamma @ d
        sol = solve_ivp(
            lambda _t, x, d=d: afc.Az @ x + afc.Bz @ d, (0.0, h), zc, rtol=1e-11, atol=1e-13
        )
        zc = sol.y[:, -1]
    assert np.allclose(z, zc, rtol=1e-7, atol=1e-10)
    with pytest.raises(ValueError):
        discretize(afc, 0.0)
