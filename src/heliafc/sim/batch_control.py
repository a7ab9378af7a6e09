"""The controller's sample across the runs of a batch.

:func:`control_sample` runs one sample of every active run of the batched kernel
(:mod:`heliafc.sim.batch_kernel`): the measured accelerations, the controller and the
saturation. For ``hinf`` and ``afc_hinf`` the control law runs across the runs in vector
registers: the sines, cosines and tangents one run at a time (no vector math library here),
then the disturbance estimate (62) and Eq. (19), (31), (66)-(67) as loops over the runs in
the buffer's rows, each calling the inlined twins
(:func:`~heliafc._jit.inline_twin`) of the per-run kernel's own functions
(:func:`~heliafc.control.estimate.estimate_disturbance_s`,
:func:`~heliafc.control.controllers.hinf.fl_law`), so each run's numbers are the per-run
kernel's bit for bit; the prefilter in between runs across the runs too
(:func:`~heliafc.sim.batch_prefilter.lanes_prefilter`) for the prefilter size ``afc_hinf``
builds, and one run at a time
(:func:`~heliafc.control.controllers.hinf.prefilter_step`) for others. Every other
controller runs one run at a time through
:func:`~heliafc.control.controllers.dispatch.controller_update`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba.extending import overload

from heliafc._jit import inline_twin, jit_inline, jit_unmanaged
from heliafc.control.controllers.codes import AFC_HINF, CODE_OF, HINF
from heliafc.control.controllers.dispatch import controller_update
from heliafc.control.controllers.hinf import C_AFC, fl_law, prefilter_step, thrust_update, trig
from heliafc.control.estimate import estimate_disturbance_s
from heliafc.model.layout import N_PARAM
from heliafc.sim.advance import saturate_inputs
from heliafc.sim.batch_lanes import (
    B_ACC,
    B_CT,
    B_D,
    B_EUL,
    B_OK,
    B_OUT,
    B_PSI,
    B_R,
    B_TDD,
    B_TM,
    B_U,
    B_UC,
    B_VT,
    B_X,
    B_Z,
    LANES,
)
from heliafc.sim.batch_prefilter import (
    NO_PREFILTER,
    NZP,
    NZY,
    lane_estimate,
    lanes_prefilter,
    load_prefilter,
)
from heliafc.sim.kernel_layout import ST_SINGULAR
from heliafc.sim.lane_tuples import to_tuple

__all__ = ["control_sample", "lane_constants", "lanes_estimate", "lanes_fl_law"]

F4 = tuple[float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]


# Result columns of the batched kernel: exit code, time of the end.
R_STATUS, R_T_END = 0, 1

_fl_law = inline_twin(fl_law)
_attitude_trig = inline_twin(trig)
_estimate = inline_twin(estimate_disturbance_s)


@jit_inline
def _rot(S: np.ndarray, b: int) -> F9:
    """R of run ``b``, row by row."""
    o = B_R * LANES + b
    L = LANES
    return (
        S[o], S[o + L], S[o + 2 * L], S[o + 3 * L], S[o + 4 * L],
        S[o + 5 * L], S[o + 6 * L], S[o + 7 * L], S[o + 8 * L],
    )  # fmt: skip


@jit_inline
def _four(S: np.ndarray, r: int, b: int) -> F4:
    """Rows r .. r + 3 of run ``b``."""
    o = r * LANES + b
    return S[o], S[o + LANES], S[o + 2 * LANES], S[o + 3 * LANES]


@jit_inline
def _state(S: np.ndarray, b: int) -> tuple[float, ...]:
    """The state of run ``b``."""
    o = B_X * LANES + b
    L = LANES
    return (
        S[o], S[o + L], S[o + 2 * L], S[o + 3 * L], S[o + 4 * L], S[o + 5 * L],
        S[o + 6 * L], S[o + 7 * L], S[o + 8 * L], S[o + 9 * L], S[o + 10 * L],
        S[o + 11 * L], S[o + 12 * L],
    )  # fmt: skip


@jit_unmanaged
def lanes_estimate(S: np.ndarray, Pt: tuple[float, ...]) -> None:
    """The disturbance estimate (62) of every run into the rows ``B_D`` (one loop over the
    runs, vectorized), from the measured accelerations, R, the trigonometry, the rates,
    T_M and the inputs held over the last sample, all in the buffer."""
    for b in range(LANES):
        acc = (
            S[B_ACC * LANES + b], S[(B_ACC + 1) * LANES + b], S[(B_ACC + 2) * LANES + b],
            S[(B_ACC + 3) * LANES + b], S[(B_ACC + 4) * LANES + b], S[(B_ACC + 5) * LANES + b],
        )  # fmt: skip
        x = _state(S, b)
        d = _estimate(
            Pt, acc, _rot(S, b),
            S[B_CT * LANES + b], S[(B_CT + 1) * LANES + b], S[(B_CT + 2) * LANES + b],
            x[10], x[11], x[12], S[B_TM * LANES + b], _four(S, B_U, b),
        )  # fmt: skip
        for i in range(7):
            S[(B_D + i) * LANES + b] = d[i]


@jit_unmanaged
def lanes_fl_law(
    S: np.ndarray, Pt: tuple[float, ...], rt: tuple[float, ...], kt: tuple[float, ...]
) -> None:
    """Eq. (19), (31) with v = K x + v~ (:func:`~heliafc.control.controllers.hinf.fl_law`)
    of every run (one loop over the runs, vectorized): the commanded inputs into ``B_UC``,
    T_M'' into ``B_TDD``, 1.0 or 0.0 (solved) into ``B_OK``. ``Pt``: the design model,
    ``rt``: the reference, ``kt``: the gains part of the controller's parameters."""
    for b in range(LANES):
        sph, cph, cth, tth = _four(S, B_CT, b)
        vt0, vt1, vt2, vt3 = _four(S, B_VT, b)
        solved, TMdd, u, _ = _fl_law(
            Pt, _state(S, b), _rot(S, b), sph, cph, cth, tth, S[B_PSI * LANES + b],
            S[B_TM * LANES + b], S[(B_TM + 1) * LANES + b], vt0, vt1, vt2, vt3, rt, kt,
        )  # fmt: skip
        for i in range(4):
            S[(B_UC + i) * LANES + b] = u[i]
        S[B_TDD * LANES + b] = TMdd
        S[B_OK * LANES + b] = 1.0 if solved else 0.0


@jit_inline
def _ref_tuple(ref: np.ndarray) -> tuple[float, ...]:
    """The reference of the sample as a tuple."""
    return (
        ref[0], ref[1], ref[2], ref[3], ref[4], ref[5], ref[6], ref[7], ref[8], ref[9],
        ref[10], ref[11], ref[12], ref[13], ref[14], ref[15], ref[16], ref[17],
    )  # fmt: skip


@jit_inline
def _measure(S: np.ndarray, noise: np.ndarray, kn: int, b: int, acc_meas: np.ndarray) -> None:
    """The measured accelerations of run ``b``: the right-hand side's plus the noise of
    sample ``kn``."""
    for i in range(6):
        acc_meas[b, i] = S[(B_OUT + i) * LANES + b] + noise[b, kn, i]


@jit_inline
def _end(b: int, t: float, active: np.ndarray, result: np.ndarray) -> None:
    """Run ``b`` ends at ``t``: Eq. (19) has no solution."""
    active[b] = False
    result[b, R_STATUS] = ST_SINGULAR
    result[b, R_T_END] = t


@jit_inline
def _sample_each(
    ctrl: Any,
    t: float,
    h: float,
    S: np.ndarray,
    PL: np.ndarray,
    Pc: np.ndarray,
    saturate: bool,
    noise: np.ndarray,
    kn: int,
    x: np.ndarray,
    R: np.ndarray,
    angles: np.ndarray,
    acc_meas: np.ndarray,
    ref: np.ndarray,
    XC: np.ndarray,
    U: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
    active: np.ndarray,
    result: np.ndarray,
    n: int,
) -> int:
    """The sample of any controller, one run at a time; the number of runs that end."""
    ended = 0
    for b in range(n):
        if not active[b]:
            continue
        _measure(S, noise, kn, b, acc_meas)
        for i in range(9):
            R[b, i // 3, i % 3] = S[(B_R + i) * LANES + b]
        ok = controller_update(
            ctrl, t, h, x[b], R[b], angles[b, 0], angles[b, 1], angles[b, 2], acc_meas[b],
            ref, Pc, XC[b], U[b], u_cmd, work[b], B[b], work45[b],
        )  # fmt: skip
        if not ok:
            _end(b, t, active, result)
            ended += 1
            continue
        saturate_inputs(PL[b], saturate, u_cmd, U[b])
    return ended


@jit_inline
def _prefilter_one(S: np.ndarray, cp: np.ndarray, xc: np.ndarray, work: np.ndarray, b: int) -> None:
    """The prefilter sample of run ``b`` alone
    (:func:`~heliafc.control.controllers.hinf.prefilter_step`): v~ into the rows ``B_VT``."""
    vt = prefilter_step(cp, xc, lane_estimate(S, b), work)
    for i in range(4):
        S[(B_VT + i) * LANES + b] = vt[i]


@jit_inline
def _prefilter_lanes(
    S: np.ndarray,
    XC: np.ndarray,
    active: np.ndarray,
    n: int,
    kp: tuple[float, ...],
    ky: tuple[float, ...],
) -> None:
    """The prefilter sample of every run in vector registers
    (:func:`~heliafc.sim.batch_prefilter.lanes_prefilter`): the prefilter states of the
    active runs (``XC[b, 2:]``, after T_M and T_M') into the rows ``B_Z`` and back."""
    nz = NZP + NZY
    for b in range(n):
        if active[b]:
            for i in range(nz):
                S[(B_Z + i) * LANES + b] = XC[b, 2 + i]
    lanes_prefilter(S, kp, ky)
    for b in range(n):
        if active[b]:
            for i in range(nz):
                XC[b, 2 + i] = S[(B_Z + i) * LANES + b]


@jit_inline
def _sample_hinf(
    afc: bool,
    cp: np.ndarray,
    t: float,
    h: float,
    S: np.ndarray,
    PL: np.ndarray,
    saturate: bool,
    noise: np.ndarray,
    kn: int,
    acc_meas: np.ndarray,
    ref: np.ndarray,
    XC: np.ndarray,
    U: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    active: np.ndarray,
    result: np.ndarray,
    n: int,
    consts: tuple[Any, ...],
) -> int:
    """The sample of ``hinf`` (``afc`` False) or ``afc_hinf`` across the runs (the steps of
    :func:`~heliafc.control.controllers.hinf.afc_hinf_update` in its order); the number of
    runs that end."""
    for b in range(LANES):  # the angles of the state: the rows B_EUL (the batched kernel's)
        sph, cph, cth, tth = _attitude_trig(S[B_EUL * LANES + b], S[(B_EUL + 1) * LANES + b])
        S[B_CT * LANES + b] = sph
        S[(B_CT + 1) * LANES + b] = cph
        S[(B_CT + 2) * LANES + b] = cth
        S[(B_CT + 3) * LANES + b] = tth
        S[B_PSI * LANES + b] = S[(B_EUL + 2) * LANES + b]
    for b in range(n):
        if not active[b]:
            continue
        _measure(S, noise, kn, b, acc_meas)
        for i in range(6):
            S[(B_ACC + i) * LANES + b] = acc_meas[b, i]
        S[B_TM * LANES + b] = XC[b, 0]
        S[(B_TM + 1) * LANES + b] = XC[b, 1]
    for b in range(n, LANES):  # the spare lanes compute a copy of the first run, unread
        for r in range(B_ACC, B_TM + 2):
            S[r * LANES + b] = S[r * LANES]
    Pt, kt, (vector_prefilter, kp, ky) = consts
    if afc:
        lanes_estimate(S, Pt)
        if vector_prefilter:
            _prefilter_lanes(S, XC, active, n, kp, ky)
        else:
            for b in range(n):
                if active[b]:
                    _prefilter_one(S, cp, XC[b], work[b], b)
    else:
        for i in range(4 * LANES):
            S[B_VT * LANES + i] = 0.0  # hinf: v~ = 0
    lanes_fl_law(S, Pt, _ref_tuple(ref), kt)
    ended = 0
    for b in range(n):
        if not active[b]:
            continue
        for i in range(4):
            u_cmd[i] = S[(B_UC + i) * LANES + b]
        finite = (
            math.isfinite(u_cmd[0]) and math.isfinite(u_cmd[1])
            and math.isfinite(u_cmd[2]) and math.isfinite(u_cmd[3])
        )  # fmt: skip
        if S[B_OK * LANES + b] == 0.0 or not finite:
            _end(b, t, active, result)
            ended += 1
            continue
        thrust_update(h, S[B_TDD * LANES + b], XC[b])
        saturate_inputs(PL[b], saturate, u_cmd, U[b])
    return ended


def control_sample(ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts):
    """One sample of the controller carried by ``ctrl`` for every active run ``b < n`` of
    the batch (``scratch``: the batched kernel's working arrays): the measured
    accelerations (noise row ``kn``), the controller state ``XC[b]`` advanced, the saturated
    inputs held from now on; a run whose control law has no solution ends (``result``).
    ``consts``: :func:`lane_constants`. Returns how many runs ended."""
    return _impl(CODE_OF[type(ctrl)])(
        ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts
    )


def _impl(code: int) -> Callable[..., int]:
    """``control_sample`` of the controller ``code``."""
    if code in (HINF, AFC_HINF):
        afc = code == AFC_HINF

        def impl(ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts):
            S, active, U, _, _, _, acc_meas, work, _, _, u_cmd, ref, _, _ = scratch
            return _sample_hinf(
                afc, ctrl.cp, t, h, S, PL, saturate, noise, kn, acc_meas, ref, XC, U,
                u_cmd, work, active, result, n, consts,
            )  # fmt: skip
    else:

        def impl(ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts):
            S, active, U, x, R, angles, acc_meas, work, B, work45, u_cmd, ref, _, _ = scratch
            return _sample_each(
                ctrl, t, h, S, PL, Pc, saturate, noise, kn, x, R, angles, acc_meas, ref, XC,
                U, u_cmd, work, B, work45, active, result, n,
            )  # fmt: skip

    return impl


@overload(control_sample, inline="always")
def _control_sample_typed(ctrl, t, h, kn, PL, Pc, saturate, noise, XC, scratch, result, n, consts):
    return _impl(CODE_OF[ctrl.instance_class])


def lane_constants(ctrl, Pc):
    """The shared parameters the loops over the runs read, as tuples (built once per
    batch): the design model; for ``hinf`` / ``afc_hinf`` the gains part of the controller's
    parameters (a placeholder for the others); for ``afc_hinf`` the prefilter's matrices
    (:func:`~heliafc.sim.batch_prefilter.load_prefilter`; ``NO_PREFILTER`` for the
    others)."""
    return _constants_impl(CODE_OF[type(ctrl)])(ctrl, Pc)


def _constants_impl(code: int) -> Callable[..., Any]:
    """``lane_constants`` of the controller ``code``."""
    if code == AFC_HINF:

        def impl(ctrl, Pc):
            return to_tuple(Pc, N_PARAM), to_tuple(ctrl.cp, C_AFC), load_prefilter(ctrl.cp)
    elif code == HINF:

        def impl(ctrl, Pc):
            return to_tuple(Pc, N_PARAM), to_tuple(ctrl.cp, C_AFC), NO_PREFILTER
    else:

        def impl(ctrl, Pc):
            return to_tuple(Pc, N_PARAM), (0.0,), NO_PREFILTER

    return impl


@overload(lane_constants, inline="always")
def _lane_constants_typed(ctrl, Pc):
    return _constants_impl(CODE_OF[ctrl.instance_class])
