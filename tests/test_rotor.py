"""Tests of the rotor model, Eq. (7)-(10) (heliafc.model.rotor, docs/rotor.md)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from heliafc.model.rotor import (
    BEMT,
    PRINTED,
    printed_linear_terms,
    rotor_thrust_torque,
    rotor_thrust_torque_quadrature,
    thrust_torque,
)
from heliafc.params import load_helicopter

HELI = load_helicopter("paper")
MAIN = HELI.main_rotor
TAIL = HELI.tail_rotor
ROTORS = {"main": MAIN, "tail": TAIL}
MG = HELI.body.m * HELI.g


def _args(r):
    return (r.rho, r.Omega, r.a, r.b, r.c, r.R1, r.R0, r.cd)


def _thrust_scale(r) -> float:
    """m3 (R1^3 - R0^3)/3, N/rad: the size of dT/dtheta."""
    return 0.5 * r.rho * r.Omega**2 * r.a * r.b * r.c * (r.R1**3 - r.R0**3) / 3.0


def _a_over_4pi(r) -> float:
    return 0.5 * r.a * r.b * r.c * r.Omega / (4.0 * math.pi)


THETAS = [1e-8, 1e-5, 1e-3, 0.004, 0.01, 0.03, 0.07, 0.1, 0.16, 0.25]
VCS = [-2.0, -0.6, 0.0, 0.45, 2.0]


@pytest.mark.parametrize("name", ["main", "tail"])
@pytest.mark.parametrize("kind", [BEMT, PRINTED])
def test_closed_form_equals_quadrature(name, kind):
    r = ROTORS[name]
    atol_T = 1e-13 * _thrust_scale(r)  # only matters at T's zero crossing in climb
    for th in THETAS + [-t for t in THETAS[2:]]:
        for vc in VCS:
            T, Q = rotor_thrust_torque(kind, th, vc, *_args(r))
            Tq, Qq = rotor_thrust_torque_quadrature(kind, th, vc, *_args(r))
            assert abs(T - Tq) <= 1e-9 * abs(Tq) + atol_T, (name, kind, th, vc, T, Tq)
            assert abs(Q - Qq) <= 1e-9 * abs(Qq), (name, kind, th, vc, Q, Qq)


@pytest.mark.parametrize("name", ["main", "tail"])
def test_closed_form_at_zero_collective(name):
    r = ROTORS[name]
    for vc in VCS:
        T, Q = rotor_thrust_torque(BEMT, 0.0, vc, *_args(r))
        Tq, Qq = rotor_thrust_torque_quadrature(BEMT, 0.0, vc, *_args(r))
        assert T == 0.0  # |Vc| < A/(4 pi): u0 = 0 exactly
        assert abs(Tq) < 1e-12 * _thrust_scale(r)
        assert Q == pytest.approx(Qq, rel=1e-12)
        profile = 0.5 * r.rho * r.Omega**2 * r.b * r.c * r.cd * (r.R1**4 - r.R0**4) / 4.0
        assert Q == pytest.approx(profile, rel=1e-12)


@pytest.mark.parametrize("name", ["main", "tail"])
def test_fast_climb_and_descent_against_quadrature(name):
    """Outside [-2, 2] m/s, including the windmill root Vc > A/(4 pi) and m5 = 0."""
    r = ROTORS[name]
    vcs = [-10.0, 10.0, _a_over_4pi(r), 1.5 * _a_over_4pi(r)]
    for th in [0.0, 1e-6, 0.02, 0.1, 0.4, -0.02, -0.4]:
        for vc in vcs:
            T, Q = rotor_thrust_torque(BEMT, th, vc, *_args(r))
            Tq, Qq = rotor_thrust_torque_quadrature(BEMT, th, vc, *_args(r))
            assert abs(T - Tq) <= 1e-9 * abs(Tq) + 1e-12 * _thrust_scale(r)
            assert Q == pytest.approx(Qq, rel=1e-9)


def test_printed_linear_terms_reproduce_S_constants():
    s = HELI.simplified_aero
    for r, s1, s2 in ((MAIN, s.S_TM1, s.S_TM2), (TAIL, s.S_TT1, s.S_TT2)):
        k, o = printed_linear_terms(0.0, r.rho, r.Omega, r.a, r.b, r.c, r.R1, r.R0)
        assert k == pytest.approx(s1, rel=0.01)
        assert o == pytest.approx(s2, rel=0.01)
    k, o = printed_linear_terms(0.0, *_args(MAIN)[:7])
    assert k == pytest.approx(1780.7, abs=0.1)
    assert o == pytest.approx(40.15, abs=0.01)


def test_printed_thrust_close_to_design_model():
    s = HELI.simplified_aero
    for th in np.linspace(0.0, 0.23, 47):
        T = thrust_torque(PRINTED, th, 0.0, MAIN)[0]
        assert abs(T - (s.S_TM1 * th + s.S_TM2)) < 0.15
    # the induced term is 1/Omega of the consistent one: T(0) = 40.15 (1 - 1/Omega)
    assert thrust_torque(PRINTED, 0.0, 0.0, MAIN)[0] == pytest.approx(
        40.153 * (1.0 - 1.0 / MAIN.Omega), abs=2e-3
    )


def _hover(kind):
    from scipy.optimize import brentq

    return brentq(lambda t: thrust_torque(kind, t, 0.0, MAIN)[0] - MG, -0.5, 0.5, xtol=1e-13)


def test_bemt_reproduces_notes_numbers():
    assert _hover(BEMT) == pytest.approx(0.100, abs=0.002)
    assert thrust_torque(BEMT, 0.030, 0.0, MAIN)[0] == pytest.approx(17.2, abs=0.1)
    assert thrust_torque(BEMT, 0.100, 0.0, MAIN)[0] == pytest.approx(93.2, abs=0.3)


def test_printed_hover_matches_design_model():
    s = HELI.simplified_aero
    assert _hover(PRINTED) == pytest.approx((MG - s.S_TM2) / s.S_TM1, abs=1e-4)


def test_hover_torque_bemt_consistent_with_momentum_power():
    """BEMT induced torque at hover is a little above the ideal uniform-inflow value."""
    import dataclasses

    r0 = dataclasses.replace(MAIN, cd=0.0)
    th = _hover(BEMT)
    Qi = thrust_torque(BEMT, th, 0.0, r0)[1]
    P_ideal = MG**1.5 / math.sqrt(2.0 * MAIN.rho * math.pi * (MAIN.R1**2 - MAIN.R0**2))
    assert 1.0 < Qi * MAIN.Omega / P_ideal < 1.15


def _eq8_repaired(theta, vc, rho, Omega, a, b, c, R1, R0, cd):
    """Literal transcription of Eq. (8)-(10) with the three OCR repairs of docs/rotor.md."""
    m1 = Omega / 2 * a * b * c + 4 * math.pi * vc
    m2 = 8 * math.pi * Omega**2 * a * b * c
    m4 = m2 * theta
    m5 = m1**2 - vc * m2 / Omega
    n1 = rho / 2 * Omega**2 * b * c
    n2 = vc - m1 / (8 * math.pi)
    n3 = a / (8 * math.pi * Omega) ** 2
    n4 = m1**2 + m5
    n5 = a * vc / (4 * math.pi * Omega**2)
    n6 = a * (vc / Omega) ** 2
    n7 = a * theta / Omega * n2 - n3 * m4
    n8 = a * theta / (8 * math.pi * Omega)
    n9 = n3 * n4 - n5 * m1 + n6
    n10 = 2 * m1 * n3 - n5

    def f8(r):
        return (15 * m4**2 * r**2 - 12 * m4 * m5 * r + 8 * m5**2) * (m4 * r + m5) ** 1.5

    def f10(r):
        return (3 * m4 * r - 2 * m5) * (m4 * r + m5) ** 1.5  # repair: m4, not m2

    return (
        n1 * n7 * (R1**3 - R0**3) / 3
        - n1 * n9 / 2 * (R1**2 - R0**2)  # repair: R^2, not R^3
        + cd * n1 / 4 * (R1**4 - R0**4)
        + 2 * n1 * n8 / (105 * m4**3) * (f8(R1) - f8(R0))
        + 2 * n1 * n10 / (15 * m4**2) * (f10(R1) - f10(R0))  # repair: m4^2, not m4^3
    )


@pytest.mark.parametrize("name", ["main", "tail"])
def test_repaired_eq8_equals_model_torque(name):
    r = ROTORS[name]
    for th in [0.02, 0.05, 0.1, 0.2, 0.25]:
        for vc in VCS:
            Q = rotor_thrust_torque(BEMT, th, vc, *_args(r))[1]
            assert _eq8_repaired(th, vc, *_args(r)) == pytest.approx(Q, rel=1e-8)
            assert rotor_thrust_torque(PRINTED, th, vc, *_args(r))[1] == Q


@settings(max_examples=300, deadline=None)
@given(
    th=st.floats(-3.0, 3.0, allow_nan=False),
    vc=st.floats(-10.0, 10.0, allow_nan=False),
    main=st.booleans(),
)
def test_bemt_symmetry(th, vc, main):
    r = MAIN if main else TAIL
    T1, Q1 = rotor_thrust_torque(BEMT, th, vc, *_args(r))
    T2, Q2 = rotor_thrust_torque(BEMT, -th, -vc, *_args(r))
    assert math.isfinite(T1) and math.isfinite(Q1)
    if th != 0.0:
        assert T1 == -T2 and Q1 == Q2


def _isolated_steps(y: np.ndarray, atol: float) -> np.ndarray:
    """Indices of grid steps much larger than both neighbours (a jump, not a slope)."""
    d = np.abs(np.diff(y))
    nb = np.maximum(np.r_[d[1:2], d[:-1]], np.r_[d[1:], d[-2:-1]])
    return np.nonzero(d > 5.0 * nb + atol)[0]


@pytest.mark.parametrize("kind", [BEMT, PRINTED])
@pytest.mark.parametrize("name", ["main", "tail"])
def test_finite_and_continuous_on_wide_grid(kind, name):
    r = ROTORS[name]
    th = np.linspace(-1.0, 1.0, 10001)  # step 2e-4, contains 0
    lim = _a_over_4pi(r)
    atol = 1e-9 * _thrust_scale(r)
    for vc in np.linspace(-10.0, 10.0, 21):
        TQ = np.array([rotor_thrust_torque(kind, t, vc, *_args(r)) for t in th])
        assert np.all(np.isfinite(TQ))
        jT = _isolated_steps(TQ[:, 0], atol)
        jQ = _isolated_steps(TQ[:, 1], atol)
        if abs(vc) > lim:
            # ideal momentum theory has no continuous root here (docs/rotor.md, "Limits"):
            # BEMT thrust and (both models') torque may jump, once, at theta = 0
            def at_zero(j):
                return th[j] <= 0.0 <= th[j + 1]

            assert len(jQ) <= 1 and all(at_zero(j) for j in jQ)
            assert len(jT) <= (1 if kind == BEMT else 0) and all(at_zero(j) for j in jT)
            continue
        assert len(jT) == 0 and len(jQ) == 0, (vc, th[jT], th[jQ])
    for big in (3.0, -3.0, 30.0, 1e4):
        for vc in (-50.0, 0.0, 50.0):
            assert all(math.isfinite(x) for x in rotor_thrust_torque(kind, big, vc, *_args(r)))


@pytest.mark.parametrize("name", ["main", "tail"])
def test_continuity_at_zero_collective(name):
    r = ROTORS[name]
    for vc in [-2.0, -0.3, 0.0, 0.3, 2.0]:
        for eps in (1e-6, 1e-9):
            Tp, Qp = rotor_thrust_torque(BEMT, eps, vc, *_args(r))
            Tm, Qm = rotor_thrust_torque(BEMT, -eps, vc, *_args(r))
            assert abs(Tp - Tm) < 10.0 * _thrust_scale(r) * eps
            assert Qp == pytest.approx(Qm, abs=50.0 * eps)
            T0, Q0 = rotor_thrust_torque(PRINTED, 0.0, vc, *_args(r))
            Tp, _ = rotor_thrust_torque(PRINTED, eps, vc, *_args(r))
            Tm, _ = rotor_thrust_torque(PRINTED, -eps, vc, *_args(r))
            assert abs(Tp - T0) < 2.0 * _thrust_scale(r) * eps
            assert abs(Tm - T0) < 2.0 * _thrust_scale(r) * eps


def test_printed_clamp_region_continuous():
    """Negative collective beyond the radicand root: Eq. (7) integrand clamped at 0."""
    r = TAIL
    A = 0.5 * r.a * r.b * r.c * r.Omega
    th_root = -(A**2) / (16.0 * math.pi * r.Omega * A * r.R1)  # radicand 0 at R1
    th = np.linspace(th_root - 0.02, th_root + 0.02, 4001)
    T = np.array([rotor_thrust_torque(PRINTED, t, 0.0, *_args(r))[0] for t in th])
    assert np.all(np.diff(T) > 0.0)
    assert np.abs(np.diff(T)).max() < 1.01 * _thrust_scale(r) * (th[1] - th[0])


@pytest.mark.parametrize("name", ["main", "tail"])
def test_thrust_increases_with_collective(name):
    r = ROTORS[name]
    th = np.linspace(-1.0, 1.0, 4001)
    for kind in (BEMT, PRINTED):
        for vc in np.linspace(-10.0, 10.0, 21):
            T = np.array([rotor_thrust_torque(kind, t, vc, *_args(r))[0] for t in th])
            d = np.diff(T)
            if kind == PRINTED or vc == 0.0:
                assert np.all(d[th[1:] != 0.0] > 0.0) or np.all(d > 0.0)
            else:
                # momentum theory's blocked-flow root: a dip within |theta| < 0.035 rad
                # on the climb side of theta = 0 (docs/rotor.md, "Limits")
                keep = np.abs(th[:-1]) > 0.035
                assert np.all(d[keep] > 0.0)


def test_unknown_kind_raises():
    with pytest.raises(ValueError):
        rotor_thrust_torque(7, 0.1, 0.0, *_args(MAIN))
    with pytest.raises(ValueError):
        rotor_thrust_torque_quadrature(7, 0.1, 0.0, *_args(MAIN))


_GRID = [
    (k, t, v)
    for k in (BEMT, PRINTED)
    for t in (-0.4, -1e-7, 0.0, 3e-6, 0.1)
    for v in (-3.0, 0.0, 6.0)
]

_SCRIPT = """
import json, sys
from heliafc.model.rotor import rotor_thrust_torque
args = json.loads(sys.argv[1])
grid = json.loads(sys.argv[2])
print(json.dumps([rotor_thrust_torque(k, t, v, *a) for a in args for (k, t, v) in grid]))
"""


def test_compiled_equals_plain_python():
    args = [list(_args(MAIN)), list(_args(TAIL))]
    compiled = [rotor_thrust_torque(k, t, v, *a) for a in args for (k, t, v) in _GRID]
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT, json.dumps(args), json.dumps(_GRID)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    plain = json.loads(out.stdout)
    assert len(plain) == len(compiled)
    for (T, Q), (Tp, Qp) in zip(compiled, plain, strict=True):
        assert abs(T - Tp) <= 1e-12 * abs(T) + 1e-300
        assert abs(Q - Qp) <= 1e-12 * abs(Q)


@pytest.mark.parametrize("rotor", ["main", "tail"])
@pytest.mark.parametrize("x", [-0.25, -0.1, -1e-3, 1e-3, 0.1, 0.25])
def test_deviation_integrals_series_either_sign_against_quadrature(rotor: str, x: float) -> None:
    """The series of ``deviation_integrals`` (used by the printed model for theta < 0
    too) against direct quadrature of r^j D^n, D = sqrt(m5 + beta r) - sqrt(m5)."""
    from scipy.integrate import quad

    from heliafc.model.rotor_moments import deviation_integrals

    r = ROTORS[rotor]
    m5 = (0.5 * r.a * r.b * r.c * r.Omega) ** 2
    beta = x * m5 / r.R1  # |beta| R1 / m5 = |x|: the series regime
    s0 = math.sqrt(m5)

    def moment(j: int, n: int) -> float:
        # D = beta r / (sqrt(m5 + beta r) + s0): no cancellation for small beta
        def f(rr: float) -> float:
            return rr**j * (beta * rr / (math.sqrt(m5 + beta * rr) + s0)) ** n

        return quad(f, r.R0, r.R1, epsabs=0.0, epsrel=1e-13)[0]

    got = deviation_integrals(m5, beta, r.R1, r.R0)
    want = (moment(1, 1), moment(2, 1), moment(1, 2), moment(1, 3))
    for g, w in zip(got, want, strict=True):
        assert g == pytest.approx(w, rel=1e-11, abs=0.0)


#: (theta, Vc, T) of the printed model, main rotor, small negative pitch (the series
#: branch, |x| from 0.013 to 0.22), computed with the explicit negative-beta loop
#: that `_printed_thrust` had before it called `deviation_integrals`.
PRINTED_NEGATIVE_REFERENCE = [
    (-0.0001, 0.0, 39.74132775039513),
    (-0.0005, 0.0, 39.03329081443341),
    (-0.001, 1.0, 28.79115323454964),
    (-0.0015, -3.0, 65.33890255393962),
]


def test_printed_thrust_negative_pitch_unchanged_by_the_shared_series() -> None:
    for theta, vc, want in PRINTED_NEGATIVE_REFERENCE:
        got = rotor_thrust_torque(PRINTED, theta, vc, *_args(MAIN))[0]
        assert got == pytest.approx(want, rel=1e-15, abs=0.0)
