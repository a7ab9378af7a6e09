"""The arithmetic of the AFC prefilters (59), (63): z' = Az z + Bz Delta, v~ = Cz z, and
their exact zero-order-hold update z+ = Phi z + Gamma Delta, on matrices stored row-major in
the controller's parameter vector ``cp`` (layout: :mod:`heliafc.control.controllers.hinf`).

Every sum runs term by term in its index order, so the results do not depend on how the
rows are grouped.

References
----------
He and Han (2010), Eq. (59), (63); docs/control.md.
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit, jit_inline

__all__ = ["affine_rows", "afc_offsets", "dot", "dot3", "plus_inputs"]

F7 = tuple[float, float, float, float, float, float, float]


@jit
def afc_offsets(
    o: int, nzp: int, nzy: int
) -> tuple[int, int, int, int, int, int, int, int, int, int]:
    """Offsets of Az, Bz, Cz, Phi, Gamma (position), then the same (yaw), in ``cp``, the
    prefilter's parameters starting at ``o``."""
    a_p = o
    b_p = a_p + nzp * nzp
    c_p = b_p + nzp * 6
    f_p = c_p + 3 * nzp
    g_p = f_p + nzp * nzp
    a_y = g_p + nzp * 6
    b_y = a_y + nzy * nzy
    c_y = b_y + nzy
    f_y = c_y + nzy
    g_y = f_y + nzy * nzy
    return a_p, b_p, c_p, f_p, g_p, a_y, b_y, c_y, f_y, g_y


@jit_inline
def dot(cp: np.ndarray, o: int, n: int, z: np.ndarray, oz: int) -> float:
    """sum_j cp[o + j] z[oz + j], j < n, from 0."""
    s = 0.0
    for j in range(n):
        s += cp[o + j] * z[oz + j]
    return s


@jit_inline
def dot3(cp: np.ndarray, o: int, n: int, z: np.ndarray, oz: int) -> tuple[float, float, float]:
    """:func:`dot` of the three rows of a (3 x n) matrix from ``o``, the three sums
    interleaved (each in its own order)."""
    s0 = s1 = s2 = 0.0
    for j in range(n):
        zj = z[oz + j]
        s0 += cp[o + j] * zj
        s1 += cp[o + n + j] * zj
        s2 += cp[o + 2 * n + j] * zj
    return s0, s1, s2


@jit_inline
def plus_inputs(cp: np.ndarray | tuple[float, ...], ob: int, s: float, d: F7) -> float:
    """s + B_i d, B_i the row (6) of B from ``ob`` in ``cp`` (an array, or a tuple in the
    loops over the runs of a batch), d = Delta1, Delta2 (the first six of ``d``), term by
    term in order."""
    s += cp[ob] * d[0]
    s += cp[ob + 1] * d[1]
    s += cp[ob + 2] * d[2]
    s += cp[ob + 3] * d[3]
    s += cp[ob + 4] * d[4]
    s += cp[ob + 5] * d[5]
    return s


@jit_inline
def affine_rows(
    cp: np.ndarray,
    oa: int,
    ob: int,
    n: int,
    z: np.ndarray,
    oz: int,
    d: F7,
    out: np.ndarray,
    oo: int,
) -> None:
    """out[oo : oo + n] = A z + B d, A (n x n) from ``oa``, B (n x 6) from ``ob`` in ``cp``,
    z = z[oz : oz + n]. Four rows at a time: their sums interleaved, each in its own order."""
    i = 0
    while i + 4 <= n:
        o = oa + i * n
        s0 = s1 = s2 = s3 = 0.0
        for j in range(n):
            zj = z[oz + j]
            s0 += cp[o + j] * zj
            s1 += cp[o + n + j] * zj
            s2 += cp[o + 2 * n + j] * zj
            s3 += cp[o + 3 * n + j] * zj
        out[oo + i] = plus_inputs(cp, ob + 6 * i, s0, d)
        out[oo + i + 1] = plus_inputs(cp, ob + 6 * i + 6, s1, d)
        out[oo + i + 2] = plus_inputs(cp, ob + 6 * i + 12, s2, d)
        out[oo + i + 3] = plus_inputs(cp, ob + 6 * i + 18, s3, d)
        i += 4
    while i < n:
        out[oo + i] = plus_inputs(cp, ob + 6 * i, dot(cp, oa + i * n, n, z, oz), d)
        i += 1
