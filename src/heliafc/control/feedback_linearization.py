"""Feedback linearization with dynamic extension, Eq. (14)-(23).

Outputs y = [x, y, z, psi]; inputs [T_M'', L, M, N]; the main-rotor thrust
T_M and its rate are controller states. Eq. (17): [p^(4); psi''] = A + B u
with A1, A2, B1, B2 of Eq. (18); Eq. (19) inverts B.

The compiled control laws call the scalar forms (``*_s``: scalars and the few
arrays they read in, a tuple out; compiled once and shared by every controller
that uses them, docs/architecture.md "Compile time"); the array
forms (:func:`error_states`, :func:`fl_terms`, :func:`solve4`) wrap them with
the same arithmetic, for callers with arrays.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit, jit_unmanaged
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M

__all__ = [
    "error_states",
    "error_states_s",
    "fl_terms",
    "fl_terms_s",
    "solve4",
    "solve4_s",
    "wrap_angle",
]

F14 = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float, float, float
]
F15 = tuple[
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
    float,
]
F5 = tuple[float, float, float, float, float]
F4 = tuple[float, float, float, float]
F3 = tuple[float, float, float]


@jit
def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi): (a + pi) mod 2 pi - pi."""
    y = a + math.pi
    if 0.0 <= y < 2.0 * math.pi:  # then y mod 2 pi is y exactly: the common case, no fmod
        return y - math.pi
    return y % (2.0 * math.pi) - math.pi


@jit_unmanaged
def fl_terms_s(
    P: np.ndarray,
    R: np.ndarray,
    sph: float,
    cph: float,
    cth: float,
    tth: float,
    p: float,
    q: float,
    r: float,
    TM: float,
    TMd: float,
) -> F15:
    """Eq. (18) from sin, cos of the roll, cos, tan of the pitch and the body rates:
    (A1 (3), A2, B1 (3 x 3: rows of the T_M'', L, M columns), B2[2], B2[3]).

    The structural zeros of B (the N column of B1, the T_M'' and L columns of B2)
    are not returned. Same arithmetic as :func:`fl_terms`.
    """
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    # c = I^-1 (w x I w)
    cx = (Izz - Iyy) * q * r / Ixx
    cy = (Ixx - Izz) * r * p / Iyy
    cz = (Iyy - Ixx) * p * q / Izz
    # body vector of A1 (Eq. 18): -T w x (w x e_z) - 2 T' w x e_z + T c x e_z
    bx = -TM * r * p - 2.0 * TMd * q + TM * cy
    by = -TM * r * q + 2.0 * TMd * p - TM * cx
    bz = TM * (p * p + q * q)
    sec = 1.0 / cth
    return (
        (R[0, 0] * bx + R[0, 1] * by + R[0, 2] * bz) / m,  # Eq. (18), A1
        (R[1, 0] * bx + R[1, 1] * by + R[1, 2] * bz) / m,
        (R[2, 0] * bx + R[2, 1] * by + R[2, 2] * bz) / m,
        -(sph * sec * cy + cph * sec * cz)
        + (q * cph - r * sph) * sec * (p + 2.0 * q * sph * tth + 2.0 * r * cph * tth),  # A2
        -R[0, 2] / m,  # Eq. (18), B1: -(1/m) R e_z
        TM * R[0, 1] / (m * Ixx),  # -(T/m) R S I^-1, S = [[0,1,0],[-1,0,0],0]
        -TM * R[0, 0] / (m * Iyy),
        -R[1, 2] / m,
        TM * R[1, 1] / (m * Ixx),
        -TM * R[1, 0] / (m * Iyy),
        -R[2, 2] / m,
        TM * R[2, 1] / (m * Ixx),
        -TM * R[2, 0] / (m * Iyy),
        sph * sec / Iyy,  # Eq. (18), B2
        cph * sec / Izz,
    )


@jit
def fl_terms(
    P: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    w: np.ndarray,
    TM: float,
    TMd: float,
    A: np.ndarray,
    B: np.ndarray,
) -> None:
    """Drift ``A`` (4,) = [A1; A2] and input matrix ``B`` (4, 4) = [B1; B2], Eq. (18).

    References
    ----------
    He & Han (2010), Eq. (14), (16)-(18). The sign of the moment term follows
    the derivation (B1 of Eq. 18), not the printed Eq. (14); docs/model.md.
    """
    f = fl_terms_s(
        P,
        R,
        math.sin(phi),
        math.cos(phi),
        math.cos(theta),
        math.tan(theta),
        w[0],
        w[1],
        w[2],
        TM,
        TMd,
    )
    for i in range(4):
        A[i] = f[i]
    for i in range(3):
        for j in range(3):
            B[i, j] = f[4 + 3 * i + j]
        B[i, 3] = 0.0
    B[3, 0] = 0.0
    B[3, 1] = 0.0
    B[3, 2] = f[13]
    B[3, 3] = f[14]


@jit
def _pivot4(a: F5, b: F5, c: F5, d: F5) -> tuple[float, F5, F5, F5, F5]:
    """|pivot| and the rows with the first swapped for the one of the largest |first
    entry| (the first such row on ties)."""
    piv, best = 0, abs(a[0])
    if abs(b[0]) > best:
        piv, best = 1, abs(b[0])
    if abs(c[0]) > best:
        piv, best = 2, abs(c[0])
    if abs(d[0]) > best:
        piv, best = 3, abs(d[0])
    if piv == 1:
        return best, b, a, c, d
    if piv == 2:
        return best, c, b, a, d
    if piv == 3:
        return best, d, b, c, a
    return best, a, b, c, d


@jit
def _pivot3(a: F4, b: F4, c: F4) -> tuple[float, F4, F4, F4]:
    """:func:`_pivot4` on three rows."""
    piv, best = 0, abs(a[0])
    if abs(b[0]) > best:
        piv, best = 1, abs(b[0])
    if abs(c[0]) > best:
        piv, best = 2, abs(c[0])
    if piv == 1:
        return best, b, a, c
    if piv == 2:
        return best, c, b, a
    return best, a, b, c


@jit
def _pivot2(a: F3, b: F3) -> tuple[float, F3, F3]:
    """:func:`_pivot4` on two rows."""
    if abs(b[0]) > abs(a[0]):
        return abs(b[0]), b, a
    return abs(a[0]), a, b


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

    Gaussian elimination with partial pivoting, the arithmetic of :func:`solve4`;
    ok is False (and the solution zeros) when a pivot is below 1e-12 of the
    largest |entry| of B.
    """
    scale = 0.0
    for v in (b00, b01, b02, b03, b10, b11, b12, b13, b20, b21, b22, b23, b30, b31, b32, b33):
        scale = max(scale, abs(v))
    if not scale > 0.0:
        return False, 0.0, 0.0, 0.0, 0.0
    tol = 1e-12 * scale
    piv, u0, a, b, c = _pivot4(
        (b00, b01, b02, b03, r0),
        (b10, b11, b12, b13, r1),
        (b20, b21, b22, b23, r2),
        (b30, b31, b32, b33, r3),
    )
    if not piv > tol:
        return False, 0.0, 0.0, 0.0, 0.0
    piv, u1, a4, b4 = _pivot3(_eliminate5(a, u0), _eliminate5(b, u0), _eliminate5(c, u0))
    if not piv > tol:
        return False, 0.0, 0.0, 0.0, 0.0
    piv, u2, a3 = _pivot2(_eliminate4(a4, u1), _eliminate4(b4, u1))
    if not piv > tol:
        return False, 0.0, 0.0, 0.0, 0.0
    u3 = _eliminate3(a3, u2)
    if not abs(u3[0]) > tol:
        return False, 0.0, 0.0, 0.0, 0.0
    s3 = u3[1] / u3[0]  # back substitution
    s2 = (u2[2] - u2[1] * s3) / u2[0]
    s = u1[3] - u1[1] * s2
    s1 = (s - u1[2] * s3) / u1[0]
    s = u0[4] - u0[1] * s1
    s -= u0[2] * s2
    s0 = (s - u0[3] * s3) / u0[0]
    return True, s0, s1, s2, s3


@jit
def solve4(B: np.ndarray, rhs: np.ndarray, out: np.ndarray, work: np.ndarray) -> bool:
    """Solve the 4x4 system ``B out = rhs`` (Eq. 19) by Gaussian elimination.

    Partial pivoting (:func:`solve4_s`); returns False (and leaves ``out``
    unchanged) when a pivot is below 1e-12 of the largest entry of B. ``work``, a
    (4, 5) array, is not used (kept for the callers that pass a scratch).
    """
    ok, s0, s1, s2, s3 = solve4_s(
        B[0, 0],
        B[0, 1],
        B[0, 2],
        B[0, 3],
        B[1, 0],
        B[1, 1],
        B[1, 2],
        B[1, 3],
        B[2, 0],
        B[2, 1],
        B[2, 2],
        B[2, 3],
        B[3, 0],
        B[3, 1],
        B[3, 2],
        B[3, 3],
        rhs[0],
        rhs[1],
        rhs[2],
        rhs[3],
    )
    if ok:
        out[0] = s0
        out[1] = s1
        out[2] = s2
        out[3] = s3
    return ok


@jit_unmanaged
def error_states_s(
    P: np.ndarray,
    x: np.ndarray,
    R: np.ndarray,
    sph: float,
    cph: float,
    cth: float,
    psi: float,
    TM: float,
    TMd: float,
    ref: np.ndarray,
) -> F14:
    """(e1, e1', e3, e4, e2, e2') of Eq. (32)-(33) from sin, cos of the roll and cos of the
    pitch; the arithmetic of :func:`error_states`."""
    m = P[P_M]
    p, q, r = x[10], x[11], x[12]
    return (
        x[0] - ref[0],  # e1
        x[1] - ref[1],
        x[2] - ref[2],
        x[3] - ref[4],  # e1'
        x[4] - ref[5],
        x[5] - ref[6],
        -TM * R[0, 2] / m - ref[8],  # Eq. (23), e3
        -TM * R[1, 2] / m - ref[9],
        -TM * R[2, 2] / m - ref[10] + P[P_G],
        -(TM * (R[0, 0] * q - R[0, 1] * p) + R[0, 2] * TMd) / m - ref[12],  # e4
        -(TM * (R[1, 0] * q - R[1, 1] * p) + R[1, 2] * TMd) / m - ref[13],
        -(TM * (R[2, 0] * q - R[2, 1] * p) + R[2, 2] * TMd) / m - ref[14],
        wrap_angle(psi - ref[3]),  # e2
        (q * sph + r * cph) / cth - ref[7],  # Eq. (15): psi'
    )


@jit
def error_states(
    P: np.ndarray,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    TM: float,
    TMd: float,
    ref: np.ndarray,
    ex: np.ndarray,
    ey: np.ndarray,
) -> None:
    """Error states of Eq. (32)-(33): ``ex`` = [e1, e1', e3, e4] (12), ``ey`` = [e2, e2'].

    ``ref`` = [p_d (3), psi_d, p_d' (3), psi_d', p_d'' (3), psi_d'', p_d''' (3),
    p_d'''' (3)] (18 values). e3 and e4 follow Eq. (23) with the controller's
    own T_M and T_M'.
    """
    e = error_states_s(P, x, R, math.sin(phi), math.cos(phi), math.cos(theta), psi, TM, TMd, ref)
    for i in range(12):
        ex[i] = e[i]
    ey[0] = e[12]
    ey[1] = e[13]
