"""Simplified inverse aerodynamics, Eq. (31).

:func:`inverse_aero_s` (scalars in, a tuple out, compiled once) serves the compiled
control laws; :func:`inverse_aero` writes the same values into an array. The forward
map, Eq. (30), is :func:`heliafc.model.loads.design_loads4`.
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit, jit_unmanaged
from heliafc.model.layout import (
    S_L1,
    S_L2,
    S_M1,
    S_M2,
    S_M3,
    S_N1,
    S_N2,
    S_QM1,
    S_QM2,
    S_QT1,
    S_QT2,
    S_TM1,
    S_TM2,
    S_TT1,
    S_TT2,
)

__all__ = ["inverse_aero", "inverse_aero_s"]


@jit_unmanaged
def inverse_aero_s(
    P: np.ndarray, TM: float, L: float, M: float, N: float
) -> tuple[float, float, float, float]:
    """Inputs (a1s, b1s, theta_M, theta_T) giving (T_M^s, L^s, M^s, N^s), Eq. (31).

    Eq. (31) is the inverse of the upper-triangular-after-permutation map of
    Eq. (30); it is solved here by back substitution: theta_M from T_M, then
    b1s from L, theta_T from N, a1s from M.

    References
    ----------
    He & Han (2010), Eq. (30)-(31).
    """
    thM = (TM - P[S_TM2]) / P[S_TM1]  # Eq. (31), row 4
    QM = P[S_QM1] * thM + P[S_QM2]  # Eq. (30)
    b1s = (L - P[S_L2] * QM) / P[S_L1]  # Eq. (31), row 1
    TT = (N - P[S_N1] * QM) / P[S_N2]  # Eq. (30): N = S_N1 Q_M + S_N2 T_T
    thT = (TT - P[S_TT2]) / P[S_TT1]  # Eq. (31), row 3
    QT = P[S_QT1] * thT + P[S_QT2]
    a1s = (M - P[S_M2] * TM - P[S_M3] * QT) / P[S_M1]  # Eq. (31), row 2
    return a1s, b1s, thM, thT


@jit
def inverse_aero(P: np.ndarray, TM: float, L: float, M: float, N: float, u: np.ndarray) -> None:
    """Inputs (a1s, b1s, theta_M, theta_T) giving (T_M^s, L^s, M^s, N^s), Eq. (31), into
    ``u`` (:func:`inverse_aero_s`)."""
    u[0], u[1], u[2], u[3] = inverse_aero_s(P, TM, L, M, N)
