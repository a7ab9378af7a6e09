"""The AFC prefilter sample (59), (63) across the runs of a batch, in vector registers.

For the prefilters ``afc_hinf`` builds (n_p = 12 position states: three third-order and
three first-order binomial filters, Eq. (68); n_y = 1 yaw state), :func:`lanes_prefilter`
computes v~ = Cz z and the exact zero-order-hold update z+ = Phi z + Gamma Delta of every run
with the sums of :mod:`heliafc.control.controllers.afc_prefilter` (``dot3``, ``dot``,
``affine_rows``) written out term by term for these sizes: the same terms in the same order
from 0.0, so each run's numbers are the per-run update's bit for bit, and the loop over the
runs has no inner loop left, which LLVM needs to vectorize it. The matrices are read as tuples
(:func:`load_prefilter`); prefilters of other sizes take the
per-run update (:func:`heliafc.sim.batch_control.control_sample`).
"""

from __future__ import annotations

import numpy as np

from heliafc._jit import jit_inline, jit_unmanaged
from heliafc.control.controllers.afc_prefilter import afc_offsets, plus_inputs
from heliafc.control.controllers.hinf import C_AFC, C_NZP, C_NZY
from heliafc.sim.batch_lanes import B_D, B_VT, B_Z, LANES
from heliafc.sim.lane_tuples import to_tuple

__all__ = [
    "NO_PREFILTER",
    "N_POS",
    "NZP",
    "NZY",
    "lane_estimate",
    "lanes_prefilter",
    "load_prefilter",
]

#: The prefilter sizes the vectorized update is written for.
NZP, NZY = 12, 1
# offsets of Cz, Phi, Gamma in the position tuple (they follow each other in ``cp``)
K_CZ = 0
K_F = K_CZ + 3 * NZP
K_G = K_F + NZP * NZP
#: The length of the position tuple [Cz, Phi, Gamma].
N_POS = K_G + 6 * NZP

#: :func:`load_prefilter`'s answer for prefilters of other sizes (and for ``hinf``).
NO_PREFILTER = (False, (0.0,) * N_POS, (0.0,) * 3)

F7 = tuple[float, float, float, float, float, float, float]
F12 = tuple[float, float, float, float, float, float, float, float, float, float, float, float]


@jit_inline
def load_prefilter(cp: np.ndarray) -> tuple[bool, tuple[float, ...], tuple[float, ...]]:
    """(sizes are (:data:`NZP`, :data:`NZY`), position [Cz, Phi, Gamma], yaw [Cz, Phi,
    Gamma]) of ``afc_hinf``'s parameters ``cp``, the matrices row-major as tuples (read by
    constant index in the loop over the runs); :data:`NO_PREFILTER` when the sizes
    differ."""
    if int(cp[C_NZP]) != NZP or int(cp[C_NZY]) != NZY:
        return NO_PREFILTER
    _, _, c_p, _, _, _, _, c_y, _, _ = afc_offsets(C_AFC, NZP, NZY)
    return True, to_tuple(cp[c_p:], N_POS), to_tuple(cp[c_y:], 3)


@jit_inline
def _dot12(k: tuple[float, ...], o: int, z: F12) -> float:
    """sum_j k[o + j] z[j], j < 12, from 0 in order (``dot`` of 12 terms)."""
    s = 0.0
    s += k[o] * z[0]
    s += k[o + 1] * z[1]
    s += k[o + 2] * z[2]
    s += k[o + 3] * z[3]
    s += k[o + 4] * z[4]
    s += k[o + 5] * z[5]
    s += k[o + 6] * z[6]
    s += k[o + 7] * z[7]
    s += k[o + 8] * z[8]
    s += k[o + 9] * z[9]
    s += k[o + 10] * z[10]
    s += k[o + 11] * z[11]
    return s


@jit_inline
def lane_estimate(S: np.ndarray, b: int) -> F7:
    """The disturbance estimate of run ``b`` (rows ``B_D``)."""
    o, L = B_D * LANES + b, LANES
    return S[o], S[o + L], S[o + 2 * L], S[o + 3 * L], S[o + 4 * L], S[o + 5 * L], S[o + 6 * L]


@jit_inline
def _z(S: np.ndarray, b: int) -> F12:
    """The position prefilter states of run ``b``."""
    o, L = B_Z * LANES + b, LANES
    return (
        S[o], S[o + L], S[o + 2 * L], S[o + 3 * L], S[o + 4 * L], S[o + 5 * L],
        S[o + 6 * L], S[o + 7 * L], S[o + 8 * L], S[o + 9 * L], S[o + 10 * L], S[o + 11 * L],
    )  # fmt: skip


@jit_unmanaged
def lanes_prefilter(S: np.ndarray, kp: tuple[float, ...], ky: tuple[float, ...]) -> None:
    """v~ = Cz z into the rows ``B_VT`` and the exact ZOH update of z (rows ``B_Z``) by the
    disturbance estimate (rows ``B_D``) of every run: one loop over the runs, vectorized.
    ``kp``, ``ky``: :func:`load_prefilter`'s matrices."""
    for b in range(LANES):
        z, zy = _z(S, b), S[(B_Z + NZP) * LANES + b]
        d = lane_estimate(S, b)
        S[B_VT * LANES + b] = _dot12(kp, K_CZ, z)  # v~1 = Cz z
        S[(B_VT + 1) * LANES + b] = _dot12(kp, K_CZ + NZP, z)
        S[(B_VT + 2) * LANES + b] = _dot12(kp, K_CZ + 2 * NZP, z)
        S[(B_VT + 3) * LANES + b] = 0.0 + ky[0] * zy  # v~2
        # z+ = Phi z + Gamma Delta, row by row (z is read above)
        S[(B_Z + 0) * LANES + b] = plus_inputs(kp, K_G + 0, _dot12(kp, K_F + 0, z), d)
        S[(B_Z + 1) * LANES + b] = plus_inputs(kp, K_G + 6, _dot12(kp, K_F + 12, z), d)
        S[(B_Z + 2) * LANES + b] = plus_inputs(kp, K_G + 12, _dot12(kp, K_F + 24, z), d)
        S[(B_Z + 3) * LANES + b] = plus_inputs(kp, K_G + 18, _dot12(kp, K_F + 36, z), d)
        S[(B_Z + 4) * LANES + b] = plus_inputs(kp, K_G + 24, _dot12(kp, K_F + 48, z), d)
        S[(B_Z + 5) * LANES + b] = plus_inputs(kp, K_G + 30, _dot12(kp, K_F + 60, z), d)
        S[(B_Z + 6) * LANES + b] = plus_inputs(kp, K_G + 36, _dot12(kp, K_F + 72, z), d)
        S[(B_Z + 7) * LANES + b] = plus_inputs(kp, K_G + 42, _dot12(kp, K_F + 84, z), d)
        S[(B_Z + 8) * LANES + b] = plus_inputs(kp, K_G + 48, _dot12(kp, K_F + 96, z), d)
        S[(B_Z + 9) * LANES + b] = plus_inputs(kp, K_G + 54, _dot12(kp, K_F + 108, z), d)
        S[(B_Z + 10) * LANES + b] = plus_inputs(kp, K_G + 60, _dot12(kp, K_F + 120, z), d)
        S[(B_Z + 11) * LANES + b] = plus_inputs(kp, K_G + 66, _dot12(kp, K_F + 132, z), d)
        S[(B_Z + NZP) * LANES + b] = (0.0 + ky[1] * zy) + ky[2] * d[6]
