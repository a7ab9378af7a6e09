"""Flat layouts shared by the compiled kernel: parameter vector and plant state.

The simulation core works on float64 vectors with the named indices below; the
user-facing objects (:class:`heliafc.params.Helicopter`, :class:`heliafc.sim.Result`)
are built over them.
"""

from __future__ import annotations

import numpy as np

from heliafc.model.rotor import N_BEMT_CONSTANTS, bemt_constants
from heliafc.params import INPUT_NAMES, Helicopter

# --- plant state -----------------------------------------------------------
# position (NED, m), inertial velocity (m/s), quaternion body->NED, body rates (rad/s)
X_POS, X_VEL, X_QUAT, X_OMEGA = 0, 3, 6, 10
N_STATE = 13
STATE_NAMES = (
    "x", "y", "z", "vx", "vy", "vz", "q0", "q1", "q2", "q3", "p", "q", "r",
)  # fmt: skip

# --- parameter vector ------------------------------------------------------
P_G, P_M, P_IXX, P_IYY, P_IZZ, P_HM, P_YM, P_LM, P_HT, P_LT = range(10)
# rotor blocks: rho, Omega, a, b, c, R1, R0, cd; the main rotor's has K_flap after them
P_MAIN, P_TAIL = 10, 19
R_RHO, R_OMEGA, R_A, R_B, R_C, R_R1, R_R0, R_CD, R_KFLAP = range(9)
P_S = 27  # 15 constants of Eq. (30) in the order of SimplifiedAero
(
    S_L1, S_L2, S_M1, S_M2, S_M3, S_N1, S_N2,
    S_TM1, S_TM2, S_TT1, S_TT2, S_QM1, S_QM2, S_QT1, S_QT2,
) = range(P_S, P_S + 15)  # fmt: skip
P_LIM_LO, P_LIM_HI = 42, 46  # four lower limits, then four upper limits
P_FUS = 50  # flat-plate drag areas along body x, y, z (m^2), docs/model.md "Fuselage drag"
# derived: the bemt constants of the main, then the tail rotor (heliafc.model.rotor.BC_*),
# computed once per run from the blocks above
P_BEMT_MAIN, P_BEMT_TAIL = 53, 63
N_PARAM = 73

_ROTOR_FIELDS = ("rho", "Omega", "a", "b", "c", "R1", "R0", "cd")
_S_FIELDS = (
    "S_L1", "S_L2", "S_M1", "S_M2", "S_M3", "S_N1", "S_N2",
    "S_TM1", "S_TM2", "S_TT1", "S_TT2", "S_QM1", "S_QM2", "S_QT1", "S_QT2",
)  # fmt: skip


def pack_params(h: Helicopter) -> np.ndarray:
    """Flat float64 parameter vector of length :data:`N_PARAM` for the kernel."""
    p = np.zeros(N_PARAM)
    b = h.body
    p[P_G] = h.g
    p[P_M : P_LT + 1] = [b.m, b.Ixx, b.Iyy, b.Izz, b.h_M, b.y_M, b.l_M, b.h_T, b.l_T]
    for base, rotor in ((P_MAIN, h.main_rotor), (P_TAIL, h.tail_rotor)):
        p[base : base + 8] = [getattr(rotor, f) for f in _ROTOR_FIELDS]
    p[P_MAIN + R_KFLAP] = h.main_rotor.K_flap
    p[P_S : P_S + 15] = [getattr(h.simplified_aero, f) for f in _S_FIELDS]
    p[P_LIM_LO : P_LIM_LO + 4] = h.limits.lower
    p[P_LIM_HI : P_LIM_HI + 4] = h.limits.upper
    f = h.fuselage
    p[P_FUS : P_FUS + 3] = [f.drag_area_x, f.drag_area_y, f.drag_area_z]
    for base, derived in ((P_MAIN, P_BEMT_MAIN), (P_TAIL, P_BEMT_TAIL)):
        # compiled like the kernel's own arithmetic (float ** int as numba evaluates it)
        p[derived : derived + N_BEMT_CONSTANTS] = bemt_constants(*p[base : base + 8])
    return p


__all__ = ["INPUT_NAMES", "N_PARAM", "N_STATE", "STATE_NAMES", "pack_params"]
