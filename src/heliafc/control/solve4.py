"""The 4 x 4 linear solve of Eq. (19): Gaussian elimination with partial pivoting.

:func:`solve4_s` (scalars in, a tuple out) serves the compiled control laws; :func:`solve4`
reads and writes arrays with the same arithmetic. The pivot rows are chosen with selects
and the singular cases are decided at the end, without a branch in the arithmetic: every
entry takes the same operations on every path, so a loop over the runs of a batch can run
the solve in vector registers (docs/architecture.md, "The batched kernel"), and the result
is that of the textbook elimination bit for bit (tests/test_control_scalar_forms.py).

References
----------
He and Han (2010), Eq. (19).
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit

__all__ = ["solve4", "solve4_s"]

F5 = tuple[float, float, float, float, float]
F4 = tuple[float, float, float, float]
F3 = tuple[float, float, float]


@jit
def _pick5(c: bool, x: F5, y: F5) -> F5:
    """``x if c else y``, entry by entry."""
    return (
        x[0] if c else y[0],
        x[1] if c else y[1],
        x[2] if c else y[2],
        x[3] if c else y[3],
        x[4] if c else y[4],
    )


@jit
def _pick4(c: bool, x: F4, y: F4) -> F4:
    """:func:`_pick5` on rows of four."""
    return x[0] if c else y[0], x[1] if c else y[1], x[2] if c else y[2], x[3] if c else y[3]


@jit
def _pick3(c: bool, x: F3, y: F3) -> F3:
    """:func:`_pick5` on rows of three."""
    return x[0] if c else y[0], x[1] if c else y[1], x[2] if c else y[2]


@jit
def _pivot4(a: F5, b: F5, c: F5, d: F5) -> tuple[float, F5, F5, F5, F5]:
    """|pivot| and the rows with the first swapped for the one of the largest |first
    entry| (the first such row on ties)."""
    piv, best = 0, abs(a[0])
    t = abs(b[0]) > best
    piv, best = (1 if t else piv), (abs(b[0]) if t else best)
    t = abs(c[0]) > best
    piv, best = (2 if t else piv), (abs(c[0]) if t else best)
    t = abs(d[0]) > best
    piv, best = (3 if t else piv), (abs(d[0]) if t else best)
    top = _pick5(piv == 1, b, _pick5(piv == 2, c, _pick5(piv == 3, d, a)))
    return best, top, _pick5(piv == 1, a, b), _pick5(piv == 2, a, c), _pick5(piv == 3, a, d)


@jit
def _pivot3(a: F4, b: F4, c: F4) -> tuple[float, F4, F4, F4]:
    """:func:`_pivot4` on three rows."""
    piv, best = 0, abs(a[0])
    t = abs(b[0]) > best
    piv, best = (1 if t else piv), (abs(b[0]) if t else best)
    t = abs(c[0]) > best
    piv, best = (2 if t else piv), (abs(c[0]) if t else best)
    top = _pick4(piv == 1, b, _pick4(piv == 2, c, a))
    return best, top, _pick4(piv == 1, a, b), _pick4(piv == 2, a, c)


@jit
def _pivot2(a: F3, b: F3) -> tuple[float, F3, F3]:
    """:func:`_pivot4` on two rows."""
    t = abs(b[0]) > abs(a[0])
    return (abs(b[0]) if t else abs(a[0])), _pick3(t, b, a), _pick3(t, a, b)


@jit
def _eliminate5(r: F5, k: F5) -> F4:
    """Row ``r`` minus f times the pivot row ``k``, f = r[0] / k[0], without its first
    entry (which is not used again)."""
    f = r[0] / k[0]
    return r[1] - f * k[1], r[2] - f * k[2], r[3] - f * k[3], r[4] - f * k[4]


@jit
def _eliminate4(r: F4, k: F4) -> F3:
    """:func:`_eliminate5` on rows of four."""
    f = r[0] / k[0]
    return r[1] - f * k[1], r[2] - f * k[2], r[3] - f * k[3]


@jit
def _eliminate3(r: F3, k: F3) -> tuple[float, float]:
    """:func:`_eliminate5` on rows of three."""
    f = r[0] / k[0]
    return r[1] - f * k[1], r[2] - f * k[2]


@jit
def _scale(b: tuple[float, ...]) -> float:
    """The largest |entry| of the 16 entries of B, from 0."""
    s = 0.0
    s = max(s, abs(b[0]))
    s = max(s, abs(b[1]))
    s = max(s, abs(b[2]))
    s = max(s, abs(b[3]))
    s = max(s, abs(b[4]))
    s = max(s, abs(b[5]))
    s = max(s, abs(b[6]))
    s = max(s, abs(b[7]))
    s = max(s, abs(b[8]))
    s = max(s, abs(b[9]))
    s = max(s, abs(b[10]))
    s = max(s, abs(b[11]))
    s = max(s, abs(b[12]))
    s = max(s, abs(b[13]))
    s = max(s, abs(b[14]))
    return max(s, abs(b[15]))


@jit
def solve4_s(
    b00: float,
    b01: float,
    b02: float,
    b03: float,
    b10: float,
    b11: float,
    b12: float,
    b13: float,
    b20: float,
    b21: float,
    b22: float,
    b23: float,
    b30: float,
    b31: float,
    b32: float,
    b33: float,
    r0: float,
    r1: float,
    r2: float,
    r3: float,
) -> tuple[bool, float, float, float, float]:
    """(ok, solution) of the 4x4 system B s = r (Eq. 19), B row-major.

    Gaussian elimination with partial pivoting; ok is False (and the solution zeros)
    when B is zero or a pivot is below 1e-12 of the largest |entry| of B.
    """
    scale = _scale((b00, b01, b02, b03, b10, b11, b12, b13, b20, b21, b22, b23, b30, b31, b32, b33))
    tol = 1e-12 * scale
    p0, u0, a, b, c = _pivot4(
        (b00, b01, b02, b03, r0),
        (b10, b11, b12, b13, r1),
        (b20, b21, b22, b23, r2),
        (b30, b31, b32, b33, r3),
    )
    p1, u1, a4, b4 = _pivot3(_eliminate5(a, u0), _eliminate5(b, u0), _eliminate5(c, u0))
    p2, u2, a3 = _pivot2(_eliminate4(a4, u1), _eliminate4(b4, u1))
    u3 = _eliminate3(a3, u2)
    s3 = u3[1] / u3[0]  # back substitution
    s2 = (u2[2] - u2[1] * s3) / u2[0]
    s = u1[3] - u1[1] * s2
    s1 = (s - u1[2] * s3) / u1[0]
    s = u0[4] - u0[1] * s1
    s -= u0[2] * s2
    s0 = (s - u0[3] * s3) / u0[0]
    ok = scale > 0.0 and p0 > tol and p1 > tol and p2 > tol and abs(u3[0]) > tol
    if not ok:
        return False, 0.0, 0.0, 0.0, 0.0
    return True, s0, s1, s2, s3


@jit
def solve4(B: np.ndarray, rhs: np.ndarray, out: np.ndarray, work: np.ndarray) -> bool:
    """Solve the 4x4 system ``B out = rhs`` (Eq. 19) by Gaussian elimination.

    Partial pivoting (:func:`solve4_s`); returns False (and leaves ``out``
    unchanged) when a pivot is below 1e-12 of the largest entry of B. ``work``, a
    (4, 5) array, is not used (kept for the callers that pass a scratch).
    """
    ok, s0, s1, s2, s3 = solve4_s(
        B[0, 0], B[0, 1], B[0, 2], B[0, 3],
        B[1, 0], B[1, 1], B[1, 2], B[1, 3],
        B[2, 0], B[2, 1], B[2, 2], B[2, 3],
        B[3, 0], B[3, 1], B[3, 2], B[3, 3],
        rhs[0], rhs[1], rhs[2], rhs[3],
    )  # fmt: skip
    if ok:
        out[0] = s0
        out[1] = s1
        out[2] = s2
        out[3] = s3
    return ok
