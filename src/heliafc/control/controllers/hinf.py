"""``hinf`` and ``afc_hinf``: feedback linearization (19), inverse aerodynamics (31),
H-infinity state feedback (66)-(67), and the acceleration-feedback add-on (59), (63), (68).

State ``xc`` = [T_M, T_M', z_pos (n_p), z_yaw (n_y)]: the thrust and its rate of
the dynamic extension (14), then the AFC prefilter states (empty for ``hinf``).

Parameters ``cp``: [n_p, n_y, K1 (3 x 12, row-major), K2 (1 x 2), then for
``afc_hinf`` the prefilter systems z' = Az z + Bz Delta, v~ = Cz z and their
exact zero-order-hold discretizations (Phi, Gamma) over one sample period,
position then yaw: Az, Bz, Cz, Phi, Gamma], matrices row-major (their arithmetic:
:mod:`heliafc.control.controllers.afc_prefilter`).

References
----------
He and Han (2010), Eq. (14)-(19), (31), (59), (62)-(68); docs/control.md.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.afc_prefilter import afc_offsets, affine_rows, dot, dot3
from heliafc.control.estimate import estimate_disturbance_s
from heliafc.control.feedback_linearization import error_states_s, fl_terms_s
from heliafc.control.solve4 import solve4_s
from heliafc.model.inverse_aero import inverse_aero_s
from heliafc.model.layout import P_G, P_M
from heliafc.model.rigid_body import rot_tuple

__all__ = [
    "afc_hinf_update",
    "fl_hinf_inputs",
    "fl_law",
    "hinf_output",
    "hinf_prefilter_rhs",
    "hinf_update",
    "prefilter_step",
    "put_inputs",
    "thrust_update",
    "trig",
]

F4 = tuple[float, float, float, float]
F7 = tuple[float, float, float, float, float, float, float]
F8 = tuple[float, float, float, float, float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]
F14 = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float, float, float
]

# Eq. (19) is treated as singular below this fraction of the hover thrust m g, or when
# |cos(pitch)| < cos(85 deg) (the B1 columns of the moments scale with T_M, B2 with sec(theta)).
_MIN_THRUST_FRACTION = 1e-3
_MIN_COS_PITCH = math.cos(math.radians(85.0))

# Offsets in ``cp``.
C_NZP, C_NZY, C_K1, C_K2, C_AFC = 0, 1, 2, 38, 40
# Scratch ``work`` offset of the prefilter update (up to 64 floats).
_W_Z = 15


@jit
def trig(phi: float, theta: float) -> F4:
    """(sin phi, cos phi, cos theta, tan theta), each computed once per sample."""
    return _trig.sin(phi), _trig.cos(phi), _trig.cos(theta), _trig.tan(theta)


@jit_inline
def _gain_row(cp: np.ndarray, o: int, v: float, e: F14) -> float:
    """v + sum_j cp[o + j] e[j], j < 12, term by term in order (Eq. 66)."""
    return (
        v
        + cp[o] * e[0]
        + cp[o + 1] * e[1]
        + cp[o + 2] * e[2]
        + cp[o + 3] * e[3]
        + cp[o + 4] * e[4]
        + cp[o + 5] * e[5]
        + cp[o + 6] * e[6]
        + cp[o + 7] * e[7]
        + cp[o + 8] * e[8]
        + cp[o + 9] * e[9]
        + cp[o + 10] * e[10]
        + cp[o + 11] * e[11]
    )


@jit_inline
def fl_law(
    Pc: np.ndarray,
    x: np.ndarray,
    Rt: F9,
    sph: float,
    cph: float,
    cth: float,
    tth: float,
    psi: float,
    TM: float,
    TMd: float,
    vt0: float,
    vt1: float,
    vt2: float,
    vt3: float,
    ref: np.ndarray,
    cp: np.ndarray,
) -> tuple[bool, float, F4, F8]:
    """Eq. (19), (31) with v = K x + v~, from the sample's :func:`trig` values.

    ``Rt``: the rotation matrix R row by row (:func:`~heliafc.model.rigid_body.rot_tuple`);
    ``vt0..vt3``: the AFC inputs [v~1 (3), v~2] (zero for ``hinf``). Returns
    (solved, T_M'', inputs (a1s, b1s, theta_M, theta_T), the moment columns of B
    [B[0:3, 1], B[0:3, 2], B[3, 2], B[3, 3]]); solved is False when B of Eq. (19)
    is (near) singular. The inputs may still be non-finite when solved.
    """
    zero4 = (0.0, 0.0, 0.0, 0.0)
    zero8 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if not TM > _MIN_THRUST_FRACTION * Pc[P_M] * Pc[P_G] or abs(cth) < _MIN_COS_PITCH:
        return False, 0.0, zero4, zero8  # B of Eq. (19) is (near) singular: T_M ~ 0 or ~90 deg
    e = error_states_s(Pc, x, Rt, sph, cph, cth, psi, TM, TMd, ref)
    f = fl_terms_s(Pc, Rt, sph, cph, cth, tth, x[10], x[11], x[12], TM, TMd)
    r0 = ref[15] + _gain_row(cp, C_K1, vt0, e) - f[0]  # Eq. (19), v1 = K1 x + v~1 (66)
    r1 = ref[16] + _gain_row(cp, C_K1 + 12, vt1, e) - f[1]
    r2 = ref[17] + _gain_row(cp, C_K1 + 24, vt2, e) - f[2]
    v2 = vt3 + cp[C_K2] * e[12] + cp[C_K2 + 1] * e[13]  # Eq. (67)
    r3 = ref[11] + v2 - f[3]  # Eq. (19)
    # B = [B1; B2] of Eq. (18) with its structural zeros
    ok, s0, s1, s2, s3 = solve4_s(
        f[4], f[5], f[6], 0.0,
        f[7], f[8], f[9], 0.0,
        f[10], f[11], f[12], 0.0,
        0.0, 0.0, f[13], f[14],
        r0, r1, r2, r3,
    )  # fmt: skip
    if not ok:
        return False, 0.0, zero4, zero8
    u = inverse_aero_s(Pc, TM, s1, s2, s3)  # Eq. (31)
    return True, s0, u, (f[5], f[8], f[11], f[6], f[9], f[12], f[13], f[14])


@jit_inline
def put_inputs(u: F4, out: np.ndarray) -> bool:
    """Write ``u`` into ``out``; whether all four are finite."""
    out[0] = u[0]
    out[1] = u[1]
    out[2] = u[2]
    out[3] = u[3]
    return (
        math.isfinite(u[0]) and math.isfinite(u[1]) and math.isfinite(u[2]) and math.isfinite(u[3])
    )


@jit_inline
def fl_hinf_inputs(
    Pc: np.ndarray,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    TM: float,
    TMd: float,
    vt: np.ndarray,
    ref: np.ndarray,
    cp: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
    u: np.ndarray,
) -> tuple[bool, float]:
    """Commanded inputs ``u`` and T_M'' of Eq. (19), (31) with v = K x + v~ (:func:`fl_law`).

    ``vt`` (4): the AFC inputs [v~1 (3), v~2] (zero for ``hinf``). Returns
    (ok, T_M''); ok is False when B of Eq. (19) is (near) singular or the
    inputs are not finite. The scratch arrays ``work``, ``B`` and ``work45`` are
    not used (kept for the callers that pass them).
    """
    sph, cph, cth, tth = trig(phi, theta)
    solved, TMdd, ui, _ = fl_law(
        Pc, x, rot_tuple(R), sph, cph, cth, tth, psi, TM, TMd, vt[0], vt[1], vt[2], vt[3], ref, cp
    )
    if not solved or not put_inputs(ui, u):
        return False, 0.0
    return True, TMdd


@jit_inline
def thrust_update(h: float, TMdd: float, xc: np.ndarray) -> None:
    """T_M, T_M' of the dynamic extension (14) with T_M'' held over the sample."""
    xc[0] += xc[1] * h + 0.5 * TMdd * h * h
    xc[1] += TMdd * h


@jit_inline
def hinf_update(
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """One sample of ``hinf``: v = K x; False when Eq. (19) is singular."""
    sph, cph, cth, tth = trig(phi, theta)
    solved, TMdd, u, _ = fl_law(
        Pc, x, rot_tuple(R), sph, cph, cth, tth, psi, xc[0], xc[1], 0.0, 0.0, 0.0, 0.0, ref, cp
    )
    if not solved or not put_inputs(u, u_cmd):
        return False
    thrust_update(h, TMdd, xc)
    return True


@jit_inline
def afc_hinf_update(
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    acc: np.ndarray,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """One sample of ``afc_hinf``; False when Eq. (19) is singular.

    The disturbance estimate (62) from ``acc`` at the inputs ``u_applied``
    held over the last sample, v~ = Cz z, then the exact ZOH update of the
    prefilters, then Eq. (19) with v = K x + v~.
    """
    sph, cph, cth, tth = trig(phi, theta)
    Rt = rot_tuple(R)
    d = estimate_disturbance_s(Pc, acc, Rt, sph, cph, cth, x[10], x[11], x[12], xc[0], u_applied)
    vt0, vt1, vt2, vt3 = prefilter_step(cp, xc, d, work)
    solved, TMdd, u, _ = fl_law(
        Pc, x, Rt, sph, cph, cth, tth, psi, xc[0], xc[1], vt0, vt1, vt2, vt3, ref, cp
    )
    if not solved or not put_inputs(u, u_cmd):
        return False
    thrust_update(h, TMdd, xc)
    return True


@jit_inline
def prefilter_step(cp: np.ndarray, xc: np.ndarray, d: F7, work: np.ndarray) -> F4:
    """The AFC inputs v~ = Cz z, Eq. (59), then the exact ZOH update of the prefilter states
    ``xc[2:]`` by the disturbance estimate ``d`` (Eq. 62); returns v~ = [v~1 (3), v~2]."""
    nzp, nzy = int(cp[C_NZP]), int(cp[C_NZY])
    _, _, c_p, f_p, g_p, _, _, c_y, f_y, g_y = afc_offsets(C_AFC, nzp, nzy)
    zp, zy = 2, 2 + nzp  # offsets of z_pos, z_yaw in xc
    vt0, vt1, vt2 = dot3(cp, c_p, nzp, xc, zp)  # v~1 = Cz z
    vt3 = dot(cp, c_y, nzy, xc, zy)  # v~2
    affine_rows(cp, f_p, g_p, nzp, xc, zp, d, work, _W_Z)  # exact ZOH update
    for i in range(nzp):
        xc[zp + i] = work[_W_Z + i]
    for i in range(nzy):
        s = dot(cp, f_y + i * nzy, nzy, xc, zy)
        s += cp[g_y + i] * d[6]
        work[_W_Z + i] = s
    for i in range(nzy):
        xc[zy + i] = work[_W_Z + i]
    return vt0, vt1, vt2, vt3


@jit_inline
def hinf_output(
    afc: bool,
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_cmd: np.ndarray,
    dxc: np.ndarray,
    work: np.ndarray,
    B: np.ndarray,
    work45: np.ndarray,
) -> bool:
    """Continuous form, output part: ``u_cmd`` and the thrust-state derivatives."""
    vt0 = vt1 = vt2 = vt3 = 0.0
    if afc:
        nzp, nzy = int(cp[C_NZP]), int(cp[C_NZY])
        _, _, c_p, _, _, _, _, c_y, _, _ = afc_offsets(C_AFC, nzp, nzy)
        vt0, vt1, vt2 = dot3(cp, c_p, nzp, xc, 2)  # v~1
        vt3 = dot(cp, c_y, nzy, xc, 2 + nzp)  # v~2
    sph, cph, cth, tth = trig(phi, theta)
    solved, TMdd, u, _ = fl_law(
        Pc, x, rot_tuple(R), sph, cph, cth, tth, psi, xc[0], xc[1], vt0, vt1, vt2, vt3, ref, cp
    )
    if not solved or not put_inputs(u, u_cmd):
        return False
    dxc[0] = xc[1]
    dxc[1] = TMdd
    return True


@jit_inline
def hinf_prefilter_rhs(
    x: np.ndarray,
    R: np.ndarray,
    phi: float,
    theta: float,
    acc: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    dxc: np.ndarray,
    work: np.ndarray,
) -> None:
    """Continuous form, measurement part of ``afc_hinf``: z' = Az z + Bz Delta, Eq. (63)."""
    nzp, nzy = int(cp[C_NZP]), int(cp[C_NZY])
    a_p, b_p, _, _, _, a_y, b_y, _, _, _ = afc_offsets(C_AFC, nzp, nzy)
    d = estimate_disturbance_s(
        Pc, acc, rot_tuple(R), _trig.sin(phi), _trig.cos(phi), _trig.cos(theta), x[10], x[11], x[12], xc[0],
        u_applied,
    )  # fmt: skip
    affine_rows(cp, a_p, b_p, nzp, xc, 2, d, dxc, 2)
    for i in range(nzy):
        s = dot(cp, a_y + i * nzy, nzy, xc, 2 + nzp)
        s += cp[b_y + i] * d[6]
        dxc[2 + nzp + i] = s
