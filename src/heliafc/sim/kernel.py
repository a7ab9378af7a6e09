"""The compiled closed loop: RK4 plant, sampled or continuous controller, AFC, metrics.

One call simulates one run. Everything it needs comes in as flat arrays and
scalars (see :func:`heliafc.sim.simulate.simulate`, which builds them), so the
same function runs compiled (numba) or as plain Python (``NUMBA_DISABLE_JIT=1``).
"""

from __future__ import annotations

import math

import numpy as np

from heliafc._jit import jit
from heliafc.control.estimate import estimate_disturbance
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.control.law import CTRL_AFC, control_output
from heliafc.model.layout import N_STATE, P_LIM_HI, P_LIM_LO, X_OMEGA, X_QUAT
from heliafc.model.plant import plant_rhs
from heliafc.model.rigid_body import euler_from_rot, quat_to_rot
from heliafc.sim.reference import reference_at

__all__ = [
    "M_E_POS",
    "N_METRICS",
    "ST_ATTITUDE",
    "ST_NONFINITE",
    "ST_OK",
    "ST_POSITION",
    "ST_SINGULAR",
    "run_kernel",
]

# Exit status codes of a run.
ST_OK, ST_NONFINITE, ST_POSITION, ST_ATTITUDE, ST_SINGULAR = 0, 1, 2, 3, 4
POSITION_LIMIT = 1000.0  # m
ATTITUDE_LIMIT = math.radians(85.0)  # rad, |roll| and |pitch|

# Scratch vector ``ws``: offsets of its parts (control law, AFC inputs v~, plant
# right-hand side, disturbance estimate and its work space).
W_CTRL, W_VT, W_PLANT, W_DELTA, W_EST = 0, 26, 30, 39, 46
W_SIZE = 50

# Layout of the metrics vector.
M_E_POS, M_E_YAW, M_COUNT, M_MAX_ROLL, M_MAX_PITCH = 0, 1, 2, 3, 4
M_UMIN, M_UMAX, M_FINAL_POS, M_FINAL_YAW = 5, 9, 13, 14
N_METRICS = 15


@jit
def _saturate(P: np.ndarray, saturate: bool, u_cmd: np.ndarray, u: np.ndarray) -> None:
    for i in range(4):
        v = u_cmd[i]
        if saturate:
            v = min(max(v, P[P_LIM_LO + i]), P[P_LIM_HI + i])  # Eq. (75)
        u[i] = v


@jit
def _affine(A: np.ndarray, z: np.ndarray, Bm: np.ndarray, d: np.ndarray, out: np.ndarray) -> None:
    """out = A z + Bm d."""
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * z[j]
        for j in range(Bm.shape[1]):
            s += Bm[i, j] * d[j]
        out[i] = s


@jit
def _matvec(C: np.ndarray, z: np.ndarray, out: np.ndarray) -> None:
    for i in range(C.shape[0]):
        s = 0.0
        for j in range(C.shape[1]):
            s += C[i, j] * z[j]
        out[i] = s


@jit
def _closed_loop_rhs(
    t: float,
    X: np.ndarray,
    noise: np.ndarray,
    P: np.ndarray,
    Pc: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    ctrl_kind: int,
    saturate: bool,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    ref: np.ndarray,
    dist: np.ndarray,
    K1: np.ndarray,
    K2: np.ndarray,
    u_trim: np.ndarray,
    Azp: np.ndarray,
    Bzp: np.ndarray,
    Czp: np.ndarray,
    Azy: np.ndarray,
    Bzy: np.ndarray,
    Czy: np.ndarray,
    ws: np.ndarray,
    R: np.ndarray,
    B44: np.ndarray,
    W45: np.ndarray,
    u_cmd: np.ndarray,
    u: np.ndarray,
    acc: np.ndarray,
    dX: np.ndarray,
) -> bool:
    """Continuous mode: derivative of [plant (13), T_M, T_M', z_pos, z_yaw]."""
    nzp = Azp.shape[0]
    x = X[0:N_STATE]
    zp = X[N_STATE + 2 : N_STATE + 2 + nzp]
    zy = X[N_STATE + 2 + nzp :]
    quat_to_rot(x[X_QUAT : X_QUAT + 4], R)
    phi, theta, psi = euler_from_rot(R)
    reference_at(ref0, ref_sines, t, ref)
    vt = ws[W_VT : W_VT + 4]
    vt[:] = 0.0
    if ctrl_kind == CTRL_AFC:
        _matvec(Czp, zp, vt[0:3])  # v~1
        _matvec(Czy, zy, vt[3:4])  # v~2
    ok, TMdd = control_output(
        Pc, ctrl_kind, x, R, phi, theta, psi, X[N_STATE], X[N_STATE + 1], vt[0:3], vt[3],
        ref, K1, K2, u_trim, ws[W_CTRL : W_CTRL + 26], B44, W45, u_cmd,
    )  # fmt: skip
    if not ok:
        return False
    _saturate(P, saturate, u_cmd, u)
    plant_rhs(t, X, u, P, plant_kind, rotor_kind, dist, ws[W_PLANT : W_PLANT + 9], R, dX, acc)
    for i in range(6):
        acc[i] += noise[i]
    dX[N_STATE] = X[N_STATE + 1]
    dX[N_STATE + 1] = TMdd
    if ctrl_kind == CTRL_AFC:
        delta = ws[W_DELTA : W_DELTA + 7]
        estimate_disturbance(
            Pc,
            acc,
            R,
            phi,
            theta,
            x[X_OMEGA : X_OMEGA + 3],
            X[N_STATE],
            u,
            ws[W_EST : W_EST + 4],
            delta,
        )
        _affine(Azp, zp, Bzp, delta[0:6], dX[N_STATE + 2 : N_STATE + 2 + nzp])
        _affine(Azy, zy, Bzy, delta[6:7], dX[N_STATE + 2 + nzp :])
    else:
        dX[N_STATE + 2 :] = 0.0
    return True


@jit
def _update_metrics(
    x: np.ndarray, ref: np.ndarray, R: np.ndarray, u: np.ndarray, metrics: np.ndarray
) -> None:
    phi, theta, psi = euler_from_rot(R)
    ep = math.sqrt((x[0] - ref[0]) ** 2 + (x[1] - ref[1]) ** 2 + (x[2] - ref[2]) ** 2)
    ey = abs(wrap_angle(psi - ref[3]))
    metrics[M_E_POS] += ep  # Eq. (72), summed; divided by the count at the end
    metrics[M_E_YAW] += ey
    metrics[M_COUNT] += 1.0
    metrics[M_MAX_ROLL] = max(metrics[M_MAX_ROLL], abs(phi))
    metrics[M_MAX_PITCH] = max(metrics[M_MAX_PITCH], abs(theta))
    for i in range(4):
        metrics[M_UMIN + i] = min(metrics[M_UMIN + i], u[i])
        metrics[M_UMAX + i] = max(metrics[M_UMAX + i], u[i])
    metrics[M_FINAL_POS] = ep
    metrics[M_FINAL_YAW] = ey


@jit
def _check(x: np.ndarray, R: np.ndarray) -> int:
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return ST_NONFINITE
    if abs(x[0]) > POSITION_LIMIT or abs(x[1]) > POSITION_LIMIT or abs(x[2]) > POSITION_LIMIT:
        return ST_POSITION
    quat_to_rot(x[X_QUAT : X_QUAT + 4], R)
    phi, theta, _ = euler_from_rot(R)
    if abs(phi) >= ATTITUDE_LIMIT or abs(theta) >= ATTITUDE_LIMIT:
        return ST_ATTITUDE
    return ST_OK


@jit
def _normalize_quat(x: np.ndarray) -> None:
    n = math.sqrt(x[6] ** 2 + x[7] ** 2 + x[8] ** 2 + x[9] ** 2)
    if n > 0.0:
        for i in range(6, 10):
            x[i] /= n


@jit
def run_kernel(
    P: np.ndarray,
    Pc: np.ndarray,
    plant_kind: int,
    rotor_kind: int,
    ctrl_kind: int,
    saturate: bool,
    continuous: bool,
    dt: float,
    n_steps: int,
    steps_per_sample: int,
    x0: np.ndarray,
    TM0: float,
    u0: np.ndarray,
    ref0: np.ndarray,
    ref_sines: np.ndarray,
    dist: np.ndarray,
    noise: np.ndarray,
    K1: np.ndarray,
    K2: np.ndarray,
    u_trim: np.ndarray,
    Azp: np.ndarray,
    Bzp: np.ndarray,
    Czp: np.ndarray,
    Phip: np.ndarray,
    Gamp: np.ndarray,
    Azy: np.ndarray,
    Bzy: np.ndarray,
    Czy: np.ndarray,
    Phiy: np.ndarray,
    Gamy: np.ndarray,
    record_every: int,
    out_t: np.ndarray,
    out_x: np.ndarray,
    out_u: np.ndarray,
    out_acc: np.ndarray,
    out_ref: np.ndarray,
    metrics: np.ndarray,
) -> tuple[int, float, int]:
    """Simulate one closed-loop run; returns (status, time of the end, rows recorded).

    ``P`` is the parameter vector of the plant (truth), ``Pc`` the one the
    controller believes (feedback linearization, inverse aerodynamics,
    disturbance estimate); they differ in parameter-error studies.

    Sampled mode (``continuous=False``): every ``steps_per_sample`` RK4 steps
    the controller measures the accelerations (plant right-hand side at the
    held inputs plus ``noise[k]``), updates the AFC prefilter (exact ZOH,
    ``Phi``/``Gam``) and its T_M, T_M' states, and sets new inputs held until
    the next sample. Continuous mode: the controller is evaluated at every RK4
    stage and its states are integrated with the plant's; ``noise[k]`` is held
    over the stages of step k.
    """
    nzp = Azp.shape[0]
    nzy = Azy.shape[0]
    nX = N_STATE + 2 + nzp + nzy
    X = np.zeros(nX)
    X[0:N_STATE] = x0
    X[N_STATE] = TM0
    ks = np.zeros((4, nX))  # RK4 stage derivatives
    Xs = np.zeros(nX)
    ws = np.zeros(W_SIZE)
    wp = np.zeros(9)  # plant_rhs scratch
    R = np.zeros((3, 3))
    B44 = np.zeros((4, 4))
    W45 = np.zeros((4, 5))
    u_cmd = np.zeros(4)
    u = u0.copy()
    u_stage = np.zeros(4)  # inputs at the inner RK4 stages (continuous mode)
    ref = np.zeros(18)  # reference and its derivatives at the current time
    acc = np.zeros(6)
    acc_meas = np.zeros(6)
    delta = np.zeros(7)
    vt = np.zeros(4)
    ztmp = np.zeros(max(nzp, nzy) + 1)
    for i in range(4):
        metrics[M_UMIN + i] = math.inf
        metrics[M_UMAX + i] = -math.inf
    n_rec = 0
    status = ST_OK
    t = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        # --- controller -----------------------------------------------------
        if continuous:
            nz = noise[k % noise.shape[0]]
            ok = _closed_loop_rhs(
                t, X, nz, P, Pc, plant_kind, rotor_kind, ctrl_kind, saturate, ref0, ref_sines, ref, dist, K1, K2,
                u_trim, Azp, Bzp, Czp, Azy, Bzy, Czy, ws, R, B44, W45, u_cmd, u, acc, ks[0],
            )  # fmt: skip
            if not ok:
                status = ST_SINGULAR
                break
            for i in range(6):
                acc_meas[i] = acc[i]
        elif k % steps_per_sample == 0 and k < n_steps:
            x = X[0:N_STATE]
            plant_rhs(t, X, u, P, plant_kind, rotor_kind, dist, wp, R, ks[0], acc)
            s = k // steps_per_sample
            for i in range(6):
                acc_meas[i] = acc[i] + noise[s % noise.shape[0], i]
            phi, theta, psi = euler_from_rot(R)
            reference_at(ref0, ref_sines, t, ref)
            vt[:] = 0.0
            if ctrl_kind == CTRL_AFC:
                estimate_disturbance(Pc, acc_meas, R, phi, theta, x[X_OMEGA : X_OMEGA + 3], X[N_STATE], u,
                                     ws[W_EST : W_EST + 4], delta)  # fmt: skip
                zp = X[N_STATE + 2 : N_STATE + 2 + nzp]
                zy = X[N_STATE + 2 + nzp :]
                _matvec(Czp, zp, vt[0:3])
                _matvec(Czy, zy, vt[3:4])
                _affine(Phip, zp, Gamp, delta[0:6], ztmp[0:nzp])  # exact ZOH update
                zp[:] = ztmp[0:nzp]
                _affine(Phiy, zy, Gamy, delta[6:7], ztmp[0:nzy])
                zy[:] = ztmp[0:nzy]
            ok, TMdd = control_output(
                Pc, ctrl_kind, x, R, phi, theta, psi, X[N_STATE], X[N_STATE + 1], vt[0:3], vt[3],
                ref, K1, K2, u_trim, ws[W_CTRL : W_CTRL + 26], B44, W45, u_cmd,
            )  # fmt: skip
            if not ok:
                status = ST_SINGULAR
                break
            _saturate(P, saturate, u_cmd, u)
            h = steps_per_sample * dt
            X[N_STATE] += X[N_STATE + 1] * h + 0.5 * TMdd * h * h  # T_M'' held over the sample
            X[N_STATE + 1] += TMdd * h
        # --- record and metrics ---------------------------------------------
        quat_to_rot(X[X_QUAT : X_QUAT + 4], R)
        reference_at(ref0, ref_sines, t, ref)
        _update_metrics(X, ref, R, u, metrics)
        if record_every > 0 and k % record_every == 0:
            out_t[n_rec] = t
            out_x[n_rec, :] = X[0:N_STATE]
            out_u[n_rec, :] = u
            out_acc[n_rec, :] = acc_meas
            out_ref[n_rec, 0:3] = ref[0:3]
            out_ref[n_rec, 3] = wrap_angle(ref[3])
            n_rec += 1
        if k == n_steps:
            break
        # --- RK4 step: stage j at t + c_j dt from X + c_j dt k_{j-1} ------------
        # (continuous: the whole closed loop; sampled: the plant, inputs held)
        n_rk = nX if continuous else N_STATE
        if not continuous:
            plant_rhs(t, X, u, P, plant_kind, rotor_kind, dist, wp, R, ks[0], acc)
        ok = True
        for j in range(1, 4):
            c = 1.0 if j == 3 else 0.5
            for i in range(n_rk):
                Xs[i] = X[i] + c * dt * ks[j - 1, i]
            if continuous:
                if not _closed_loop_rhs(
                    t + c * dt, Xs, noise[k % noise.shape[0]], P, Pc, plant_kind, rotor_kind,
                    ctrl_kind, saturate, ref0, ref_sines, ref, dist, K1, K2, u_trim, Azp, Bzp, Czp,
                    Azy, Bzy, Czy, ws, R, B44, W45, u_cmd, u_stage, acc, ks[j],
                ):  # fmt: skip
                    ok = False
            else:
                plant_rhs(t + c * dt, Xs, u, P, plant_kind, rotor_kind, dist, wp, R, ks[j], acc)
        if not ok:
            status = ST_SINGULAR
            break
        for i in range(n_rk):
            X[i] += dt / 6.0 * (ks[0, i] + 2.0 * ks[1, i] + 2.0 * ks[2, i] + ks[3, i])
        _normalize_quat(X)
        status = _check(X[0:N_STATE], R)
        if status != ST_OK:
            t = (k + 1) * dt
            break
    if metrics[M_COUNT] > 0:
        metrics[M_E_POS] /= metrics[M_COUNT]
        metrics[M_E_YAW] /= metrics[M_COUNT]
    return status, t, n_rec
