"""Hover trim of every model, and the signs of the control derivatives
(docs/model.md, "Lateral flapping sign" and "Hover trim")."""

from __future__ import annotations

import numpy as np
import pytest

from heliafc.model.layout import pack_params
from heliafc.model.plant import design_loads, rotor_loads, truth_wrench
from heliafc.model.trim import hover_trim, rotor_code
from heliafc.params import load_helicopter

H = load_helicopter("paper")
P = pack_params(H)
MG = H.body.m * H.g


@pytest.mark.parametrize("rotor", ["bemt", "printed", "linear"])
def test_hover_trim_exists_with_tiny_residuals(rotor: str) -> None:
    tr = hover_trim(H, "full", rotor)
    assert tr.force_residual < 1e-9 and tr.moment_residual < 1e-9
    assert abs(tr.phi) < 0.2 and abs(tr.theta) < 0.2
    assert tr.T_M == pytest.approx(MG, rel=0.01)


def test_design_and_bemt_hover_collectives() -> None:
    d = hover_trim(H, "design")
    assert d.force_residual < 1e-9 and d.moment_residual < 1e-9
    assert d.inputs[2] == pytest.approx(0.030, abs=0.001)  # (m g - S_TM2) / S_TM1, Eq. (31)
    # negative tail collective (docs/model.md, "Negative collective")
    assert d.inputs[3] == pytest.approx(-0.054, abs=0.002)
    b = hover_trim(H, "full", "bemt")
    # the consistent rotor needs about 0.1 rad (docs/model.md, "Rotor thrust, Eq. (7)")
    assert b.inputs[2] == pytest.approx(0.100, abs=0.003)


def _truth_loads(rotor: str, u: np.ndarray) -> np.ndarray:
    """(T_M, L, M, N) of the truth model at rest, Eq. (3), (6)."""
    TM, QM, TT, QT = rotor_loads(P, rotor_code(rotor), u, np.zeros(3), np.zeros(3))
    w = np.zeros(6)
    truth_wrench(P, u, TM, QM, TT, QT, w)
    return np.array([TM, w[3], w[4], w[5]])


def _design_loads(u: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    design_loads(P, u, out)
    return out


def _jacobian(f, u0: np.ndarray, h: float = 1e-6) -> np.ndarray:
    J = np.zeros((4, 4))
    for j in range(4):
        du = np.zeros(4)
        du[j] = h
        J[:, j] = (f(u0 + du) - f(u0 - du)) / (2 * h)
    return J


@pytest.mark.parametrize("rotor", ["bemt", "printed", "linear"])
def test_control_derivatives_have_the_design_models_signs(rotor: str) -> None:
    u_truth = np.array(hover_trim(H, "full", rotor).inputs)
    u_design = np.array(hover_trim(H, "design").inputs)
    Jt = _jacobian(lambda u: _truth_loads(rotor, u), u_truth)
    Jd = _jacobian(_design_loads, u_design)
    # rows (T_M, L, M, N), columns (a1s, b1s, theta_M, theta_T)
    principal = [(0, 2), (1, 1), (2, 0), (3, 3), (3, 2)]
    for i, j in principal:
        assert np.sign(Jt[i, j]) == np.sign(Jd[i, j]) != 0, (i, j, Jt[i, j], Jd[i, j])
    # every other entry: same sign wherever both are clearly non-zero
    for i in range(4):
        for j in range(4):
            if abs(Jt[i, j]) > 0.05 * abs(Jt[i]).max() and abs(Jd[i, j]) > 0.05 * abs(Jd[i]).max():
                assert np.sign(Jt[i, j]) == np.sign(Jd[i, j]), (rotor, i, j, Jt, Jd)


def test_a_failed_trim_says_so() -> None:
    """A rotor turning at 3 rad/s cannot hold 9.5 kg: the solver's 'trim' needs a collective
    of about 100 rad, which hover_trim refuses instead of returning."""
    from heliafc.model.trim import TrimError

    with pytest.raises(TrimError, match="no hover trim of the bemt rotor model"):
        hover_trim(load_helicopter("paper").replace(main_Omega=3.0), "full", "bemt")
