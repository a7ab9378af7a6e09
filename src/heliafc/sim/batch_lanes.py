"""The plant's right-hand side across the runs of a batch, in vector registers.

The state of every run of a batch lives in one flat buffer, struct of arrays: row ``r`` of
run ``b`` at ``S[r * LANES + b]``, the width fixed at compile time, so that the loop over the
runs sees constant offsets and LLVM vectorizes it (docs/architecture.md, "The batched
kernel"). The loop calls the same scalar physics as the per-run kernel
(:func:`heliafc.model.plant.plant_core`, :func:`~heliafc.model.plant.plant_core_lanes`), so
each run's numbers are the per-run kernel's. The bemt rotor is :func:`~heliafc.model.rotor.bemt_lanes` here: NaN for a run whose moments need their series (a
collective within a few milliradians of zero); the kernel recomputes such a run's
stage with the scalar rotor (:func:`heliafc.sim.batch_kernel.run_batch_kernel`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.model.layout import N_PARAM, N_STATE
from heliafc.model.loads import DESIGN, FULL, ROTOR_BEMT, ROTOR_LINEAR
from heliafc.model.plant import plant_core, plant_core_lanes

__all__ = [
    "LANES",
    "N_ROWS",
    "lanes_design",
    "lanes_full_bemt",
    "lanes_full_linear",
    "redo_series_lanes",
]

#: Runs per batch (the width of the buffer's rows, fixed at compile time).
LANES = 8
# rows of the buffer: parameters, state, stage state, the four stage derivatives, the inputs
# and flapping sines / cosines of the right-hand side, its accelerations and q', its R
B_P = 0
B_X = B_P + N_PARAM
B_XS = B_X + N_STATE
B_K = B_XS + N_STATE
B_U = B_K + 4 * N_STATE
B_TRIG = B_U + 4
B_OUT = B_TRIG + 4
B_R = B_OUT + 10
# the controller's rows at a sample (heliafc.sim.batch_control): measured accelerations,
# sin / cos of the roll, cos / tan of the pitch, the heading, T_M and T_M', the AFC inputs,
# the disturbance estimate, the commanded inputs, T_M'' and whether Eq. (19) was solved
B_ACC = B_R + 9
B_CT = B_ACC + 6
B_PSI = B_CT + 4
B_TM = B_PSI + 1
B_VT = B_TM + 2
B_D = B_VT + 4
B_UC = B_D + 7
B_TDD = B_UC + 4
B_OK = B_TDD + 1
# the AFC prefilter states (heliafc.sim.batch_prefilter)
B_Z = B_OK + 1
# the ZYX Euler angles of the state (heliafc.sim.batch_kernel)
B_EUL = B_Z + 13
N_ROWS = B_EUL + 3


@jit_inline
def _lane_params(S: np.ndarray, b: int) -> tuple[float, ...]:
    """The parameter vector of run ``b`` as a tuple (the physics reads it by constant index)."""
    return (
        S[(B_P + 0) * LANES + b],
        S[(B_P + 1) * LANES + b],
        S[(B_P + 2) * LANES + b],
        S[(B_P + 3) * LANES + b],
        S[(B_P + 4) * LANES + b],
        S[(B_P + 5) * LANES + b],
        S[(B_P + 6) * LANES + b],
        S[(B_P + 7) * LANES + b],
        S[(B_P + 8) * LANES + b],
        S[(B_P + 9) * LANES + b],
        S[(B_P + 10) * LANES + b],
        S[(B_P + 11) * LANES + b],
        S[(B_P + 12) * LANES + b],
        S[(B_P + 13) * LANES + b],
        S[(B_P + 14) * LANES + b],
        S[(B_P + 15) * LANES + b],
        S[(B_P + 16) * LANES + b],
        S[(B_P + 17) * LANES + b],
        S[(B_P + 18) * LANES + b],
        S[(B_P + 19) * LANES + b],
        S[(B_P + 20) * LANES + b],
        S[(B_P + 21) * LANES + b],
        S[(B_P + 22) * LANES + b],
        S[(B_P + 23) * LANES + b],
        S[(B_P + 24) * LANES + b],
        S[(B_P + 25) * LANES + b],
        S[(B_P + 26) * LANES + b],
        S[(B_P + 27) * LANES + b],
        S[(B_P + 28) * LANES + b],
        S[(B_P + 29) * LANES + b],
        S[(B_P + 30) * LANES + b],
        S[(B_P + 31) * LANES + b],
        S[(B_P + 32) * LANES + b],
        S[(B_P + 33) * LANES + b],
        S[(B_P + 34) * LANES + b],
        S[(B_P + 35) * LANES + b],
        S[(B_P + 36) * LANES + b],
        S[(B_P + 37) * LANES + b],
        S[(B_P + 38) * LANES + b],
        S[(B_P + 39) * LANES + b],
        S[(B_P + 40) * LANES + b],
        S[(B_P + 41) * LANES + b],
        S[(B_P + 42) * LANES + b],
        S[(B_P + 43) * LANES + b],
        S[(B_P + 44) * LANES + b],
        S[(B_P + 45) * LANES + b],
        S[(B_P + 46) * LANES + b],
        S[(B_P + 47) * LANES + b],
        S[(B_P + 48) * LANES + b],
        S[(B_P + 49) * LANES + b],
        S[(B_P + 50) * LANES + b],
        S[(B_P + 51) * LANES + b],
        S[(B_P + 52) * LANES + b],
        S[(B_P + 53) * LANES + b],
        S[(B_P + 54) * LANES + b],
        S[(B_P + 55) * LANES + b],
        S[(B_P + 56) * LANES + b],
        S[(B_P + 57) * LANES + b],
        S[(B_P + 58) * LANES + b],
        S[(B_P + 59) * LANES + b],
        S[(B_P + 60) * LANES + b],
        S[(B_P + 61) * LANES + b],
        S[(B_P + 62) * LANES + b],
        S[(B_P + 63) * LANES + b],
        S[(B_P + 64) * LANES + b],
        S[(B_P + 65) * LANES + b],
        S[(B_P + 66) * LANES + b],
        S[(B_P + 67) * LANES + b],
        S[(B_P + 68) * LANES + b],
        S[(B_P + 69) * LANES + b],
        S[(B_P + 70) * LANES + b],
        S[(B_P + 71) * LANES + b],
        S[(B_P + 72) * LANES + b],
    )


@jit_inline
def _lane_state(S: np.ndarray, b: int) -> tuple[float, ...]:
    """The stage state of run ``b``."""
    return (
        S[(B_XS + 0) * LANES + b],
        S[(B_XS + 1) * LANES + b],
        S[(B_XS + 2) * LANES + b],
        S[(B_XS + 3) * LANES + b],
        S[(B_XS + 4) * LANES + b],
        S[(B_XS + 5) * LANES + b],
        S[(B_XS + 6) * LANES + b],
        S[(B_XS + 7) * LANES + b],
        S[(B_XS + 8) * LANES + b],
        S[(B_XS + 9) * LANES + b],
        S[(B_XS + 10) * LANES + b],
        S[(B_XS + 11) * LANES + b],
        S[(B_XS + 12) * LANES + b],
    )


@jit_inline
def _lane_inputs(S: np.ndarray, b: int) -> tuple[Any, Any]:
    """The inputs of run ``b`` and their flapping sines / cosines."""
    u = (
        S[B_U * LANES + b],
        S[(B_U + 1) * LANES + b],
        S[(B_U + 2) * LANES + b],
        S[(B_U + 3) * LANES + b],
    )
    trig = (
        S[B_TRIG * LANES + b],
        S[(B_TRIG + 1) * LANES + b],
        S[(B_TRIG + 2) * LANES + b],
        S[(B_TRIG + 3) * LANES + b],
    )
    return u, trig


@jit_inline
def _lanes_body(S: np.ndarray, plant_kind: int, rotor_kind: int, air: Any, d: Any) -> None:
    """The right-hand side for every run with :func:`plant_core`: stage state, inputs and
    flapping sines / cosines in, accelerations, q' and R out (one loop over the runs)."""
    for b in range(LANES):
        u, trig = _lane_inputs(S, b)
        P, x = _lane_params(S, b), _lane_state(S, b)
        Rt, a, qd = plant_core(P, plant_kind, rotor_kind, air, x, u, trig, d, 0.0, 0.0, 0.0)
        _store_outputs(S, b, Rt, a, qd)


@jit_inline
def _store_outputs(S: np.ndarray, b: int, Rt: Any, a: Any, qd: Any) -> None:
    """Accelerations, q' and R of run ``b`` into the buffer."""
    for i in range(6):
        S[(B_OUT + i) * LANES + b] = a[i]
    for i in range(4):
        S[(B_OUT + 6 + i) * LANES + b] = qd[i]
    for i in range(9):
        S[(B_R + i) * LANES + b] = Rt[i]


@jit
def lanes_full_bemt(S: np.ndarray, air: Any, d: Any) -> None:
    """The right-hand side for every run of the truth plant with the bemt rotor
    (:func:`~heliafc.model.plant.plant_core_lanes`: NaN for a run whose rotor needs its
    series)."""
    for b in range(LANES):
        u, trig = _lane_inputs(S, b)
        Rt, a, qd = plant_core_lanes(_lane_params(S, b), _lane_state(S, b), u, trig, d)
        _store_outputs(S, b, Rt, a, qd)


@jit
def lanes_full_linear(S: np.ndarray, air: Any, d: Any) -> None:
    """:func:`_lanes_body` of the truth plant with the linear rotor of Eq. (30)."""
    _lanes_body(S, FULL, ROTOR_LINEAR, air, d)


@jit
def lanes_design(S: np.ndarray, air: Any, d: Any) -> None:
    """:func:`_lanes_body` of the design plant, Eq. (12), (30)."""
    _lanes_body(S, DESIGN, ROTOR_LINEAR, air, d)


@jit
def redo_series_lanes(
    S: np.ndarray, PL: np.ndarray, air: Any, d: Any, active: np.ndarray, n: int
) -> None:
    """After :func:`lanes_full_bemt`: the scalar right-hand side (``ROTOR_BEMT``, parameters
    ``PL[b]``) of each active run ``b < n`` whose outputs are NaN (its moments needed the
    series, or its state is not finite: then the scalar rotor gives NaN too)."""
    any_nan = False  # one pass over the outputs of every lane (an or-reduction: it vectorizes)
    for i in range(B_OUT * LANES, (B_OUT + 10) * LANES):
        any_nan |= S[i] != S[i]
    if not any_nan:
        return
    for b in range(n):
        if not active[b]:
            continue
        bad = False
        for i in range(10):
            if math.isnan(S[(B_OUT + i) * LANES + b]):
                bad = True
        if not bad:
            continue
        u, trig = _lane_inputs(S, b)
        Rt, a, qd = plant_core(
            PL[b], FULL, ROTOR_BEMT, air, _lane_state(S, b), u, trig, d, 0.0, 0.0, 0.0
        )
        _store_outputs(S, b, Rt, a, qd)
