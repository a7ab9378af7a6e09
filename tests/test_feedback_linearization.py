"""Feedback linearization (Eq. 14-19) and inverse aerodynamics (Eq. 31)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from heliafc.control.feedback_linearization import fl_terms, wrap_angle
from heliafc.control.solve4 import solve4
from heliafc.model.inverse_aero import inverse_aero
from heliafc.model.layout import pack_params
from heliafc.model.plant import design_loads
from heliafc.model.rigid_body import euler_from_rot, euler_to_quat, quat_to_rot
from heliafc.params import load_helicopter

H = load_helicopter("paper")
P = pack_params(H)
m = H.body.m
Ib = H.body.inertia
g = H.g


def test_inverse_aero_matches_printed_matrix_form() -> None:
    """Eq. (31) as printed: u = Minv ([L, M, N, T] - offset), built here independently."""
    s = H.simplified_aero
    Mx = np.array(
        [
            [0, s.S_L1, s.S_L2 * s.S_QM1, 0],
            [s.S_M1, 0, s.S_M2 * s.S_TM1, s.S_M3 * s.S_QT1],
            [0, 0, s.S_N1 * s.S_QM1, s.S_N2 * s.S_TT1],
            [0, 0, s.S_TM1, 0],
        ]
    )
    off = np.array(
        [
            s.S_L2 * s.S_QM2,
            s.S_M3 * s.S_QT2 + s.S_M2 * s.S_TM2,
            s.S_N2 * s.S_TT2 + s.S_N1 * s.S_QM2,
            s.S_TM2,
        ]
    )
    rng = np.random.default_rng(0)
    u = np.zeros(4)
    loads = np.zeros(4)
    for _ in range(20):
        L, M, N = rng.normal(0, 3, 3)
        T = rng.uniform(20, 200)
        inverse_aero(P, T, L, M, N, u)
        expected = np.linalg.solve(Mx, np.array([L, M, N, T]) - off)
        assert np.allclose(u, expected, rtol=1e-12, atol=1e-14)
        design_loads(P, u, loads)  # and Eq. (30) maps it back
        assert np.allclose(loads, [T, L, M, N], rtol=1e-12, atol=1e-12)


def _flow(euler0: np.ndarray, w0: np.ndarray, T0: float, Td: float, Tdd: float, M: np.ndarray):
    """Exact trajectory of the design model (12) with constant moment and T'' (no gravity
    needed for derivatives >= 3), returning p''(t) and psi(t) as functions."""
    q0 = np.zeros(4)
    euler_to_quat(*euler0, q0)

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        q, w = s[:4], s[4:]
        dq = 0.5 * np.array(
            [
                -q[1] * w[0] - q[2] * w[1] - q[3] * w[2],
                q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
                q[0] * w[1] + q[3] * w[0] - q[1] * w[2],
                q[0] * w[2] + q[1] * w[1] - q[2] * w[0],
            ]
        )
        dw = np.linalg.solve(Ib, M - np.cross(w, Ib @ w))
        return np.concatenate([dq, dw])

    h = 2e-3
    ts = np.array([-2 * h, -h, 0.0, h, 2 * h])
    fwd = solve_ivp(
        rhs,
        (0, 2 * h),
        np.concatenate([q0, w0]),
        t_eval=ts[2:],
        rtol=1e-13,
        atol=1e-15,
        method="DOP853",
    )
    bwd = solve_ivp(
        rhs,
        (0, -2 * h),
        np.concatenate([q0, w0]),
        t_eval=[0.0, -h, -2 * h],
        rtol=1e-13,
        atol=1e-15,
        method="DOP853",
    )
    states = [bwd.y[:, 2], bwd.y[:, 1], fwd.y[:, 0], fwd.y[:, 1], fwd.y[:, 2]]
    acc, psi = [], []
    R = np.zeros((3, 3))
    for t, s in zip(ts, states, strict=True):
        quat_to_rot(s[:4] / np.linalg.norm(s[:4]), R)
        T = T0 + Td * t + 0.5 * Tdd * t * t
        acc.append(np.array([0, 0, g]) - T / m * R[:, 2])  # Eq. (12)
        psi.append(euler_from_rot(R)[2])
    acc_a, psi_a = np.array(acc), np.array(psi)
    # central 5-point second derivative
    c = np.array([-1, 16, -30, 16, -1]) / (12 * h * h)
    return c @ acc_a, c @ psi_a


@pytest.mark.parametrize("seed", range(6))
def test_A_B_match_finite_differences(seed: int) -> None:
    rng = np.random.default_rng(seed)
    euler0 = rng.uniform([-0.5, -0.5, -3], [0.5, 0.5, 3])
    w0 = rng.normal(0, 0.8, 3)
    T0, Td, Tdd = rng.uniform(60, 120), rng.normal(0, 20), rng.normal(0, 200)
    M = rng.normal(0, 2, 3)
    p4_fd, psi2_fd = _flow(euler0, w0, T0, Td, Tdd, M)
    q = np.zeros(4)
    R = np.zeros((3, 3))
    euler_to_quat(*euler0, q)
    quat_to_rot(q, R)
    A = np.zeros(4)
    B = np.zeros((4, 4))
    fl_terms(P, R, euler0[0], euler0[1], w0, T0, Td, A, B)
    pred = A + B @ np.concatenate([[Tdd], M])  # Eq. (17)
    scale = np.abs(pred[:3]).max() + 1.0
    assert np.allclose(pred[:3], p4_fd, atol=2e-5 * scale), (pred[:3], p4_fd)
    assert pred[3] == pytest.approx(psi2_fd, abs=2e-5 * (abs(psi2_fd) + 1.0))


def test_B_invertible_except_zero_thrust() -> None:
    rng = np.random.default_rng(3)
    q = np.zeros(4)
    R = np.zeros((3, 3))
    A = np.zeros(4)
    B = np.zeros((4, 4))
    out = np.zeros(4)
    work = np.zeros((4, 5))
    for _ in range(20):
        e = rng.uniform([-0.8, -0.8, -3], [0.8, 0.8, 3])
        euler_to_quat(*e, q)
        quat_to_rot(q, R)
        fl_terms(P, R, e[0], e[1], rng.normal(0, 1, 3), 93.0, 0.0, A, B)
        rhs = rng.normal(0, 1, 4)
        assert solve4(B, rhs, out, work)
        assert np.allclose(B @ out, rhs, atol=1e-10)
        assert np.allclose(out, np.linalg.solve(B, rhs), rtol=1e-9, atol=1e-9)
    fl_terms(P, R, 0.1, 0.1, np.zeros(3), 0.0, 0.0, A, B)  # T_M = 0: B1 loses rank
    assert abs(np.linalg.det(B)) < 1e-12
    assert not solve4(B, np.ones(4), out, work)


def test_wrap_angle_equals_python_modulo_bit_for_bit() -> None:
    """The compiled wrap (its branches one turn either side of [-pi, pi) and the fmod
    beyond) against Python's float modulo, the definition, on random angles and the edges
    of every branch (odd multiples of pi and their neighbours)."""
    rng = np.random.default_rng(7)
    edges = [0.0, -0.0, 1e-300, -1e-300, 1e6, -1e6, 2 * math.pi, -2 * math.pi]
    for k in (-5, -3, -1, 1, 3, 5):  # y = a + pi at -4 pi, -2 pi, 0, 2 pi, 4 pi, 6 pi
        a = k * math.pi
        edges += [a, math.nextafter(a, -math.inf), math.nextafter(a, math.inf)]
    for a in [*edges, *rng.uniform(-20.0, 20.0, 2000), *rng.uniform(-3.2, 3.2, 2000)]:
        want = (a + math.pi) % (2.0 * math.pi) - math.pi
        got = wrap_angle(float(a))
        assert np.float64(got).tobytes() == np.float64(want).tobytes(), a
    assert math.isnan(wrap_angle(math.nan))
