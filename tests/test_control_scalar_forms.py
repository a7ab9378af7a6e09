"""The scalar forms of the compiled control laws against independent references.

The per-sample control laws run on scalar helpers (tuples in and out) whose
arithmetic must be that of the textbook array algorithms they replace: the 4x4
Gaussian elimination of Eq. (19) and the prefilter update of Eq. (63) are checked
here bit for bit against plain-Python reference implementations written in this
file, and against numpy to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

from heliafc.control.controllers.afc_prefilter import affine_rows, dot3
from heliafc.control.solve4 import solve4, solve4_s
from heliafc.model.inverse_aero import inverse_aero_s
from heliafc.model.layout import pack_params
from heliafc.model.loads import design_loads4
from heliafc.params import load_helicopter


def _textbook_solve(B: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """Gaussian elimination with partial pivoting on the augmented matrix (the first
    row of the largest |pivot| on ties), back substitution; None below 1e-12 scale."""
    w = np.zeros((4, 5))
    w[:, :4] = B
    w[:, 4] = rhs
    scale = 0.0
    for i in range(4):
        for j in range(4):
            scale = max(scale, abs(float(B[i, j])))
    if not scale > 0.0:
        return None
    for k in range(4):
        piv = k
        for i in range(k + 1, 4):
            if abs(w[i, k]) > abs(w[piv, k]):
                piv = i
        if not abs(w[piv, k]) > 1e-12 * scale:
            return None
        w[[k, piv]] = w[[piv, k]]
        for i in range(k + 1, 4):
            f = w[i, k] / w[k, k]
            for j in range(k, 5):
                w[i, j] -= f * w[k, j]
    out = np.zeros(4)
    for i in range(3, -1, -1):
        s = w[i, 4]
        for j in range(i + 1, 4):
            s -= w[i, j] * out[j]
        out[i] = s / w[i, i]
    return out


def _systems() -> list[tuple[np.ndarray, np.ndarray]]:
    """Random systems, each row order of a diagonally dominant one (every pivot path),
    and systems with the structural zeros of B in Eq. (18)."""
    rng = np.random.default_rng(7)
    out = []
    for _ in range(40):
        out.append((rng.normal(size=(4, 4)), rng.normal(size=4)))
    D = np.diag([4.0, -3.0, 5.0, 2.0]) + 0.3 * rng.normal(size=(4, 4))
    for perm in (
        (0, 1, 2, 3),
        (1, 0, 2, 3),
        (2, 1, 0, 3),
        (3, 1, 2, 0),
        (0, 2, 1, 3),
        (0, 3, 2, 1),
        (0, 1, 3, 2),
        (3, 2, 1, 0),
    ):
        out.append((D[list(perm)], rng.normal(size=4)))
    for _ in range(10):
        B = rng.normal(size=(4, 4))
        B[0:3, 3] = 0.0
        B[3, 0:2] = 0.0
        out.append((B, rng.normal(size=4)))
    return out


@pytest.mark.parametrize("k", range(58))
def test_solve4_s_is_the_textbook_elimination_bit_for_bit(k: int) -> None:
    B, rhs = _systems()[k]
    ref = _textbook_solve(B, rhs)
    assert ref is not None
    ok, *sol = solve4_s(*B.ravel(), *rhs)
    assert ok
    np.testing.assert_array_equal(np.array(sol), ref)
    np.testing.assert_allclose(sol, np.linalg.solve(B, rhs), rtol=1e-9, atol=1e-12)
    out = np.zeros(4)
    assert solve4(B, rhs, out, np.zeros((4, 5)))
    np.testing.assert_array_equal(out, ref)


def test_solve4_s_refuses_singular_systems() -> None:
    assert not solve4_s(*np.zeros(16), 1.0, 2.0, 3.0, 4.0)[0]
    B = np.arange(16.0).reshape(4, 4)  # rank 2
    assert _textbook_solve(B, np.ones(4)) is None
    assert not solve4_s(*B.ravel(), 1.0, 1.0, 1.0, 1.0)[0]
    out = np.full(4, 7.0)
    assert not solve4(B, np.ones(4), out, np.zeros((4, 5)))
    np.testing.assert_array_equal(out, 7.0)  # left unchanged


@pytest.mark.parametrize("n", [12, 9, 5, 3, 1])
def test_prefilter_update_is_the_row_by_row_sum_bit_for_bit(n: int) -> None:
    """A z + B d four rows at a time equals the plain sum, row by row in order."""
    rng = np.random.default_rng(n)
    A, Bm = rng.normal(size=(n, n)), rng.normal(size=(n, 6))
    C = rng.normal(size=(3, n))
    cp = np.concatenate([np.zeros(3), A.ravel(), Bm.ravel(), C.ravel()])
    oa, ob, oc = 3, 3 + n * n, 3 + n * n + 6 * n
    z = np.concatenate([np.zeros(2), rng.normal(size=n)])
    d = tuple(float(v) for v in rng.normal(size=7))
    out = np.zeros(20)
    affine_rows(cp, oa, ob, n, z, 2, d, out, 4)
    ref = np.zeros(n)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += A[i, j] * z[2 + j]
        for j in range(6):
            s += Bm[i, j] * d[j]
        ref[i] = s
    np.testing.assert_array_equal(out[4 : 4 + n], ref)
    np.testing.assert_allclose(ref, A @ z[2:] + Bm @ np.array(d[:6]), rtol=1e-12, atol=1e-12)
    vt = dot3(cp, oc, n, z, 2)
    for i in range(3):
        s = 0.0
        for j in range(n):
            s += C[i, j] * z[2 + j]
        assert vt[i] == s


def test_inverse_aero_s_inverts_design_loads4() -> None:
    """Eq. (31) undoes Eq. (30) (two separate maps)."""
    P = pack_params(load_helicopter("paper"))
    rng = np.random.default_rng(3)
    for _ in range(20):
        u = rng.uniform(-0.2, 0.2, size=4)
        back = inverse_aero_s(P, *design_loads4(P, *u))
        np.testing.assert_allclose(back, u, rtol=1e-9, atol=1e-12)
