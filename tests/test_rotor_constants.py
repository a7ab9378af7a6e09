"""The bemt rotor as the compiled loops evaluate it: its constants computed once per run
into the parameter vector, both rotors' closed forms side by side with the full function
where they need the series, and the antiderivatives sharing their square roots. Each is
compared with the full :func:`rotor_thrust_torque` (bit for bit) or with closed forms
written out here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heliafc.model.layout import P_BEMT_MAIN, P_BEMT_TAIL, pack_params
from heliafc.model.loads import ROTOR_BEMT, rotor_loads4
from heliafc.model.rotor import (
    BC_A,
    BEMT,
    N_BEMT_CONSTANTS,
    bemt_constants,
    rotor_thrust_torque,
)
from heliafc.model.rotor_moments import _g12, g1, g2
from heliafc.params import load_helicopter

H = load_helicopter("paper")
P = pack_params(H)
ROTORS = ((H.main_rotor, P_BEMT_MAIN), (H.tail_rotor, P_BEMT_TAIL))


def _args(r) -> tuple[float, ...]:
    return (r.rho, r.Omega, r.a, r.b, r.c, r.R1, r.R0, r.cd)


@pytest.mark.parametrize("which", [0, 1])
def test_parameter_vector_holds_each_rotors_constants(which: int) -> None:
    """The derived block against the printed definitions written out here (to rounding),
    and equal to :func:`bemt_constants` of the rotor's parameters (bit for bit)."""
    r, o = ROTORS[which]
    k = P[o : o + N_BEMT_CONSTANTS]
    A = 0.5 * r.a * r.b * r.c * r.Omega
    n1 = 0.5 * r.rho * r.Omega**2 * r.b * r.c
    expected = [
        A,
        16.0 * math.pi * r.Omega * A,
        A / (4.0 * math.pi),
        16.0 * math.pi * A,
        128.0 * math.pi**2 * A,
        r.rho * A,
        r.rho * A / r.Omega,
        n1 * r.cd * (r.R1**4 - r.R0**4) / 4.0,
        (r.R1**2 - r.R0**2) / 2.0,
        (r.R1**3 - r.R0**3) / 3.0,
    ]
    np.testing.assert_allclose(k, expected, rtol=4e-16, atol=0.0)
    assert k[BC_A] == A
    assert list(k) == list(bemt_constants(*_args(r)))


# collectives through zero (the series and beta = 0), both signs, and climb speeds on both
# sides of A / (4 pi) (the inflow at zero collective switching on)
THETAS = (-0.3, -0.05, -1e-6, -1e-12, 0.0, 1e-12, 1e-6, 1e-3, 0.05, 0.3)
VCS = (-12.0, -1.0, 0.0, 0.5, 3.0, 12.0)


def test_side_by_side_closed_forms_equal_the_full_function_bit_for_bit() -> None:
    """:func:`rotor_loads4` of the bemt rotor (the closed forms from the parameter vector's
    constants, the full function where they give NaN) against :func:`rotor_thrust_torque`
    of each rotor with its raw parameters."""
    fallbacks = 0
    for thM in THETAS:
        for vm in VCS:
            thT, vt = -0.7 * thM, 0.3 * vm
            got = rotor_loads4(P, ROTOR_BEMT, thM, thT, vm, vt)
            TM, QM = rotor_thrust_torque(BEMT, thM, vm, *_args(H.main_rotor))
            TT, QT = rotor_thrust_torque(BEMT, thT, vt, *_args(H.tail_rotor))
            assert got == (TM, QM, TT, QT), (thM, vm)
            fallbacks += abs(thM) < 1e-5
    assert fallbacks > 0  # the grid reaches the series and theta = 0


def _antiderivatives(r: float, m5: float, beta: float) -> tuple[float, float]:
    """Int r sqrt(m5 + beta r) dr and Int r^2 sqrt(m5 + beta r) dr (Eq. (7), (8)), written
    out here in plain Python, each with its own square root; 0 where the radicand is <= 0."""
    q = m5 + beta * r
    if q <= 0.0:
        return 0.0, 0.0
    v1 = 2.0 * (3.0 * beta * r - 2.0 * m5) * q * math.sqrt(q) / (15.0 * beta * beta)
    poly = 15.0 * beta * beta * r * r - 12.0 * m5 * beta * r + 8.0 * m5 * m5
    return v1, 2.0 * poly * q * math.sqrt(q) / (105.0 * beta * beta * beta)


def test_shared_square_root_antiderivatives_equal_the_written_out_ones() -> None:
    """The compiled antiderivatives (one square root for both) against plain Python, bit for
    bit, the radicand's sign both ways; their derivatives are the integrands."""
    rng = np.random.default_rng(5)
    for _ in range(500):
        r = float(rng.uniform(0.05, 1.0))
        m5 = float(rng.uniform(0.0, 400.0))
        beta = float(rng.uniform(-2000.0, 4000.0))
        want = _antiderivatives(r, m5, beta)
        assert _g12(r, m5, beta) == want == (g1(r, m5, beta), g2(r, m5, beta))
    assert _g12(0.5, 1.0, -4.0) == (0.0, 0.0)  # the radicand is negative there
    r, m5, beta, h = 0.6, 30.0, 500.0, 1e-5
    d1 = (g1(r + h, m5, beta) - g1(r - h, m5, beta)) / (2 * h)
    d2 = (g2(r + h, m5, beta) - g2(r - h, m5, beta)) / (2 * h)
    root = math.sqrt(m5 + beta * r)
    assert d1 == pytest.approx(r * root, rel=1e-8)
    assert d2 == pytest.approx(r * r * root, rel=1e-8)
