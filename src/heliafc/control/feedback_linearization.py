"""Feedback linearization with dynamic extension, Eq. (14)-(23).

Outputs y = [x, y, z, psi]; inputs [T_M'', L, M, N]; the main-rotor thrust
T_M and its rate are controller states. Eq. (17): [p^(4); psi''] = A + B u
with A1, A2, B1, B2 of Eq. (18); Eq. (19) inverts B.

The compiled control laws call the scalar forms (``*_s``: scalars and the few
arrays they read in, a tuple out; compiled once and shared by every controller
that uses them, docs/architecture.md "Compile time"); the array
forms (:func:`error_states`, :func:`fl_terms`) wrap them with
the same arithmetic, for callers with arrays. The linear solve of Eq. (19) is
:mod:`heliafc.control.solve4`.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_unmanaged
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M
from heliafc.model.rigid_body import rot_tuple

__all__ = [
    "error_states",
    "error_states_s",
    "fl_terms",
    "fl_terms_s",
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
F9 = tuple[float, float, float, float, float, float, float, float, float]


_TWO_PI = 2.0 * math.pi


@jit
def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi): (a + pi) mod 2 pi - pi, Python's float modulo (the
    remainder of fmod, moved by one 2 pi onto the divisor's sign), without the fmod call
    within one turn either side of [0, 2 pi)."""
    y = a + math.pi
    if 0.0 <= y < _TWO_PI:  # then y mod 2 pi is y exactly: the common case
        return y - math.pi
    if _TWO_PI <= y < 2.0 * _TWO_PI:  # fmod(y, 2 pi) = y - 2 pi, exact (Sterbenz)
        return (y - _TWO_PI) - math.pi
    if -_TWO_PI <= y < 0.0:  # fmod(y, 2 pi) = y, then + 2 pi rounded, as the modulo does
        return (y + _TWO_PI) - math.pi
    return y % _TWO_PI - math.pi


@jit_unmanaged
def fl_terms_s(
    P: np.ndarray,
    Rt: F9,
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
    """Eq. (18) from R row by row (``Rt``), sin, cos of the roll, cos, tan of the pitch and
    the body rates: (A1 (3), A2, B1 (3 x 3: rows of the T_M'', L, M columns), B2[2], B2[3]).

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
        (Rt[0] * bx + Rt[1] * by + Rt[2] * bz) / m,  # Eq. (18), A1
        (Rt[3] * bx + Rt[4] * by + Rt[5] * bz) / m,
        (Rt[6] * bx + Rt[7] * by + Rt[8] * bz) / m,
        -(sph * sec * cy + cph * sec * cz)
        + (q * cph - r * sph) * sec * (p + 2.0 * q * sph * tth + 2.0 * r * cph * tth),  # A2
        -Rt[2] / m,  # Eq. (18), B1: -(1/m) R e_z
        TM * Rt[1] / (m * Ixx),  # -(T/m) R S I^-1, S = [[0,1,0],[-1,0,0],0]
        -TM * Rt[0] / (m * Iyy),
        -Rt[5] / m,
        TM * Rt[4] / (m * Ixx),
        -TM * Rt[3] / (m * Iyy),
        -Rt[8] / m,
        TM * Rt[7] / (m * Ixx),
        -TM * Rt[6] / (m * Iyy),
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
        rot_tuple(R),
        _trig.sin(phi),
        _trig.cos(phi),
        _trig.cos(theta),
        _trig.tan(theta),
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


@jit_unmanaged
def error_states_s(
    P: np.ndarray,
    x: np.ndarray,
    Rt: F9,
    sph: float,
    cph: float,
    cth: float,
    psi: float,
    TM: float,
    TMd: float,
    ref: np.ndarray,
) -> F14:
    """(e1, e1', e3, e4, e2, e2') of Eq. (32)-(33) from R row by row (``Rt``), sin, cos of
    the roll and cos of the pitch; the arithmetic of :func:`error_states`."""
    m = P[P_M]
    p, q, r = x[10], x[11], x[12]
    return (
        x[0] - ref[0],  # e1
        x[1] - ref[1],
        x[2] - ref[2],
        x[3] - ref[4],  # e1'
        x[4] - ref[5],
        x[5] - ref[6],
        -TM * Rt[2] / m - ref[8],  # Eq. (23), e3
        -TM * Rt[5] / m - ref[9],
        -TM * Rt[8] / m - ref[10] + P[P_G],
        -(TM * (Rt[0] * q - Rt[1] * p) + Rt[2] * TMd) / m - ref[12],  # e4
        -(TM * (Rt[3] * q - Rt[4] * p) + Rt[5] * TMd) / m - ref[13],
        -(TM * (Rt[6] * q - Rt[7] * p) + Rt[8] * TMd) / m - ref[14],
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
    e = error_states_s(
        P, x, rot_tuple(R), _trig.sin(phi), _trig.cos(phi), _trig.cos(theta), psi, TM, TMd, ref
    )
    for i in range(12):
        ex[i] = e[i]
    ey[0] = e[12]
    ey[1] = e[13]
