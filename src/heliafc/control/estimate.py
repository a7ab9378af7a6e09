"""Disturbance estimate from measured accelerations, Eq. (62) mapped by (23), (28), (34)."""

from __future__ import annotations

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_unmanaged
from heliafc.model.layout import P_G, P_IXX, P_IYY, P_IZZ, P_M
from heliafc.model.loads import design_loads4
from heliafc.model.rigid_body import rot_tuple

__all__ = ["estimate_disturbance", "estimate_disturbance_s"]

F7 = tuple[float, float, float, float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]


@jit_unmanaged
def estimate_disturbance_s(
    P: np.ndarray,
    acc: np.ndarray,
    Rt: F9,
    sph: float,
    cph: float,
    cth: float,
    p: float,
    q: float,
    r: float,
    TM: float,
    u_applied: np.ndarray,
) -> F7:
    """[Delta1 (3), Delta2 (3), Delta3] of :func:`estimate_disturbance` from R row by row
    (``Rt``), sin, cos of the roll, cos of the pitch and the body rates (p, q, r); the same
    arithmetic."""
    m = P[P_M]
    Ixx, Iyy, Izz = P[P_IXX], P[P_IYY], P[P_IZZ]
    TMs, Ls, Ms, Ns = design_loads4(P, u_applied[0], u_applied[1], u_applied[2], u_applied[3])
    dwx = acc[3] - (Ls - (Izz - Iyy) * q * r) / Ixx  # Eq. (62)
    dwy = acc[4] - (Ms - (Ixx - Izz) * r * p) / Iyy
    dwz = acc[5] - (Ns - (Iyy - Ixx) * p * q) / Izz
    sec = 1.0 / cth
    return (
        acc[0] + TMs * Rt[2] / m,  # Eq. (62), (28)
        acc[1] + TMs * Rt[5] / m,
        acc[2] + TMs * Rt[8] / m - P[P_G],
        -TM * (Rt[0] * dwy - Rt[1] * dwx) / m,  # Eq. (34), Delta2
        -TM * (Rt[3] * dwy - Rt[4] * dwx) / m,
        -TM * (Rt[6] * dwy - Rt[7] * dwx) / m,
        sph * sec * dwy + cph * sec * dwz,  # Eq. (34), Delta3
    )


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

    ``work`` (4 floats) is not used (kept for the callers that pass a scratch).
    """
    d = estimate_disturbance_s(
        P,
        acc,
        rot_tuple(R),
        _trig.sin(phi),
        _trig.cos(phi),
        _trig.cos(theta),
        w[0],
        w[1],
        w[2],
        TM,
        u_applied,
    )
    for i in range(7):
        delta[i] = d[i]
