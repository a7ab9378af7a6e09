"""Feedback linearization with dynamic extension, Eq. (14)-(23).

Outputs y = [x, y, z, psi]; inputs [T_M'', L, M, N]; the main-rotor thrust
T_M and its rate are controller states. Eq. (17): [p^(4); psi''] = A + B u
with A1, A2, B1, B2 of Eq. (18); Eq. (19) inverts B.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M

__all__ = ["error_states", "fl_terms", "solve4", "wrap_angle"]


@jit
def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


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
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    p, q, r = w[0], w[1], w[2]
    # c = I^-1 (w x I w)
    cx = (Izz - Iyy) * q * r / Ixx
    cy = (Ixx - Izz) * r * p / Iyy
    cz = (Iyy - Ixx) * p * q / Izz
    # body vector of A1 (Eq. 18): -T w x (w x e_z) - 2 T' w x e_z + T c x e_z
    bx = -TM * r * p - 2.0 * TMd * q + TM * cy
    by = -TM * r * q + 2.0 * TMd * p - TM * cx
    bz = TM * (p * p + q * q)
    for i in range(3):
        A[i] = (R[i, 0] * bx + R[i, 1] * by + R[i, 2] * bz) / m  # Eq. (18), A1
        B[i, 0] = -R[i, 2] / m  # Eq. (18), B1: -(1/m) R e_z
        B[i, 1] = TM * R[i, 1] / (m * Ixx)  # -(T/m) R S I^-1, S = [[0,1,0],[-1,0,0],0]
        B[i, 2] = -TM * R[i, 0] / (m * Iyy)
        B[i, 3] = 0.0
    sph, cph = math.sin(phi), math.cos(phi)
    sec = 1.0 / math.cos(theta)
    tth = math.tan(theta)
    A[3] = -(sph * sec * cy + cph * sec * cz) + (q * cph - r * sph) * sec * (
        p + 2.0 * q * sph * tth + 2.0 * r * cph * tth
    )  # Eq. (18), A2
    B[3, 0] = 0.0  # Eq. (18), B2
    B[3, 1] = 0.0
    B[3, 2] = sph * sec / Iyy
    B[3, 3] = cph * sec / Izz


@jit
def solve4(B: np.ndarray, rhs: np.ndarray, out: np.ndarray, work: np.ndarray) -> bool:
    """Solve the 4x4 system ``B out = rhs`` (Eq. 19) by Gaussian elimination.

    Partial pivoting on a (4, 5) scratch ``work``; returns False (and leaves
    ``out`` unchanged) when a pivot is below 1e-12 of the largest entry of B.
    """
    scale = 0.0
    for i in range(4):
        for j in range(4):
            work[i, j] = B[i, j]
            scale = max(scale, abs(B[i, j]))
        work[i, 4] = rhs[i]
    if not scale > 0.0:
        return False
    for k in range(4):
        piv = k
        for i in range(k + 1, 4):
            if abs(work[i, k]) > abs(work[piv, k]):
                piv = i
        if not abs(work[piv, k]) > 1e-12 * scale:
            return False
        if piv != k:
            for j in range(5):
                tmp = work[k, j]
                work[k, j] = work[piv, j]
                work[piv, j] = tmp
        for i in range(k + 1, 4):
            f = work[i, k] / work[k, k]
            for j in range(k, 5):
                work[i, j] -= f * work[k, j]
    for i in range(3, -1, -1):
        s = work[i, 4]
        for j in range(i + 1, 4):
            s -= work[i, j] * out[j]
        out[i] = s / work[i, i]
    return True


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
    m = P[P_M]
    p, q, r = x[10], x[11], x[12]
    for i in range(3):
        ex[i] = x[i] - ref[i]  # e1
        ex[3 + i] = x[3 + i] - ref[4 + i]  # e1'
        ex[6 + i] = -TM * R[i, 2] / m - ref[8 + i]  # Eq. (23), e3
        ex[9 + i] = -(TM * (R[i, 0] * q - R[i, 1] * p) + R[i, 2] * TMd) / m - ref[12 + i]  # e4
    ex[8] += P[P_G]
    sph, cph = math.sin(phi), math.cos(phi)
    ey[0] = wrap_angle(psi - ref[3])  # e2
    ey[1] = (q * sph + r * cph) / math.cos(theta) - ref[7]  # Eq. (15): psi'
