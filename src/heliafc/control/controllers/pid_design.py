"""Design of ``pid``: the cascade's gains from loop bandwidths in stated ratios, scaled so
that the nominal linearized loop meets the fairness rule; the tuning file (docs/baselines.md,
"pid: cascaded PID").

Small-angle hover model of the design plant (Eq. 12, 30 with the inverse
aerodynamics 31, which make the commanded thrust and moments exact): per
horizontal axis ``x' = v, v' = g tau, tau'' = alpha`` (``tau`` the tilt toward
the axis, ``alpha`` the normalized angular acceleration the moments give),
vertically ``z'' = a``, in yaw ``psi'' = alpha_psi``. The cascade closes around
them (:func:`horizontal_matrix`, :func:`vertical_matrix`, :func:`yaw_matrix`):

- position P ``v_sp = Kp_pos e_p``; velocity PID ``a = Kp_v e_v + Ki_v int e_v -
  Kd_v d(v)/dt`` (derivative of the measurement through ``wf s / (s + wf)``);
- attitude P ``w_sp = K_att e_att``; rate PID ``alpha = Kp_r e_w + Ki_r int e_w -
  Kd_r d(w)/dt``.

Loop rule (each loop designed with its inner loop ideal, bandwidths in fixed
ratios): ``Kp = omega`` of its loop, ``Ki = omega^2 / INTEGRAL_RATIO``, ``Kd =
DERIVATIVE_GAIN``, ``wf = FILTER_RATIO omega``; the velocity loop
``VELOCITY_FACTOR`` times the position loop, the attitude loop ``ATTITUDE_FACTOR``
times the velocity loop, the rate loop ``RATE_FACTOR`` times the attitude loop
(yaw: the rate loop ``RATE_FACTOR`` times the heading loop). The loops are chains
of integrators, so the closed-loop poles scale with one common factor: it is set
per channel (horizontal, vertical, yaw) so that the slowest pole's magnitude is the
paper's bandwidth (:func:`~heliafc.control.controllers.tuning.paper_bandwidths`).

References
----------
PX4 Autopilot, multicopter position and attitude controllers (mc_pos_control,
mc_att_control, mc_rate_control); Astrom and Hagglund, "Advanced PID control",
ISA 2006 (derivative on the measurement, anti-windup by conditional integration).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ANTI_WINDUP",
    "ATTITUDE_FACTOR",
    "DERIVATIVE_GAIN",
    "FILTER_RATIO",
    "INTEGRAL_RATIO",
    "MAX_TILT",
    "POSITION_ACCEL",
    "PidTuning",
    "RATE_FACTOR",
    "VELOCITY_FACTOR",
    "design_tuning",
    "horizontal_matrix",
    "poles",
    "tuning_text",
    "vertical_matrix",
    "write_tuning",
    "yaw_matrix",
]

#: Bandwidth ratios of the loops: velocity / position, attitude / velocity, rate / attitude.
#: The rate loop only 2 times the attitude loop: at 3 (roll/pitch rate loop ~212 rad/s)
#: the truth model's rotor, whose moments the design model takes as instantaneous,
#: diverges on the `linear` and `printed` rotors, whose moment gain is the design's.
VELOCITY_FACTOR, ATTITUDE_FACTOR, RATE_FACTOR = 3.0, 3.0, 2.0
#: A PI zero a quarter of the loop's bandwidth: Ki = omega^2 / INTEGRAL_RATIO.
INTEGRAL_RATIO = 4.0
#: Derivative gain (dimensionless: the fraction of the measured acceleration fed back).
DERIVATIVE_GAIN = 0.0
#: Cutoff of the derivative filter over the loop's bandwidth.
FILTER_RATIO = 4.0
#: Set-point limits, PX4's defaults: tilt of the thrust vector (45 deg), horizontal speed
#: (12 m/s), vertical speed (3 m/s, PX4's climb limit, here both ways). No body-rate
#: limit: PX4's 220 deg/s holds the attitude loop back against the faster loops the
#: fairness rule asks for, and the design plant then limit-cycles after a 1 m step.
MAX_TILT = math.radians(45.0)
MAX_SPEED_XY, MAX_SPEED_Z = 12.0, 3.0
#: Deceleration of the square-root position law, as a fraction of what the set-point
#: limits allow (horizontal: g tan(max tilt); vertical: (1 - MIN_VERTICAL) g, the
#: downward acceleration at the least thrust the law commands); the rest is the
#: velocity loop's margin to track it.
POSITION_ACCEL = 0.5
#: Anti-windup modes: clamping (conditional integration and integrator limits), none.
ANTI_WINDUP = ("clamping", "none")


@dataclass(frozen=True)
class PidTuning:
    """The numbers of a ``pid`` tuning file (per channel: ``xy`` horizontal, ``z``
    vertical, ``rp`` roll and pitch, ``yaw``).

    Integrator limits bound the integral term's contribution: m/s^2 (velocity),
    rad/s^2 (rates).
    """

    position_p_xy: float
    position_p_z: float
    velocity_p_xy: float
    velocity_i_xy: float
    velocity_d_xy: float
    velocity_cutoff_xy: float
    velocity_p_z: float
    velocity_i_z: float
    velocity_d_z: float
    velocity_cutoff_z: float
    attitude_p_rp: float
    attitude_p_yaw: float
    rate_p_rp: float
    rate_i_rp: float
    rate_d_rp: float
    rate_cutoff_rp: float
    rate_p_yaw: float
    rate_i_yaw: float
    rate_d_yaw: float
    rate_cutoff_yaw: float
    velocity_i_limit_xy: float
    velocity_i_limit_z: float
    rate_i_limit_roll: float
    rate_i_limit_pitch: float
    rate_i_limit_yaw: float
    max_speed_xy: float
    max_speed_z: float
    max_tilt: float
    position_accel_xy: float
    position_accel_z: float
    anti_windup: str = "clamping"

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "anti_windup":
                continue
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
                raise ValueError(f"field '{f.name}' must be a finite number >= 0, got {value!r}")
        if not 0.0 < self.max_tilt < math.pi / 2:
            raise ValueError(f"field 'max_tilt' must lie in (0, pi/2), got {self.max_tilt!r}")
        if self.anti_windup not in ANTI_WINDUP:
            raise ValueError(
                f"field 'anti_windup' must be one of {', '.join(ANTI_WINDUP)}, "
                f"got {self.anti_windup!r}"
            )

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The fields a tuning file must have."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str) -> PidTuning:
        """From a loaded tuning file; ValueError naming ``source`` and the field."""
        unknown = sorted(set(data) - set(cls.field_names()))
        if unknown:
            raise ValueError(f"{source}: field '{unknown[0]}' is not a pid tuning field")
        try:
            return cls(**{name: data[name] for name in cls.field_names()})
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{source}: {exc}") from None


def _pid(omega: float) -> tuple[float, float, float, float]:
    """(Kp, Ki, Kd, cutoff) of a PID loop of bandwidth ``omega``."""
    return omega, omega**2 / INTEGRAL_RATIO, DERIVATIVE_GAIN, FILTER_RATIO * omega


def _horizontal_gains(scale: float) -> dict[str, float]:
    wv = VELOCITY_FACTOR * scale
    wa = ATTITUDE_FACTOR * wv
    vp, vi, vd, vf = _pid(wv)
    rp, ri, rd, rf = _pid(RATE_FACTOR * wa)
    return {
        "position_p_xy": scale,
        "velocity_p_xy": vp,
        "velocity_i_xy": vi,
        "velocity_d_xy": vd,
        "velocity_cutoff_xy": vf,
        "attitude_p_rp": wa,
        "rate_p_rp": rp,
        "rate_i_rp": ri,
        "rate_d_rp": rd,
        "rate_cutoff_rp": rf,
    }


def _vertical_gains(scale: float) -> dict[str, float]:
    vp, vi, vd, vf = _pid(VELOCITY_FACTOR * scale)
    return {
        "position_p_z": scale,
        "velocity_p_z": vp,
        "velocity_i_z": vi,
        "velocity_d_z": vd,
        "velocity_cutoff_z": vf,
    }


def _yaw_gains(scale: float) -> dict[str, float]:
    rp, ri, rd, rf = _pid(RATE_FACTOR * scale)
    return {
        "attitude_p_yaw": scale,
        "rate_p_yaw": rp,
        "rate_i_yaw": ri,
        "rate_d_yaw": rd,
        "rate_cutoff_yaw": rf,
    }


def horizontal_matrix(t: PidTuning, g: float) -> np.ndarray:
    """Closed loop of one horizontal axis at hover, state [x, v, tau, w, I_v, I_w, xi_v,
    xi_w]: ``x' = v, v' = g tau, tau' = w, w' = alpha`` with the cascade."""
    A = np.zeros((8, 8))
    E = np.eye(8)
    e_v = -t.position_p_xy * E[0] - E[1]  # v_sp - v, v_sp = -Kp_pos x
    d_v = t.velocity_cutoff_xy * (E[1] - E[6])  # the filtered derivative of v
    a = t.velocity_p_xy * e_v + t.velocity_i_xy * E[4] - t.velocity_d_xy * d_v
    e_w = t.attitude_p_rp * (a / g - E[2]) - E[3]  # w_sp - w, w_sp = K_att (a / g - tau)
    d_w = t.rate_cutoff_rp * (E[3] - E[7])
    A[0, 1] = 1.0
    A[1, 2] = g
    A[2, 3] = 1.0
    A[3] = t.rate_p_rp * e_w + t.rate_i_rp * E[5] - t.rate_d_rp * d_w
    A[4] = e_v
    A[5] = e_w
    A[6] = d_v
    A[7] = d_w
    return A


def _cascade_matrix(p: float, kp: float, ki: float, kd: float, cutoff: float) -> np.ndarray:
    """Closed loop of a double integrator under a P outer loop and a filtered PID inner loop,
    state [y, y', integral, derivative filter]: ``y'' = kp e + ki I - kd d`` with
    ``e = -p y - y'`` and ``d = cutoff (y' - xi)``."""
    E = np.eye(4)
    e = -p * E[0] - E[1]
    d = cutoff * (E[1] - E[3])
    A = np.zeros((4, 4))
    A[0, 1] = 1.0
    A[1] = kp * e + ki * E[2] - kd * d
    A[2] = e
    A[3] = d
    return A


def vertical_matrix(t: PidTuning) -> np.ndarray:
    """Closed loop of the vertical axis at hover, state [z, w, I_w, xi_w]: ``z'' = a``."""
    return _cascade_matrix(
        t.position_p_z, t.velocity_p_z, t.velocity_i_z, t.velocity_d_z, t.velocity_cutoff_z
    )


def yaw_matrix(t: PidTuning) -> np.ndarray:
    """Closed loop of yaw at hover, state [psi, r, I_r, xi_r]: ``psi'' = alpha_psi``."""
    return _cascade_matrix(
        t.attitude_p_yaw, t.rate_p_yaw, t.rate_i_yaw, t.rate_d_yaw, t.rate_cutoff_yaw
    )


def poles(t: PidTuning, g: float) -> dict[str, np.ndarray]:
    """Closed-loop poles of the three channels, sorted by magnitude."""
    out = {}
    for name, A in (
        ("horizontal", horizontal_matrix(t, g)),
        ("vertical", vertical_matrix(t)),
        ("yaw", yaw_matrix(t)),
    ):
        p = np.linalg.eigvals(A)
        out[name] = p[np.argsort(np.abs(p))]
    return out


def design_tuning() -> PidTuning:
    """The tuning rule of the module docstring on the paper's helicopter."""
    from heliafc.control.controllers.pid import MIN_VERTICAL
    from heliafc.control.controllers.tuning import paper_bandwidths
    from heliafc.params import load_helicopter

    heli = load_helicopter("paper")
    g = heli.g
    w_pos, w_yaw = paper_bandwidths()
    # Integrator limits: the acceleration the tilt limit gives (horizontal), one g
    # (vertical), the angular acceleration the cyclic and tail limits give (Eq. 30).
    sa, b, lim = heli.simplified_aero, heli.body, heli.limits
    limits = {
        "velocity_i_limit_xy": g * math.tan(MAX_TILT),
        "velocity_i_limit_z": g,
        "rate_i_limit_roll": abs(sa.S_L1) * lim.upper[1] / b.Ixx,
        "rate_i_limit_pitch": abs(sa.S_M1) * lim.upper[0] / b.Iyy,
        "rate_i_limit_yaw": abs(sa.S_N2 * sa.S_TT1) * lim.upper[3] / b.Izz,
        "max_speed_xy": MAX_SPEED_XY,
        "max_speed_z": MAX_SPEED_Z,
        "max_tilt": MAX_TILT,
        "position_accel_xy": POSITION_ACCEL * g * math.tan(MAX_TILT),
        "position_accel_z": POSITION_ACCEL * (1.0 - MIN_VERTICAL) * g,
    }
    unit = {**_horizontal_gains(1.0), **_vertical_gains(1.0), **_yaw_gains(1.0), **limits}
    slow = {k: float(np.min(np.abs(v))) for k, v in poles(PidTuning(**unit), g).items()}
    gains = dict(unit)
    gains.update(_horizontal_gains(w_pos / slow["horizontal"]))
    gains.update(_vertical_gains(w_pos / slow["vertical"]))
    gains.update(_yaw_gains(w_yaw / slow["yaw"]))
    return PidTuning(**gains)


def _unit(name: str) -> str:
    """The unit of a tuning field, for the file's comments."""
    if name == "max_tilt":
        return "rad"
    if name.startswith("max_speed"):
        return "m/s"
    if name.startswith("position_accel"):
        return "m/s^2"
    if "limit" in name:
        return "m/s^2" if name.startswith("velocity") else "rad/s^2"
    if "cutoff" in name:
        return "rad/s"
    return {"p": "1/s", "i": "1/s^2"}.get(name.split("_")[1], "")


def tuning_text(t: PidTuning) -> str:
    """The TOML text of a tuning file (what ``--write`` ships)."""
    lines = [
        '# Tuning of the baseline `pid` (docs/baselines.md, "pid: cascaded PID"). Written by',
        "# `python -m heliafc.control.controllers.pid --write` from the paper's bandwidths;",
        "# edit a copy and name it in a scenario to change it.",
    ]
    for name, value in asdict(t).items():
        if isinstance(value, str):
            lines.append(f'{name} = "{value}"  # {" or ".join(ANTI_WINDUP)}')
        else:
            unit = _unit(name)
            lines.append(f"{name} = {float(value)!r}" + (f"  # {unit}" if unit else ""))
    return "\n".join(lines) + "\n"


def write_tuning(path: Path) -> None:
    """Write the default tuning file to ``path``."""
    from heliafc.support.files import write_text

    write_text(path, tuning_text(design_tuning()))
