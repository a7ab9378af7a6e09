"""The measured numbers of docs/rotor.md: the rotor models of Eq. (7)-(10) evaluated.

Each function returns the body of one generated block of docs/rotor.md (a
Markdown table, or a table and a short list), computed from the helicopter's
parameters with :mod:`heliafc.model.rotor`. :mod:`heliafc.experiments.reference_tables`
stamps them and writes them into the page (``make record``).

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (7)-(10), Table 1, Sec. V.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from heliafc.model.rotor import (
    BEMT,
    PRINTED,
    printed_linear_terms,
    rotor_thrust_torque,
    rotor_thrust_torque_quadrature,
    thrust_torque,
)
from heliafc.params import Helicopter, Rotor

__all__ = [
    "accuracy_table",
    "drag_table",
    "hover_table",
    "limits_table",
    "printed_checks",
]

_KINDS = ((BEMT, "BEMT"), (PRINTED, "PRINTED"))
#: cd values of the profile drag table (the small-rotor literature range).
DRAG_VALUES = (0.008, 0.01, 0.012, 0.016, 0.02, 0.024)
#: Axial velocities (m/s) of the limits table.
LIMIT_SPEEDS = (1.0, 2.0, 5.0, 10.0)


def _mg(h: Helicopter) -> float:
    return h.body.m * h.g


def _hover_collective(kind: int, h: Helicopter, lo: float = -0.5) -> float:
    """Main-rotor collective at which the thrust at Vc = 0 equals m g."""
    mr, mg = h.main_rotor, _mg(h)
    return float(brentq(lambda t: thrust_torque(kind, t, 0.0, mr)[0] - mg, lo, 0.5, xtol=1e-14))


def _no_drag(rot: Rotor) -> Rotor:
    return dataclasses.replace(rot, cd=0.0)


def _profile_torque_per_cd(rot: Rotor) -> float:
    """Profile torque of the whole rotor per unit cd, (rho/2) Omega^2 b c (R1^4 - R0^4)/4."""
    return 0.5 * rot.rho * rot.Omega**2 * rot.b * rot.c * (rot.R1**4 - rot.R0**4) / 4.0


def _rejected_torque(rot: Rotor, theta: float) -> float:
    """Main-rotor torque if the thrust's printed 1/Omega factor were also applied to the
    induced (square-root) terms of Eq. (8): the reading docs/rotor.md rejects."""
    A = 0.5 * rot.a * rot.b * rot.c * rot.Omega
    m2 = 16.0 * math.pi * rot.Omega * A

    def annulus(r: float) -> float:
        u = -A / (8.0 * math.pi) + math.sqrt(A * A + m2 * theta * r) / (8.0 * math.pi * rot.Omega)
        phi = u / (rot.Omega * r)
        section = rot.a * (theta - phi) * phi + rot.cd
        return 0.5 * rot.rho * rot.b * rot.c * (rot.Omega * r) ** 2 * section * r

    return float(quad(annulus, rot.R0, rot.R1, epsrel=1e-12)[0])


def printed_checks(h: Helicopter) -> str:
    """The printed Eq. (7)-(8) against the design constants and the derived model."""
    s, mr, tr = h.simplified_aero, h.main_rotor, h.tail_rotor
    rows = [
        "| quantity | main rotor | tail rotor |",
        "|---|---|---|",
    ]
    terms = []
    for rot in (mr, tr):
        k, o = printed_linear_terms(0.0, rot.rho, rot.Omega, rot.a, rot.b, rot.c, rot.R1, rot.R0)
        terms.append(f"{k:.2f} theta + {o:.3f} N")
    rows.append(f"| first two terms of Eq. (7), Vc = 0 | {terms[0]} | {terms[1]} |")
    rows.append(
        f"| design constants (30), Sec. V (reference) | {s.S_TM1:g} theta + {s.S_TM2:g} N "
        f"| {s.S_TT1:g} theta + {s.S_TT2:g} N |"
    )
    dev = max(
        abs(thrust_torque(PRINTED, t, 0.0, mr)[0] - (s.S_TM1 * t + s.S_TM2))
        for t in [i * 0.23 / 230 for i in range(231)]
    )
    At = 0.5 * tr.a * tr.b * tr.c * tr.Omega
    q0, q03 = _rejected_torque(mr, 0.0), _rejected_torque(mr, 0.03)
    slope = (_rejected_torque(mr, 0.04) - _rejected_torque(mr, 0.02)) / 0.02
    T0 = thrust_torque(PRINTED, 0.0, 0.0, mr)[0]
    lines = [
        f"- `PRINTED` main-rotor thrust at theta_M = 0: {T0:.4f} N.",
        f"- `PRINTED` main rotor against S_TM1 theta + S_TM2 on theta_M in [0, 0.23]: "
        f"max |dT| = {dev:.4f} N.",
        f"- `PRINTED` tail-rotor radicand clamped from theta_T = "
        f"{-At / (16 * math.pi * tr.Omega * tr.R1):.4f} rad.",
        f"- Rejected torque reading (1/Omega on the induced terms of Eq. 8), main rotor: "
        f"Q_M(0) = {q0:.4f} N m, Q_M(0.030) = {q03:.4f} N m, "
        f"dQ_M/dtheta = {slope:.2f} N m/rad.",
    ]
    return "\n".join(rows) + "\n\n" + "\n".join(lines)


def accuracy_table(h: Helicopter) -> str:
    """Largest relative difference between the closed forms and the quadrature reference,
    both rotors, theta in {1e-8, 1e-5, 0.01, ..., 0.25}, |Vc| <= 2 m/s."""
    worst = {BEMT: [0.0, 0.0], PRINTED: [0.0, 0.0]}
    thetas = [1e-8, 1e-5] + [0.25 * i / 25 for i in range(1, 26)]
    for rot in (h.main_rotor, h.tail_rotor):
        p = (rot.rho, rot.Omega, rot.a, rot.b, rot.c, rot.R1, rot.R0, rot.cd)
        for kind, _ in _KINDS:
            for t in thetas:
                for v in (-2.0, -1.0, -0.3, 0.0, 0.3, 1.0, 2.0):
                    T, Q = rotor_thrust_torque(kind, t, v, *p)
                    Tq, Qq = rotor_thrust_torque_quadrature(kind, t, v, *p)
                    if abs(Tq) > 1e-3 or t < 1e-4:  # T crosses zero in climb
                        worst[kind][0] = max(worst[kind][0], abs(T - Tq) / abs(Tq))
                    worst[kind][1] = max(worst[kind][1], abs(Q - Qq) / abs(Qq))
    rows = ["| model | thrust | torque |", "|---|---|---|"]
    rows += [f"| {label} | {worst[k][0]:.2e} | {worst[k][1]:.2e} |" for k, label in _KINDS]
    return "\n".join(rows)


def limits_table(h: Helicopter) -> str:
    """BEMT thrust near theta = 0 in axial flow: the jump at 0 and the climb dip."""
    rows = [
        "| rotor | A/(4 pi), m/s | Vc, m/s | T(0+) - T(0-), N "
        "| min T on theta in [0, 0.1], N | at theta, rad |",
        "|---|---|---|---|---|---|",
    ]
    grid = [i * 1e-4 for i in range(0, 1001)]
    for rot, name in ((h.main_rotor, "main"), (h.tail_rotor, "tail")):
        lim = 0.5 * rot.a * rot.b * rot.c * rot.Omega / (4.0 * math.pi)
        for v in LIMIT_SPEEDS:
            jump = thrust_torque(BEMT, 1e-12, v, rot)[0] - thrust_torque(BEMT, -1e-12, v, rot)[0]
            Ts = [thrust_torque(BEMT, t, v, rot)[0] for t in grid]
            tmin = grid[Ts.index(min(Ts))]
            rows.append(
                f"| {name} | {lim:.3f} | {v:.1f} | {jump:.4f} | {min(Ts):.4f} | {tmin:.4f} |"
            )
    return "\n".join(rows)


def drag_table(h: Helicopter) -> str:
    """BEMT main-rotor hover torque and figure of merit against cd, and what the design
    constants S_QM1, S_QM2 would ask of cd."""
    s, mr, mg = h.simplified_aero, h.main_rotor, _mg(h)
    th = _hover_collective(BEMT, h, lo=0.0)
    r0 = _no_drag(mr)
    Qi = thrust_torque(BEMT, th, 0.0, r0)[1]
    Qp = _profile_torque_per_cd(mr)
    Pid = mg**1.5 / math.sqrt(2.0 * mr.rho * math.pi * (mr.R1**2 - mr.R0**2))
    rows = ["| cd | Q_M at hover, N m | figure of merit |", "|---|---|---|"]
    for cd in DRAG_VALUES:
        Q = Qi + Qp * cd
        rows.append(f"| {cd:.3f} | {Q:.3f} | {Pid / (Q * mr.Omega):.3f} |")
    slopes = []
    for kind, label in _KINDS:
        q1 = thrust_torque(kind, th + 0.01, 0.0, mr)[1]
        q0 = thrust_torque(kind, th - 0.01, 0.0, mr)[1]
        slopes.append(f"{label} {(q1 - q0) / 0.02:.2f}")
    tt = np.linspace(0.0, 0.23, 231)
    slope, icpt = np.polyfit(tt, [thrust_torque(BEMT, t, 0.0, r0)[1] for t in tt], 1)
    q01 = thrust_torque(BEMT, 0.1, 0.0, r0)[1]
    th_s = (mg - s.S_TM2) / s.S_TM1
    Qs = s.S_QM1 * th_s + s.S_QM2
    gap = thrust_torque(BEMT, th, 0.0, mr)[1] - Qs
    sign = "-" if icpt < 0 else "+"
    cd_intercept = (s.S_QM2 - icpt) / Qp
    cd_at_01 = (s.S_QM1 * 0.1 + s.S_QM2 - q01) / Qp
    lines = [
        f"- BEMT main rotor at its hover collective {th:.5f} rad: induced torque {Qi:.4f} N m, "
        f"profile torque {Qp:.2f} cd N m; ideal uniform-inflow induced torque "
        f"{Pid / mr.Omega:.4f} N m (power {Pid:.1f} W).",
        f"- Design model (30) at its hover collective {th_s:.5f} rad: Q_M^s = {Qs:.4f} N m.",
        f"- dQ_M/dtheta at the BEMT hover collective, N m/rad: {', '.join(slopes)} "
        f"(S_QM1 = {s.S_QM1:g}).",
        f"- Straight-line fit of the cd = 0 BEMT torque on theta_M in [0, 0.23]: "
        f"{slope:.2f} theta {sign} {abs(icpt):.3f} N m; cd giving S_QM2: {cd_intercept:.4f}; "
        f"cd matching S_QM1 theta + S_QM2 at theta = 0.1: {cd_at_01:.4f}.",
        f"- With cd = {mr.cd:g}: BEMT hover torque minus Q_M^s = {gap:.3f} N m, a yaw moment "
        f"that needs {gap / h.body.l_T:.3f} N of tail thrust (l_T = {h.body.l_T:g} m).",
    ]
    return "\n".join(rows) + "\n\n" + "\n".join(lines)


def hover_table(h: Helicopter) -> str:
    """Main-rotor hover collective and thrust of each model at Vc = 0; tail-rotor loads."""
    s, mr, tr, mg = h.simplified_aero, h.main_rotor, h.tail_rotor, _mg(h)
    rows = [
        f"Main rotor, Vc = 0, m g = {mg:.4f} N, cd = {mr.cd:g} (tail cd = {tr.cd:g}):",
        "",
        "| model | hover theta_M, rad | T(0.030), N | T(0.100), N | T(0), N | Q_M at hover, N m |",
        "|---|---|---|---|---|---|",
    ]
    for kind, label in _KINDS:
        th = _hover_collective(kind, h)
        rows.append(
            f"| {label} | {th:.5f} | {thrust_torque(kind, 0.03, 0.0, mr)[0]:.3f} "
            f"| {thrust_torque(kind, 0.100, 0.0, mr)[0]:.3f} "
            f"| {thrust_torque(kind, 0.0, 0.0, mr)[0]:.4f} "
            f"| {thrust_torque(kind, th, 0.0, mr)[1]:.4f} |"
        )
    th_s = (mg - s.S_TM2) / s.S_TM1
    rows.append(f"| design (30) | {th_s:.5f} | | | | {s.S_QM1 * th_s + s.S_QM2:.4f} |")
    rows += [
        "",
        "Tail rotor, Vc = 0:",
        "",
        "| theta_T, rad | BEMT T_T, N | BEMT Q_T, N m | PRINTED T_T, N | PRINTED Q_T, N m |",
        "|---|---|---|---|---|",
    ]
    for t in (-0.054, 0.0, 0.054):
        cells = []
        for kind, _ in _KINDS:
            T, Q = thrust_torque(kind, t, 0.0, tr)
            cells += [f"{T:.4f}", f"{Q:.5f}"]
        rows.append(f"| {t:+.3f} | " + " | ".join(cells) + " |")
    return "\n".join(rows)
