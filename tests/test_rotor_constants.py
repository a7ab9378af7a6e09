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


def test_shared_square_root_antiderivatives_equal_g1_and_g2() -> None:
    """``_g12`` against :func:`g1` and :func:`g2`, bit for bit, the radicand's sign both ways."""
    rng = np.random.default_rng(5)
    for _ in range(500):
        r = float(rng.uniform(0.05, 1.0))
        m5 = float(rng.uniform(0.0, 400.0))
        beta = float(rng.uniform(-2000.0, 4000.0))
        assert _g12(r, m5, beta) == (g1(r, m5, beta), g2(r, m5, beta))
    assert _g12(0.5, 1.0, -4.0) == (0.0, 0.0)  # the radicand is negative there
