"""Disturbance estimate from measured accelerations, Eq. (62) mapped by (23), (28), (34)."""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M
from heliafc.model.plant import design_loads

__all__ = ["estimate_disturbance"]


@jit
def estimate_disturbance(
    P: np.ndarray,
    acc: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    w: np.ndarray,
    TM: float,
    u_applied: np.ndarray,
    work: np.ndarray,
    delta: np.ndarray,
) -> None:
    """Lumped disturbances ``delta`` = [Delta1 (3), Delta2 (3), Delta3] of Eq. (32)-(33).

    ``acc`` = measured [p'' (NED), w'] (6). The model prediction is the design
    model (12), (30) evaluated at the *applied* inputs, so an input deficit under
    saturation is not mistaken for a disturbance (docs/model.md, "Disturbance
    estimate from the applied inputs").

    - Delta1 = p'' - g e_z + (T_M^s / m) R e_z: everything in e1'' besides e3
      (Eq. 62 with F_c = [0, 0, -T_M^s], which also carries delta_F, delta_2).
    - dw = w'_meas - I^-1 (M^s - w x I w): Eq. (62), angular part (incl. delta_3).
    - Delta2 = -(T_M / m) R S dw, Eq. (34) with the sign of the derivation (23)
      (docs/model.md, "Sign of Delta2"); S = [[0, 1, 0], [-1, 0, 0], [0, 0, 0]].
    - Delta3 = [0, sin(phi) sec(theta), cos(phi) sec(theta)] dw, Eq. (34).
    """
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    p, q, r = w[0], w[1], w[2]
    design_loads(P, u_applied, work)
    TMs = work[0]
    for i in range(3):
        delta[i] = acc[i] + TMs * R[i, 2] / m  # Eq. (62), (28)
    delta[2] -= P[P_G]
    dwx = acc[3] - (work[1] - (Izz - Iyy) * q * r) / Ixx  # Eq. (62)
    dwy = acc[4] - (work[2] - (Ixx - Izz) * r * p) / Iyy
    dwz = acc[5] - (work[3] - (Iyy - Ixx) * p * q) / Izz
    for i in range(3):
        delta[3 + i] = -TM * (R[i, 0] * dwy - R[i, 1] * dwx) / m  # Eq. (34), Delta2
    sec = 1.0 / math.cos(theta)
    delta[6] = math.sin(phi) * sec * dwy + math.cos(phi) * sec * dwz  # Eq. (34), Delta3
