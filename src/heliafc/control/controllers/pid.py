"""``pid``: the cascaded PID of multicopter flight firmware, on the helicopter's inputs.

Position P, square-root shaped beyond its linear range (ArduPilot's
``sqrt_controller``: the velocity set-point one can stop from at the stated
acceleration; reference-velocity feed-forward; the set-point speed limited) ->
velocity PID -> desired acceleration (reference acceleration and gravity
feed-forward) -> thrust vector m (g e_z - a) (tilt limited, kept upward) ->
desired attitude (body z along it, the reference heading) and collective thrust
(its projection on the body z axis); attitude P on the quaternion error
(heading-rate feed-forward) -> body-rate PID -> moments (L, M, N) = I alpha ->
inputs by the inverse aerodynamics of the design model (Eq. 31). Derivative terms act on the
measurement (no set-point kick), through a first-order filter; integrators
use forward Euler, the filters backward Euler. Design and tuning:
:mod:`heliafc.control.controllers.pid_design`, docs/baselines.md ("pid:
cascaded PID"). The measured accelerations are not read.

Anti-windup (``anti_windup = "clamping"``): an integrator is frozen while an
input it drives was clipped by the limits of Eq. (75) over the last sample (the
applied inputs differ from the commanded ones) in the direction its increment
would push further: rate p -> b1s, q -> a1s, r -> theta_T, vertical velocity ->
theta_M (directions from the signs of Eq. 30); the horizontal velocity
integrators while either cyclic is clipped or the tilt limit acts; and every
integral term is bounded by its limit. ``"none"`` integrates always, unbounded.

State ``xc`` = [started, I_v (3, NED), I_w (3, body), v of the last sample (3),
d(v)/dt filtered (3), w of the last sample (3), d(w)/dt filtered (3), u_cmd of the
last sample (4)]. Parameters ``cp``: per axis (x, y, z or roll, pitch, yaw) Kp_pos,
Kp_v, Ki_v, Kd_v, cutoff_v, limit_v, K_att, Kp_w, Ki_w, Kd_w, cutoff_w, limit_w
(3 each), the speed limits of the velocity set-point (3), then tan(max tilt),
anti-windup on (1), the accelerations of the square-root position law (horizontal,
vertical; 0: linear).

References
----------
PX4 Autopilot mc_pos_control, mc_att_control, mc_rate_control; Astrom and
Hagglund (2006); He and Han (2010), Eq. (30), (31), (75).
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_inline
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.model.inverse_aero import inverse_aero_s
from heliafc.model.layout import (
    P_G,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_M,
    S_L1,
    S_M1,
    S_N2,
    S_TM1,
    S_TT1,
    X_OMEGA,
    X_VEL,
)

if TYPE_CHECKING:
    from heliafc.control.controllers.pid_design import PidTuning

__all__ = ["pid_build", "pid_parameters", "pid_update", "main"]

# Offsets in ``cp`` (3 values each).
C_KPOS, C_KPV, C_KIV, C_KDV, C_WFV, C_LIMV = 0, 3, 6, 9, 12, 15
C_KATT, C_KPW, C_KIW, C_KDW, C_WFW, C_LIMW = 18, 21, 24, 27, 30, 33
C_VMAX, C_TANTILT, C_AW, C_ACC = 36, 39, 40, 41
N_CP = 43
# Offsets in ``xc``.
X_STARTED, X_IV, X_IW, X_VPREV, X_DV, X_WPREV, X_DW, X_UPREV = 0, 1, 4, 7, 10, 13, 16, 19
N_XC = 23
# The thrust vector keeps at least this fraction of m g upward.
MIN_VERTICAL = 0.1
# Scratch ``work`` offsets: e_v (3), e_w (3), thrust vector (3), R_d (9), clip signs (4).
_W_EV, _W_EW, _W_F, _W_RD, _W_SAT = 0, 3, 6, 9, 18


@jit
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@jit
def _sqrt_controller(e: float, k: float, a: float) -> float:
    """Velocity set-point for the error ``e`` (ArduPilot's ``sqrt_controller``): ``k e``
    while ``|e| <= a / k^2``, beyond it ``sqrt(2 a (|e| - a / (2 k^2)))`` with the sign of
    ``e`` (continuous with its slope: the speed from which deceleration ``a`` stops at the
    linear range). ``a <= 0``: linear."""
    if a <= 0.0 or k <= 0.0:
        return k * e
    linear = a / (k * k)
    if abs(e) <= linear:
        return k * e
    return math.copysign(math.sqrt(2.0 * a * (abs(e) - 0.5 * linear)), e)


@jit_inline
def _re(R: np.ndarray, work: np.ndarray, i: int, j: int) -> float:
    """Entry (i, j) of R^T R_d, R_d row-major in ``work`` from ``_W_RD``."""
    return R[0, i] * work[_W_RD + j] + R[1, i] * work[_W_RD + 3 + j] + R[2, i] * work[_W_RD + 6 + j]


@jit_inline
def _bound(xc: np.ndarray, k: int, limit: float, gain: float) -> None:
    """|gain xc[k]| <= limit."""
    if gain > 0.0 and abs(gain * xc[k]) > limit:
        xc[k] = math.copysign(limit / gain, xc[k])


@jit_inline
def pid_update(
    h: float,
    x: np.ndarray,
    R: np.ndarray,
    psi: float,
    ref: np.ndarray,
    Pc: np.ndarray,
    cp: np.ndarray,
    xc: np.ndarray,
    u_applied: np.ndarray,
    u_cmd: np.ndarray,
    work: np.ndarray,
) -> bool:
    """One sample of ``pid``; False when the inputs come out non-finite."""
    m, g = Pc[P_M], Pc[P_G]
    if xc[X_STARTED] == 0.0:  # derivatives start at zero
        for i in range(3):
            xc[X_VPREV + i] = x[X_VEL + i]
            xc[X_WPREV + i] = x[X_OMEGA + i]
        xc[X_STARTED] = 1.0
    # clip = work[_W_SAT:]: +1: clipped at the upper limit, -1: at the lower
    for i in range(4):
        work[_W_SAT + i] = _sign(xc[X_UPREV + i] - u_applied[i])
    # position P (square-root beyond its linear range, the horizontal error as a vector)
    # with feed-forward, the velocity set-point limited (horizontal speed, vertical
    # speed); velocity PID (derivative of the measurement), feed-forward
    ex, ey = ref[0] - x[0], ref[1] - x[1]
    e_h = math.sqrt(ex * ex + ey * ey)
    k_h = cp[C_KPOS] if e_h == 0.0 else _sqrt_controller(e_h, cp[C_KPOS], cp[C_ACC]) / e_h
    work[_W_EV] = ref[4] + k_h * ex  # the set-point, for now
    work[_W_EV + 1] = ref[5] + k_h * ey
    work[_W_EV + 2] = ref[6] + _sqrt_controller(ref[2] - x[2], cp[C_KPOS + 2], cp[C_ACC + 1])
    speed = math.sqrt(work[_W_EV] * work[_W_EV] + work[_W_EV + 1] * work[_W_EV + 1])
    if speed > cp[C_VMAX]:
        work[_W_EV] *= cp[C_VMAX] / speed
        work[_W_EV + 1] *= cp[C_VMAX] / speed
    work[_W_EV + 2] = min(max(work[_W_EV + 2], -cp[C_VMAX + 2]), cp[C_VMAX + 2])
    for i in range(3):
        xc[X_DV + i] = (xc[X_DV + i] + cp[C_WFV + i] * (x[X_VEL + i] - xc[X_VPREV + i])) / (
            1.0 + cp[C_WFV + i] * h
        )
        xc[X_VPREV + i] = x[X_VEL + i]
        work[_W_EV + i] -= x[X_VEL + i]
        a = (
            ref[8 + i]
            + cp[C_KPV + i] * work[_W_EV + i]
            + cp[C_KIV + i] * xc[X_IV + i]
            - cp[C_KDV + i] * xc[X_DV + i]
        )
        work[_W_F + i] = -m * a  # thrust vector F = m (g e_z - a), NED, along body z
    fx, fy, fz = work[_W_F], work[_W_F + 1], work[_W_F + 2] + m * g
    vertical_limited = fz < MIN_VERTICAL * m * g
    if vertical_limited:
        fz = MIN_VERTICAL * m * g
    horizontal = math.sqrt(fx * fx + fy * fy)
    tilt_limited = horizontal > fz * cp[C_TANTILT]
    if tilt_limited:
        s = fz * cp[C_TANTILT] / horizontal
        fx *= s
        fy *= s
    T = fx * R[0, 2] + fy * R[1, 2] + fz * R[2, 2]  # on the current body z axis
    # desired attitude: body z along F, heading psi_d (PX4's thrust-to-attitude)
    norm = math.sqrt(fx * fx + fy * fy + fz * fz)
    # R_d = work[_W_RD:], row-major, columns b1, b2, b3
    b3x, b3y, b3z = fx / norm, fy / norm, fz / norm
    cy, sy = _trig.cos(ref[3]), _trig.sin(ref[3])
    b1x, b1y, b1z = cy * b3z, sy * b3z, -sy * b3y - cy * b3x  # y_C x b3, y_C = [-sy, cy, 0]
    n1 = math.sqrt(b1x * b1x + b1y * b1y + b1z * b1z)
    b1x, b1y, b1z = b1x / n1, b1y / n1, b1z / n1
    work[_W_RD], work[_W_RD + 3], work[_W_RD + 6] = b1x, b1y, b1z
    work[_W_RD + 1], work[_W_RD + 4], work[_W_RD + 7] = (
        b3y * b1z - b3z * b1y,
        b3z * b1x - b3x * b1z,
        b3x * b1y - b3y * b1x,
    )
    work[_W_RD + 2], work[_W_RD + 5], work[_W_RD + 8] = b3x, b3y, b3z
    # attitude error: 2 q_e (vector part, q_e0 >= 0) of R_e = R^T R_d, body frame,
    # = vee(R_e - R_e^T) / sqrt(1 + tr R_e)
    tr = _re(R, work, 0, 0) + _re(R, work, 1, 1) + _re(R, work, 2, 2)
    scale = 1.0 / math.sqrt(max(1.0 + tr, 1e-9))
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        e_att = (_re(R, work, k, j) - _re(R, work, j, k)) * scale
        w_sp = cp[C_KATT + i] * e_att + ref[7] * R[2, i]  # + heading-rate feed-forward
        xc[X_DW + i] = (xc[X_DW + i] + cp[C_WFW + i] * (x[X_OMEGA + i] - xc[X_WPREV + i])) / (
            1.0 + cp[C_WFW + i] * h
        )
        xc[X_WPREV + i] = x[X_OMEGA + i]
        work[_W_EW + i] = w_sp - x[X_OMEGA + i]
    alpha0 = cp[C_KPW] * work[_W_EW] + cp[C_KIW] * xc[X_IW] - cp[C_KDW] * xc[X_DW]
    alpha1 = (
        cp[C_KPW + 1] * work[_W_EW + 1]
        + cp[C_KIW + 1] * xc[X_IW + 1]
        - cp[C_KDW + 1] * xc[X_DW + 1]
    )
    alpha2 = (
        cp[C_KPW + 2] * work[_W_EW + 2]
        + cp[C_KIW + 2] * xc[X_IW + 2]
        - cp[C_KDW + 2] * xc[X_DW + 2]
    )
    u_cmd[0], u_cmd[1], u_cmd[2], u_cmd[3] = inverse_aero_s(
        Pc, T, Pc[P_IXX] * alpha0, Pc[P_IYY] * alpha1, Pc[P_IZZ] * alpha2
    )
    for i in range(4):
        if not math.isfinite(u_cmd[i]):
            return False
        xc[X_UPREV + i] = u_cmd[i]
    # integrators: conditional integration, then the limits of the integral terms
    aw = cp[C_AW] != 0.0
    hold_xy = aw and (work[_W_SAT] != 0.0 or work[_W_SAT + 1] != 0.0 or tilt_limited)
    # d theta_M / d I_vz has the sign of -S_TM1; d b1s / d I_p of S_L1; and so on
    hold_z = aw and (
        vertical_limited or work[_W_SAT + 2] * -_sign(Pc[S_TM1]) * work[_W_EV + 2] > 0.0
    )
    hold_w0 = aw and work[_W_SAT + 1] * _sign(Pc[S_L1]) * work[_W_EW] > 0.0
    hold_w1 = aw and work[_W_SAT] * _sign(Pc[S_M1]) * work[_W_EW + 1] > 0.0
    hold_w2 = aw and work[_W_SAT + 3] * _sign(Pc[S_N2] * Pc[S_TT1]) * work[_W_EW + 2] > 0.0
    for i in range(3):
        if not (hold_z if i == 2 else hold_xy):
            xc[X_IV + i] += h * work[_W_EV + i]
        held = hold_w0 if i == 0 else (hold_w1 if i == 1 else hold_w2)
        if not held:
            xc[X_IW + i] += h * work[_W_EW + i]
        if aw:
            _bound(xc, X_IV + i, cp[C_LIMV + i], cp[C_KIV + i])
            _bound(xc, X_IW + i, cp[C_LIMW + i], cp[C_KIW + i])
    return True


# ---------------------------------------------------------------------------
# Build (Python)


def pid_parameters(tuning: PidTuning) -> np.ndarray:
    """The parameter vector ``cp`` of ``tuning``."""
    t = tuning
    cp = np.zeros(N_CP)
    for offset, xy, z in (
        (C_KPOS, t.position_p_xy, t.position_p_z),
        (C_KPV, t.velocity_p_xy, t.velocity_p_z),
        (C_KIV, t.velocity_i_xy, t.velocity_i_z),
        (C_KDV, t.velocity_d_xy, t.velocity_d_z),
        (C_WFV, t.velocity_cutoff_xy, t.velocity_cutoff_z),
        (C_LIMV, t.velocity_i_limit_xy, t.velocity_i_limit_z),
        (C_KATT, t.attitude_p_rp, t.attitude_p_yaw),
        (C_KPW, t.rate_p_rp, t.rate_p_yaw),
        (C_KIW, t.rate_i_rp, t.rate_i_yaw),
        (C_KDW, t.rate_d_rp, t.rate_d_yaw),
        (C_WFW, t.rate_cutoff_rp, t.rate_cutoff_yaw),
        (C_VMAX, t.max_speed_xy, t.max_speed_z),
    ):
        cp[offset : offset + 3] = (xy, xy, z)
    cp[C_LIMW : C_LIMW + 3] = (t.rate_i_limit_roll, t.rate_i_limit_pitch, t.rate_i_limit_yaw)
    cp[C_TANTILT] = math.tan(t.max_tilt)
    cp[C_AW] = 1.0 if t.anti_windup == "clamping" else 0.0
    cp[C_ACC : C_ACC + 2] = (t.position_accel_xy, t.position_accel_z)
    return cp


def pid_build(setup: ControllerSetup) -> ControllerData:
    """Parameters and initial state of ``pid`` from its tuning file (sampled mode only)."""
    from heliafc.control.controllers.pid_design import PidTuning
    from heliafc.control.controllers.tuning import load_tuning, tuning_path

    if setup.control_period is None:
        raise ValueError("controller 'pid' has no continuous form: give a control_rate")
    data = load_tuning(setup.config, "pid", PidTuning.field_names())
    tuning = PidTuning.from_mapping(data, str(tuning_path(setup.config, "pid")))
    xc = np.zeros(N_XC)
    xc[X_UPREV : X_UPREV + 4] = setup.hover_inputs
    return ControllerData(pid_parameters(tuning), xc, setup.hover_inputs.copy())


def main(argv: list[str] | None = None) -> int:
    """``python -m heliafc.control.controllers.pid``: write the tuning, print or record the
    design report."""
    from heliafc.control.controllers import pid_design, pid_report
    from heliafc.control.controllers.tuning import tuning_cli

    prog = "python -m heliafc.control.controllers.pid"
    return tuning_cli(
        "pid", prog, pid_design.write_tuning, pid_report.design_report, argv, pid_report.record
    )


if __name__ == "__main__":
    sys.exit(main())
