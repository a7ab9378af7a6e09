"""Hover trim of the truth and design models.

:func:`hover_trim` finds the inputs (and, for the truth model, the roll and pitch)
that hold the helicopter at rest; :func:`trim_table` formats the trim of every
model for docs/model.md ("Hover trim"); :func:`rotor_code` maps a rotor model
name to the plant's code.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (3), (6)-(12), (30), (31).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from heliafc.model.inverse_aero import inverse_aero
from heliafc.model.layout import P_G, P_M, pack_params
from heliafc.model.plant import (
    ROTOR_BEMT,
    ROTOR_LINEAR,
    ROTOR_PRINTED,
    design_loads,
    rotor_loads,
    truth_wrench,
)
from heliafc.model.rigid_body import euler_to_quat, quat_to_rot
from heliafc.params import Helicopter

__all__ = ["TRIM_TOLERANCE", "Trim", "TrimError", "hover_trim", "rotor_code"]

#: Largest force or moment residual of a trim accepted, as a fraction of the weight m g.
TRIM_TOLERANCE = 1e-9


class TrimError(ValueError):
    """The truth model has no hover trim near the design model's (the solver failed)."""


_ROTOR_CODES = {"bemt": ROTOR_BEMT, "printed": ROTOR_PRINTED, "linear": ROTOR_LINEAR}


def rotor_code(rotor: str) -> int:
    """Plant code of a rotor model name.

    Parameters
    ----------
    rotor : {"bemt", "printed", "linear"}
        Rotor model of the truth plant (docs/model.md, "Rotor thrust, Eq. (7)").

    Returns
    -------
    int
        ``ROTOR_BEMT``, ``ROTOR_PRINTED`` or ``ROTOR_LINEAR`` of :mod:`heliafc.model.plant`.

    Raises
    ------
    ValueError
        For any other name; the message lists the allowed ones.
    """
    try:
        return _ROTOR_CODES[rotor]
    except KeyError:
        raise ValueError(
            f"unknown rotor model {rotor!r} (allowed: bemt, printed, linear)"
        ) from None


@dataclass(frozen=True)
class Trim:
    """Hover trim of one model.

    Attributes
    ----------
    inputs : tuple of float
        (a1s, b1s, theta_M, theta_T), rad.
    phi, theta : float
        Roll and pitch, rad (0 for the design model, which hovers level).
    T_M, Q_M, T_T, Q_T : float
        Main and tail rotor thrust (N) and torque (N m) at the trim.
    force_residual, moment_residual : float
        Largest remaining force (N) and moment (N m) imbalance.
    """

    inputs: tuple[float, float, float, float]
    phi: float
    theta: float
    T_M: float
    Q_M: float
    T_T: float
    Q_T: float
    force_residual: float
    moment_residual: float


def _hover_residual(P: np.ndarray, rotor: int, z: np.ndarray, psi: float) -> np.ndarray:
    u = np.ascontiguousarray(z[:4])
    q = np.zeros(4)
    R = np.zeros((3, 3))
    euler_to_quat(float(z[4]), float(z[5]), psi, q)
    quat_to_rot(q, R)
    TM, QM, TT, QT = rotor_loads(P, rotor, u, np.zeros(3), np.zeros(3))
    w = np.zeros(6)
    truth_wrench(P, u, TM, QM, TT, QT, w)
    weight_body = R.T @ np.array([0.0, 0.0, P[P_M] * P[P_G]])
    return np.concatenate([w[:3] + weight_body, w[3:]])


def hover_trim(h: Helicopter, plant: str = "full", rotor: str = "bemt", psi: float = 0.0) -> Trim:
    """Inputs and attitude that hold the helicopter at rest.

    Parameters
    ----------
    h : Helicopter
        Parameters (Table 1, Sec. V).
    plant : {"full", "design"}
        ``"design"``: the design model (12), (30) hovers level with T_M^s = m g
        and L^s = M^s = N^s = 0, inverted by Eq. (31) (the inputs an ``hinf`` or
        ``afc_hinf`` run holds before its first control sample). ``"full"``: the truth model
        (3), (6)-(10) with the chosen rotor model; the six force and moment
        balances are solved for (a1s, b1s, theta_M, theta_T, phi, theta) by
        Powell's hybrid method, started from the design model's inputs.
    rotor : {"bemt", "printed", "linear"}
        Rotor model of the truth plant (ignored for ``plant="design"``).
    psi : float
        Heading, rad.

    Returns
    -------
    Trim

    Raises
    ------
    ValueError
        For an unknown ``plant`` or ``rotor``.
    """
    P = pack_params(h)
    mg = P[P_M] * P[P_G]
    u = np.zeros(4)
    inverse_aero(P, mg, 0.0, 0.0, 0.0, u)
    if plant == "design":
        loads = np.zeros(4)
        design_loads(P, u, loads)
        res_f = float(abs(loads[0] - mg))
        res_m = float(np.max(np.abs(loads[1:])))
        QM = h.simplified_aero.S_QM1 * u[2] + h.simplified_aero.S_QM2
        QT = h.simplified_aero.S_QT1 * u[3] + h.simplified_aero.S_QT2
        TT = h.simplified_aero.S_TT1 * u[3] + h.simplified_aero.S_TT2
        inputs = (float(u[0]), float(u[1]), float(u[2]), float(u[3]))
        return Trim(inputs, 0.0, 0.0, float(loads[0]), QM, TT, QT, res_f, res_m)
    if plant != "full":
        raise ValueError(f"unknown plant {plant!r} (allowed: full, design)")
    code = rotor_code(rotor)
    z0 = np.concatenate([u, [0.0, 0.0]])
    if code == ROTOR_BEMT:
        z0[2] = 0.1  # the BEMT hovers near 0.1 rad (docs/model.md, "Hover trim")
    sol = root(lambda z: _hover_residual(P, code, z, psi), z0, method="hybr", tol=1e-14)
    z = sol.x
    r = _hover_residual(P, code, z, psi)
    # The residual decides (with tol=1e-14 the solver may report no further progress at a
    # solution); a "trim" with an input or angle beyond 90 degrees is no hover trim either.
    if not np.all(np.abs(r) <= TRIM_TOLERANCE * mg) or not np.all(np.abs(z) < np.pi / 2):
        reason = " ".join(str(sol.message).split())
        raise TrimError(
            f"no hover trim of the {rotor} rotor model: largest residual "
            f"{float(np.max(np.abs(r))):.3g} N or N m, inputs and angles {np.round(z, 3).tolist()} rad "
            f"(solver: {reason})"
        )
    zu = np.ascontiguousarray(z[:4])
    TM, QM, TT, QT = rotor_loads(P, code, zu, np.zeros(3), np.zeros(3))
    return Trim(
        (float(z[0]), float(z[1]), float(z[2]), float(z[3])),
        float(z[4]),
        float(z[5]),
        TM,
        QM,
        TT,
        QT,
        float(np.max(np.abs(r[:3]))),
        float(np.max(np.abs(r[3:]))),
    )


def trim_table(h: Helicopter) -> str:
    """Markdown table of the hover trim of the design model and of the truth model
    with each rotor model (the "hover trim" block of docs/model.md)."""
    rows = [
        "| model | a1s rad | b1s rad | theta_M rad | theta_T rad | phi rad | theta rad "
        "| T_M N | Q_M N m | T_T N | residual F N | residual M N m |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, plant, rotor in (
        ("design (12), (30)", "design", "linear"),
        ("full, bemt", "full", "bemt"),
        ("full, printed", "full", "printed"),
        ("full, linear", "full", "linear"),
    ):
        t = hover_trim(h, plant, rotor)
        vals = [*t.inputs, t.phi, t.theta]
        rows.append(
            f"| {label} | "
            + " | ".join(f"{v:+.5f}" for v in vals)
            + f" | {t.T_M:.3f} | {t.Q_M:.3f} | {t.T_T:.3f} "
            f"| {t.force_residual:.1e} | {t.moment_residual:.1e} |"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    from heliafc.params import load_helicopter

    print(trim_table(load_helicopter("paper")))
