"""``hinf`` and ``afc_hinf``: feedback linearization (19), inverse aerodynamics (31),
H-infinity state feedback (66)-(67), and the acceleration-feedback add-on (59), (63), (68).

State ``xc`` = [T_M, T_M', z_pos (n_p), z_yaw (n_y)]: the thrust and its rate of
the dynamic extension (14), then the AFC prefilter states (empty for ``hinf``).

Parameters ``cp``: [n_p, n_y, K1 (3 x 12, row-major), K2 (1 x 2), then for
``afc_hinf`` the prefilter systems z' = Az z + Bz Delta, v~ = Cz z and their
exact zero-order-hold discretizations (Phi, Gamma) over one sample period,
position then yaw: Az, Bz, Cz, Phi, Gamma], matrices row-major.

References
----------
He and Han (2010), Eq. (14)-(19), (31), (59), (62)-(68); docs/control.md.
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit, jit_inline
from heliafc.control.estimate import estimate_disturbance
from heliafc.control.feedback_linearization import error_states, fl_terms, solve4
from heliafc.model.inverse_aero import inverse_aero
from heliafc.model.layout import P_G, P_M, X_OMEGA

__all__ = [
    "afc_hinf_update",
    "fl_hinf_inputs",
    "thrust_update",
    "hinf_output",
    "hinf_prefilter_rhs",
    "hinf_update",
]

# Eq. (19) is treated as singular below this fraction of the hover thrust m g, or when
# |cos(pitch)| < cos(85 deg) (the B1 columns of the moments scale with T_M, B2 with sec(theta)).
_MIN_THRUST_FRACTION = 1e-3
_MIN_COS_PITCH = math.cos(math.radians(85.0))

# Offsets in ``cp``.
C_NZP, C_NZY, C_K1, C_K2, C_AFC = 0, 1, 2, 38, 40
# Scratch ``work`` offsets: v~ (4), Delta (7), estimate work (4), z update (up to 64),
# law work (26).
_W_VT, _W_DELTA, _W_EST, _W_Z, _W_LAW = 0, 4, 11, 15, 80


@jit
def _afc_offsets(nzp: int, nzy: int) -> tuple[int, int, int, int, int, int, int, int, int, int]:
    """Offsets of Az, Bz, Cz, Phi, Gamma (position), then the same (yaw), in ``cp``."""
    o = C_AFC
    a_p = o
    b_p = a_p + nzp * nzp
    c_p = b_p + nzp * 6
    f_p = c_p + 3 * nzp
    g_p = f_p + nzp * nzp
    a_y = g_p + nzp * 6
    b_y = a_y + nzy * nzy
    c_y = b_y + nzy
    f_y = c_y + nzy
    g_y = f_y + nzy * nzy
    return a_p, b_p, c_p, f_p, g_p, a_y, b_y, c_y, f_y, g_y


@jit
def _affine(
    cp: np.ndarray, oa: int, ob: int, n: int, m: int, z: np.ndarray, d: np.ndarray, out: np.ndarray
) -> None:
    """out = A z + B d with A (n x n) at ``oa`` and B (n x m) at ``ob`` in ``cp``."""
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += cp[oa + i * n + j] * z[j]
        for j in range(m):
            s += cp[ob + i * m + j] * d[j]
        out[i] = s


@jit
def _matvec(cp: np.ndarray, oc: int, rows: int, n: int, z: np.ndarray, out: np.ndarray) -> None:
    """out = C z with C (rows x n) at ``oc`` in ``cp``."""
    for i in range(rows):
        s = 0.0
        for j in range(n):
            s += cp[oc + i * n + j] * z[j]
        out[i] = s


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
    """Commanded inputs ``u`` and T_M'' of Eq. (19), (31) with v = K x + v~.

    ``vt`` (4): the AFC inputs [v~1 (3), v~2] (zero for ``hinf``). Returns
    (ok, T_M''); ok is False when B of Eq. (19) is (near) singular.
    ``work`` needs 26 floats, ``B`` is a (4, 4) and ``work45`` a (4, 5) scratch.
    """
    if not TM > _MIN_THRUST_FRACTION * Pc[P_M] * Pc[P_G] or abs(math.cos(theta)) < _MIN_COS_PITCH:
        return False, 0.0  # B of Eq. (19) is (near) singular: T_M ~ 0 or pitch ~ 90 deg
    ex = work[0:12]
    ey = work[12:14]
    A = work[14:18]
    rhs = work[18:22]
    sol = work[22:26]
    w = x[X_OMEGA : X_OMEGA + 3]
    error_states(Pc, x, R, phi, theta, psi, TM, TMd, ref, ex, ey)
    fl_terms(Pc, R, phi, theta, w, TM, TMd, A, B)
    for i in range(3):
        v1 = vt[i]
        for j in range(12):
            v1 += cp[C_K1 + 12 * i + j] * ex[j]  # v1 = K1 x + v~1, Eq. (66)
        rhs[i] = ref[15 + i] + v1 - A[i]  # Eq. (19)
    v2 = vt[3] + cp[C_K2] * ey[0] + cp[C_K2 + 1] * ey[1]  # Eq. (67)
    rhs[3] = ref[11] + v2 - A[3]  # Eq. (19)
    if not solve4(B, rhs, sol, work45):
        return False, 0.0
    inverse_aero(Pc, TM, sol[1], sol[2], sol[3], u)  # Eq. (31)
    for i in range(4):
        if not math.isfinite(u[i]):
            return False, 0.0
    return True, sol[0]


@jit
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
    vt = work[_W_VT : _W_VT + 4]
    for i in range(4):
        vt[i] = 0.0
    ok, TMdd = fl_hinf_inputs(
        Pc,
        x,
        R,
        phi,
        theta,
        psi,
        xc[0],
        xc[1],
        vt,
        ref,
        cp,
        work[_W_LAW : _W_LAW + 26],
        B,
        work45,
        u_cmd,
    )
    if ok:
        thrust_update(h, TMdd, xc)
    return ok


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
    nzp, nzy = int(cp[C_NZP]), int(cp[C_NZY])
    a_p, b_p, c_p, f_p, g_p, a_y, b_y, c_y, f_y, g_y = _afc_offsets(nzp, nzy)
    vt = work[_W_VT : _W_VT + 4]
    delta = work[_W_DELTA : _W_DELTA + 7]
    estimate_disturbance(
        Pc,
        acc,
        R,
        phi,
        theta,
        x[X_OMEGA : X_OMEGA + 3],
        xc[0],
        u_applied,
        work[_W_EST : _W_EST + 4],
        delta,
    )
    zp = xc[2 : 2 + nzp]
    zy = xc[2 + nzp : 2 + nzp + nzy]
    ztmp = work[_W_Z:_W_LAW]
    _matvec(cp, c_p, 3, nzp, zp, vt[0:3])  # v~1
    _matvec(cp, c_y, 1, nzy, zy, vt[3:4])  # v~2
    _affine(cp, f_p, g_p, nzp, 6, zp, delta[0:6], ztmp)  # exact ZOH update
    zp[:] = ztmp[0:nzp]
    _affine(cp, f_y, g_y, nzy, 1, zy, delta[6:7], ztmp)
    zy[:] = ztmp[0:nzy]
    ok, TMdd = fl_hinf_inputs(
        Pc,
        x,
        R,
        phi,
        theta,
        psi,
        xc[0],
        xc[1],
        vt,
        ref,
        cp,
        work[_W_LAW : _W_LAW + 26],
        B,
        work45,
        u_cmd,
    )
    if ok:
        thrust_update(h, TMdd, xc)
    return ok


@jit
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
    vt = work[_W_VT : _W_VT + 4]
    for i in range(4):
        vt[i] = 0.0
    if afc:
        nzp, nzy = int(cp[C_NZP]), int(cp[C_NZY])
        _, _, c_p, _, _, _, _, c_y, _, _ = _afc_offsets(nzp, nzy)
        _matvec(cp, c_p, 3, nzp, xc[2 : 2 + nzp], vt[0:3])  # v~1
        _matvec(cp, c_y, 1, nzy, xc[2 + nzp : 2 + nzp + nzy], vt[3:4])  # v~2
    ok, TMdd = fl_hinf_inputs(
        Pc,
        x,
        R,
        phi,
        theta,
        psi,
        xc[0],
        xc[1],
        vt,
        ref,
        cp,
        work[_W_LAW : _W_LAW + 26],
        B,
        work45,
        u_cmd,
    )
    if not ok:
        return False
    dxc[0] = xc[1]
    dxc[1] = TMdd
    return True


@jit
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
    a_p, b_p, _, _, _, a_y, b_y, _, _, _ = _afc_offsets(nzp, nzy)
    delta = work[_W_DELTA : _W_DELTA + 7]
    estimate_disturbance(
        Pc,
        acc,
        R,
        phi,
        theta,
        x[X_OMEGA : X_OMEGA + 3],
        xc[0],
        u_applied,
        work[_W_EST : _W_EST + 4],
        delta,
    )
    _affine(cp, a_p, b_p, nzp, 6, xc[2 : 2 + nzp], delta[0:6], dxc[2 : 2 + nzp])
    _affine(cp, a_y, b_y, nzy, 1, xc[2 + nzp : 2 + nzp + nzy], delta[6:7], dxc[2 + nzp :])
