"""``hinf_i``: H-infinity state feedback with integral action on the position and yaw errors.

The baseline that asks whether acceleration feedback is more than an
integrator: the law of ``hinf`` (Eq. 19, 31 with the dynamic extension 14)
with ``v = K x + K_I zeta``, ``zeta`` the integrals of the position error
e1 (3) and of the yaw error e2 (1), and ``[K_I, K]`` from LMI (55) on the
augmented channels (:mod:`heliafc.control.hinf_integral`, docs/baselines.md).

State ``xc`` = [T_M, T_M', zeta_pos (3), zeta_yaw]; the integrals advance by
forward Euler over each sample, ``zeta += h e`` with the error measured at
the sample (the error is not constant over the sample, so no exact form
exists). Anti-windup (tuning ``anti_windup = "conditional"``, runs with the
limits of Eq. 75 only): the position integrals are frozen at a sample whose
command puts a1s, b1s or theta_M at or beyond its limit, the yaw integral
when theta_T is.

Parameters ``cp``: [0, 0, K (3 x 12, row-major), K2 (1 x 2), K_I pos (3 x 3,
row-major), k_I yaw, anti-windup flag]; K and K2 at the offsets that
:func:`heliafc.control.controllers.hinf.fl_law` reads.

The gains are data (``data/tunings/hinf_i.toml``), written by
``python -m heliafc.control.controllers.hinf_i_tuning --write``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from heliafc._jit import jit_inline
from heliafc.control.controllers.hinf import (
    C_K1,
    C_K2,
    fl_law,
    put_inputs,
    thrust_update,
    trig,
)
from heliafc.control.controllers.interface import ControllerData, ControllerSetup
from heliafc.control.controllers.tuning import load_tuning, tuning_path
from heliafc.control.feedback_linearization import wrap_angle
from heliafc.model.layout import P_LIM_HI, P_LIM_LO
from heliafc.model.rigid_body import rot_tuple

__all__ = [
    "ANTI_WINDUP",
    "design_report",
    "hinf_i_build",
    "hinf_i_update",
    "read_tuning",
]

NAME = "hinf_i"
#: Allowed values of the tuning's ``anti_windup``.
ANTI_WINDUP = ("conditional", "none")
_REQUIRED = ("position_gain", "yaw_gain", "anti_windup")

# Offsets in ``cp`` after the K1, K2 of fl_law.
C_KIP, C_KIY, C_AW = C_K2 + 2, C_K2 + 11, C_K2 + 12
_N_CP = C_AW + 1


@jit_inline
def _at_limit(Pc: np.ndarray, u: np.ndarray, i: int) -> bool:
    return u[i] <= Pc[P_LIM_LO + i] or u[i] >= Pc[P_LIM_HI + i]


@jit_inline
def _integral_term(cp: np.ndarray, i: int, xc: np.ndarray) -> float:
    """Row ``i`` of K_I pos zeta_pos."""
    s = 0.0
    for j in range(3):
        s += cp[C_KIP + 3 * i + j] * xc[2 + j]
    return s


@jit_inline
def hinf_i_update(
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
    """One sample of ``hinf_i``: v = K x + K_I zeta, then zeta += h e; False when (19) is
    singular."""
    vt0 = _integral_term(cp, 0, xc)
    vt1 = _integral_term(cp, 1, xc)
    vt2 = _integral_term(cp, 2, xc)
    vt3 = cp[C_KIY] * xc[5]
    sph, cph, cth, tth = trig(phi, theta)
    solved, TMdd, u, _ = fl_law(
        Pc, x, rot_tuple(R), sph, cph, cth, tth, psi, xc[0], xc[1], vt0, vt1, vt2, vt3, ref, cp
    )
    if not solved or not put_inputs(u, u_cmd):
        return False
    thrust_update(h, TMdd, xc)
    freeze_pos = freeze_yaw = False
    if cp[C_AW] != 0.0:  # conditional integration
        freeze_pos = _at_limit(Pc, u_cmd, 0) or _at_limit(Pc, u_cmd, 1) or _at_limit(Pc, u_cmd, 2)
        freeze_yaw = _at_limit(Pc, u_cmd, 3)
    if not freeze_pos:
        for i in range(3):
            xc[2 + i] += h * (x[i] - ref[i])  # forward Euler of zeta' = e1
    if not freeze_yaw:
        xc[5] += h * wrap_angle(psi - ref[3])  # zeta' = e2
    return True


# ---------------------------------------------------------------------------
# Tuning (Python)


def _gain(data: dict[str, Any], key: str, n: int, path: Path) -> np.ndarray:
    v = data[key]
    if not isinstance(v, list) or len(v) != n or not all(isinstance(a, int | float) for a in v):
        raise ValueError(f"{path}: field '{key}' must be a list of {n} numbers")
    return np.asarray(v, dtype=float)


def read_tuning(data: dict[str, Any], path: Path) -> tuple[np.ndarray, np.ndarray, str]:
    """(position per-axis gain (5), yaw gain (3), anti_windup) of a tuning's values."""
    kp = _gain(data, "position_gain", 5, path)
    ky = _gain(data, "yaw_gain", 3, path)
    aw = data["anti_windup"]
    if aw not in ANTI_WINDUP:
        raise ValueError(f"{path}: field 'anti_windup' must be one of {', '.join(ANTI_WINDUP)}")
    return kp, ky, str(aw)


def hinf_i_build(setup: ControllerSetup) -> ControllerData:
    """Parameters and initial state of ``hinf_i`` from its tuning file."""
    cfg = setup.config
    data = load_tuning(cfg, NAME, required=_REQUIRED)
    kp, ky, aw = read_tuning(data, tuning_path(cfg, NAME))
    eye = np.eye(3)
    cp = np.zeros(_N_CP)
    cp[C_K1 : C_K1 + 36] = np.kron(kp[1:].reshape(1, 4), eye).ravel()  # [e1, e1', e3, e4]
    cp[C_K2 : C_K2 + 2] = ky[1:]
    cp[C_KIP : C_KIP + 9] = (kp[0] * eye).ravel()
    cp[C_KIY] = ky[0]
    cp[C_AW] = 1.0 if (aw == "conditional" and cfg.saturate) else 0.0
    xc = np.zeros(6)
    xc[0] = setup.design.body.m * setup.design.g  # T_M starts at the design hover thrust
    return ControllerData(cp, xc, setup.hover_inputs.copy())


def design_report() -> str:
    """Markdown report of the shipped tuning (:mod:`heliafc.control.controllers.hinf_i_tuning`)."""
    from heliafc.control.controllers.hinf_i_tuning import design_report as report

    return report()
