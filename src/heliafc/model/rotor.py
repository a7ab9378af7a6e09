"""Rotor thrust and shaft torque, Eq. (7)-(10): blade-element / momentum theory.

Two selectable models, both closed form, compiled with numba and pure scalar
code (no allocation); they run as plain Python with ``NUMBA_DISABLE_JIT=1``.

``BEMT`` (0)
    The physically consistent blade-element / momentum annulus model, of which
    Eq. (7)-(10) are the printed closed form. Negative collective by the exact
    symmetry ``T(theta, Vc) = -T(-theta, -Vc)``, ``Q(theta, Vc) = Q(-theta, -Vc)``.
``PRINTED`` (1)
    Eq. (7) as printed, with the factor ``m3 / (8 pi Omega^2)`` on the induced
    term (dimensionally inconsistent, see docs/rotor.md); the radicand is
    clamped at zero for negative collective. Torque: Eq. (8)-(10) as printed
    after three OCR repairs, which equals the BEMT torque.

:func:`rotor_thrust_torque_quadrature` is an independent numerical reference
(scipy quadrature of the annulus model, momentum quadratic solved at each
radius). The derivation, every departure from the printed equations and the
choice of the drag coefficient ``cd`` are in docs/rotor.md. ``python -m
heliafc.model.rotor`` prints the numbers quoted there.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (7)-(10), Table 1, Sec. V.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from heliafc._jit import jit

if TYPE_CHECKING:
    from heliafc.params import Rotor

__all__ = [
    "BEMT",
    "PRINTED",
    "printed_linear_terms",
    "rotor_thrust_torque",
    "rotor_thrust_torque_quadrature",
    "thrust_torque",
]

BEMT: int = 0
PRINTED: int = 1

_PI = math.pi
# Series are used for |x| = |m2 theta R1 / m5| <= _X_SERIES; 0.25**27 < 1e-16.
_X_SERIES = 0.25
_N_SERIES = 60


@jit
def _pint(k: int, R1: float, R0: float) -> float:
    """Int_{R0}^{R1} r^k dr."""
    return (R1 ** (k + 1) - R0 ** (k + 1)) / (k + 1)


@jit
def _g1(r: float, m5: float, beta: float) -> float:
    """Antiderivative of r sqrt(m5 + beta r); 0 where the radicand is <= 0. Eq. (7)."""
    q = m5 + beta * r
    if q <= 0.0:
        return 0.0
    return 2.0 * (3.0 * beta * r - 2.0 * m5) * q * math.sqrt(q) / (15.0 * beta * beta)  # Eq. (7)


@jit
def _g2(r: float, m5: float, beta: float) -> float:
    """Antiderivative of r^2 sqrt(m5 + beta r) (the n8 term of Eq. (8))."""
    q = m5 + beta * r
    if q <= 0.0:
        return 0.0
    poly = 15.0 * beta * beta * r * r - 12.0 * m5 * beta * r + 8.0 * m5 * m5
    return 2.0 * poly * q * math.sqrt(q) / (105.0 * beta * beta * beta)  # Eq. (8), n8 term


@jit
def _deviation_integrals(
    m5: float, beta: float, R1: float, R0: float
) -> tuple[float, float, float, float]:
    """Moments of D(r) = sqrt(m5 + beta r) - sqrt(m5), for beta >= 0 or |beta| R1 <= 0.25 m5.

    Returns ``(M1_1, M1_2, M2_1, M3_1)`` with ``Mn_j = Int_{R0}^{R1} r^j D^n dr``.
    For ``|x| = |beta| R1 / m5 <= 0.25`` by the binomial series of
    ``(sqrt(1 + y) - 1)^n`` (no cancellation, exact as ``beta -> 0``; it
    converges for negative ``y`` too), otherwise (``beta > 0`` only) by the
    antiderivatives of Eq. (7)-(8) and the identities
    ``D^2 = beta r - 2 s0 D``, ``D^3 = beta r D - 2 s0 beta r + 4 s0^2 D``.
    """
    if beta == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    s0 = math.sqrt(m5)
    if m5 > 0.0 and abs(beta) * R1 <= _X_SERIES * m5:
        z = beta / m5
        c1 = 1.0  # binom(1/2, k)
        c32 = 1.0  # binom(3/2, k)
        t1 = R1 * R1  # z^k R1^(k+2), starts at k = 0
        t0 = R0 * R0
        s11 = 0.0
        s12 = 0.0
        s21 = 0.0
        s31 = 0.0
        for k in range(1, _N_SERIES):
            c1 *= (1.5 - k) / k
            c32 *= (2.5 - k) / k
            t1 *= z * R1
            t0 *= z * R0
            p1 = (t1 - t0) / (k + 2)  # z^k Int r^(k+1) dr
            p2 = (t1 * R1 - t0 * R0) / (k + 3)  # z^k Int r^(k+2) dr
            s11 += c1 * p1
            s12 += c1 * p2
            if k >= 2:
                s21 += -2.0 * c1 * p1
            if k >= 3:
                s31 += (c32 + 3.0 * c1) * p1
            if abs(t1) < 1e-18 * R1 * R1:
                break
        return s0 * s11, s0 * s12, s0 * s0 * s21, s0 * s0 * s0 * s31
    m11 = _g1(R1, m5, beta) - _g1(R0, m5, beta) - s0 * _pint(1, R1, R0)
    m12 = _g2(R1, m5, beta) - _g2(R0, m5, beta) - s0 * _pint(2, R1, R0)
    p2 = _pint(2, R1, R0)
    m21 = beta * p2 - 2.0 * s0 * m11
    m31 = beta * m12 - 2.0 * s0 * beta * p2 + 4.0 * s0 * s0 * m11
    return m11, m12, m21, m31


@jit
def _bemt_nonneg(
    theta: float,
    vc: float,
    rho: float,
    Omega: float,
    a: float,
    b: float,
    c: float,
    R1: float,
    R0: float,
    cd: float,
) -> tuple[float, float]:
    """BEMT thrust and torque for theta >= 0 (the u >= 0 root of the quadratic)."""
    A = 0.5 * a * b * c * Omega  # (Omega/2) a b c; m1 = A + 4 pi Vc, Eq. (9)
    s0 = abs(A - 4.0 * _PI * vc)  # sqrt(m5), m5 = m1^2 - Vc m2 / Omega = (A - 4 pi Vc)^2
    m5 = s0 * s0
    beta = 16.0 * _PI * Omega * A * theta  # m4 = m2 theta, m2 = 8 pi Omega^2 a b c, Eq. (9)
    u0 = max(0.0, vc - A / (4.0 * _PI))  # inflow at theta = 0, exactly
    m11, _m12, m21, m31 = _deviation_integrals(m5, beta, R1, R0)
    p1 = _pint(1, R1, R0)
    ksa = s0 - A
    # w = Omega r theta - u = (D^2 + 2 (s0 - A) D) / (16 pi A) - u0, u = u0 + D / (8 pi)
    int_rw = (m21 + 2.0 * ksa * m11) / (16.0 * _PI * A) - u0 * p1
    # Eq. (7) in the form T = rho A Int r w dr (m3 / Omega = rho A), no cancellation at theta = 0
    T = rho * A * int_rw  # Eq. (7)
    int_rwu = (
        u0 * (m21 + 2.0 * ksa * m11) / (16.0 * _PI * A)
        - u0 * u0 * p1
        + (m31 + 2.0 * ksa * m21) / (128.0 * _PI * _PI * A)
        - u0 * m11 / (8.0 * _PI)
    )
    n1 = 0.5 * rho * Omega * Omega * b * c  # Eq. (10)
    # Q = n1 [(a/Omega^2) Int r w u dr + cd (R1^4 - R0^4)/4]; n1 a / Omega^2 = rho A / Omega
    Q = rho * A / Omega * int_rwu + n1 * cd * _pint(3, R1, R0)  # Eq. (8)
    return T, Q


@jit
def _printed_thrust(
    theta: float,
    vc: float,
    rho: float,
    Omega: float,
    a: float,
    b: float,
    c: float,
    R1: float,
    R0: float,
) -> float:
    """Eq. (7) as printed (m3 / (8 pi Omega^2)), radicand clamped at 0, any theta."""
    A = 0.5 * a * b * c * Omega
    m1 = A + 4.0 * _PI * vc  # Eq. (9)
    m3 = rho * Omega * A  # (rho/2) Omega^2 a b c, Eq. (9) (OCR merged it with m1)
    s0 = abs(A - 4.0 * _PI * vc)
    m5 = s0 * s0  # Eq. (9)
    m6 = (m1 / (8.0 * _PI) - vc) / Omega  # Eq. (9)
    beta = 16.0 * _PI * Omega * A * theta  # m2 theta
    # Int r sqrt(max(0, m5 + beta r)) dr over [R0, R1]
    if m5 > 0.0 and abs(beta) * R1 <= _X_SERIES * m5:
        m11 = _deviation_integrals(m5, beta, R1, R0)[0]  # the series, either sign of beta
        int_rs = s0 * _pint(1, R1, R0) + m11
    elif beta > 0.0:
        int_rs = _g1(R1, m5, beta) - _g1(R0, m5, beta)
    elif beta < 0.0:
        rstar = m5 / (-beta)  # radicand vanishes at r*; _g1 is 0 there
        if rstar <= R0:
            int_rs = 0.0
        else:
            int_rs = _g1(min(R1, rstar), m5, beta) - _g1(R0, m5, beta)
    else:
        int_rs = s0 * _pint(1, R1, R0)
    T = (
        m3 * theta * _pint(2, R1, R0)
        + m3 * m6 * _pint(1, R1, R0)
        - m3 / (8.0 * _PI * Omega * Omega) * int_rs  # Eq. (7), factor as printed
    )
    return T


@jit
def rotor_thrust_torque(
    kind: int,
    theta: float,
    vc: float,
    rho: float,
    Omega: float,
    a: float,
    b: float,
    c: float,
    R1: float,
    R0: float,
    cd: float,
) -> tuple[float, float]:
    """Thrust T (N, along the rotor axis) and shaft torque Q (N m, >0 opposes rotation).

    Parameters
    ----------
    kind : int
        ``BEMT`` (0): consistent blade-element/momentum theory; ``PRINTED`` (1):
        Eq. (7) with its printed induced-term factor, torque Eq. (8).
    theta : float
        Collective pitch, rad (any value; negative by symmetry or clamping).
    vc : float
        Axial climb velocity of the rotor along its thrust direction, m/s.
    rho, Omega, a, b, c, R1, R0, cd : float
        Air density kg/m^3, rotor speed rad/s, lift-curve slope 1/rad, number
        of blades, chord m, outer and inner radius m, profile-drag coefficient.

    Returns
    -------
    T, Q : float
        Thrust, N, and torque, N m.

    Notes
    -----
    BEMT at theta < 0 uses ``T(theta, Vc) = -T(-theta, -Vc)`` and
    ``Q(theta, Vc) = Q(-theta, -Vc)``: reversing the pitch and the axial flow
    mirrors the annulus flow, so thrust reverses and torque is unchanged. The
    ideal momentum model has no continuous root for the main rotor at
    ``|Vc| > A / (4 pi)`` near theta = 0 (docs/rotor.md, "Limits").

    References
    ----------
    He and Han (2010), Eq. (7)-(10); derivation and OCR repairs in docs/rotor.md.
    """
    if kind == BEMT:
        if theta >= 0.0:
            return _bemt_nonneg(theta, vc, rho, Omega, a, b, c, R1, R0, cd)
        T, Q = _bemt_nonneg(-theta, -vc, rho, Omega, a, b, c, R1, R0, cd)
        return -T, Q
    if kind == PRINTED:
        T = _printed_thrust(theta, vc, rho, Omega, a, b, c, R1, R0)  # Eq. (7)
        if theta >= 0.0:
            Q = _bemt_nonneg(theta, vc, rho, Omega, a, b, c, R1, R0, cd)[1]  # Eq. (8)
        else:
            Q = _bemt_nonneg(-theta, -vc, rho, Omega, a, b, c, R1, R0, cd)[1]
        return T, Q
    raise ValueError("unknown rotor model kind (BEMT = 0, PRINTED = 1)")


def thrust_torque(kind: int, theta: float, vc: float, rotor: Rotor) -> tuple[float, float]:
    """:func:`rotor_thrust_torque` with the parameters of a :class:`heliafc.params.Rotor`.

    References
    ----------
    He and Han (2010), Eq. (7)-(10), Table 1.
    """
    r = rotor
    return rotor_thrust_torque(
        kind, float(theta), float(vc), r.rho, r.Omega, r.a, r.b, r.c, r.R1, r.R0, r.cd
    )


def printed_linear_terms(
    vc: float, rho: float, Omega: float, a: float, b: float, c: float, R1: float, R0: float
) -> tuple[float, float]:
    """First two (linear) terms of Eq. (7): slope (N/rad) and offset (N).

    Slope ``m3 (R1^3 - R0^3) / 3``, offset ``m3 m6 (R1^2 - R0^2) / 2``. These are the linear part of the thrust; the paper's S_TM1, S_TM2 (main) and
    S_TT1, S_TT2 (tail) of Sec. V reproduce them.

    References
    ----------
    He and Han (2010), Eq. (7), (9), Sec. V.
    """
    A = 0.5 * a * b * c * Omega
    m1 = A + 4.0 * _PI * vc
    m3 = rho * Omega * A
    m6 = (m1 / (8.0 * _PI) - vc) / Omega
    return m3 * (R1**3 - R0**3) / 3.0, m3 * m6 * (R1**2 - R0**2) / 2.0  # Eq. (7)


def _quad_bemt_nonneg(
    theta: float,
    vc: float,
    rho: float,
    Omega: float,
    a: float,
    b: float,
    c: float,
    R1: float,
    R0: float,
    cd: float,
) -> tuple[float, float]:
    from scipy.integrate import quad

    A = 0.5 * a * b * c * Omega

    def inflow(r: float) -> tuple[float, float]:
        # 4 pi vi^2 + m1 vi - A (Omega r theta - Vc) = 0 written for u = Vc + vi:
        # 4 pi u^2 + (A - 4 pi Vc) u - A Omega r theta = 0, larger root, no cancellation
        p = A - 4.0 * math.pi * vc
        C = A * Omega * r * theta
        sq = math.sqrt(max(0.0, p * p + 16.0 * math.pi * C))
        u = 2.0 * C / (p + sq) if p > 0.0 else (sq - p) / (8.0 * math.pi)
        return u, u - vc

    def dT(r: float) -> float:
        u, vi = inflow(r)
        return 4.0 * math.pi * rho * r * u * vi  # momentum: dT = 4 pi rho r u vi dr

    def dQ(r: float) -> float:
        u, vi = inflow(r)
        phi = u / (Omega * r)
        # theta - phi = 4 pi u vi / (A Omega r) on the root (blade element = momentum)
        alpha = 4.0 * math.pi * u * vi / (A * Omega * r)
        return 0.5 * rho * b * c * (Omega * r) ** 2 * (a * alpha * phi + cd) * r

    scale_T = rho * A * Omega * (R1**3 - R0**3) / 3.0 * 1e-16
    scale_Q = 0.5 * rho * b * c * Omega**2 * (R1**4 - R0**4) / 4.0 * 1e-16
    opts = {"epsrel": 1e-13, "limit": 200}
    T = quad(dT, R0, R1, epsabs=scale_T, **opts)[0]
    Q = quad(dQ, R0, R1, epsabs=scale_Q, **opts)[0]
    return T, Q


def rotor_thrust_torque_quadrature(
    kind: int,
    theta: float,
    vc: float,
    rho: float,
    Omega: float,
    a: float,
    b: float,
    c: float,
    R1: float,
    R0: float,
    cd: float,
) -> tuple[float, float]:
    """Reference thrust and torque by numerical quadrature of the annulus model.

    At each radius the momentum quadratic ``4 pi vi^2 + m1 vi - (abc/2) Omega
    (Omega r theta - Vc) = 0`` is solved for its larger root; thrust is
    integrated as ``dT = 4 pi rho r u vi dr``, torque as ``dQ = (rho/2) b c
    (Omega r)^2 [a (theta - phi) phi + cd] r dr``. ``PRINTED`` thrust integrates
    the printed Eq. (7) integrand ``r sqrt(max(0, m5 + m2 theta r))``. Plain
    Python with scipy (not compiled), independent of the closed-form code; the
    negative-collective rules are the same definitions as in
    :func:`rotor_thrust_torque`.

    References
    ----------
    He and Han (2010), Eq. (7)-(10); docs/rotor.md.
    """
    from scipy.integrate import quad

    if kind not in (BEMT, PRINTED):
        raise ValueError("unknown rotor model kind (BEMT = 0, PRINTED = 1)")
    if theta >= 0.0:
        T, Q = _quad_bemt_nonneg(theta, vc, rho, Omega, a, b, c, R1, R0, cd)
    else:
        T, Q = _quad_bemt_nonneg(-theta, -vc, rho, Omega, a, b, c, R1, R0, cd)
        T = -T
    if kind == PRINTED:
        A = 0.5 * a * b * c * Omega
        m1 = A + 4.0 * math.pi * vc
        m2 = 8.0 * math.pi * Omega**2 * a * b * c
        m3 = 0.5 * rho * Omega**2 * a * b * c
        m5 = m1 * m1 - vc * m2 / Omega
        m6 = (m1 / (8.0 * math.pi) - vc) / Omega
        pts = None
        if theta < 0.0:
            rstar = -m5 / (m2 * theta)
            if R0 < rstar < R1:
                pts = [rstar]
        integral = quad(
            lambda r: r * math.sqrt(max(0.0, m5 + m2 * theta * r)),
            R0,
            R1,
            points=pts,
            epsabs=0.0,
            epsrel=1e-13,
            limit=200,
        )[0]
        T = (
            m3 * theta * (R1**3 - R0**3) / 3.0
            + m3 * m6 * (R1**2 - R0**2) / 2.0
            - m3 / (8.0 * math.pi * Omega**2) * integral
        )
    return T, Q


def _report() -> None:  # pragma: no cover - exercised by docs/rotor.md
    """Print the numbers quoted in docs/rotor.md."""
    from scipy.optimize import brentq

    from heliafc.params import load_helicopter

    h = load_helicopter("paper")
    s = h.simplified_aero
    mg = h.body.m * h.g
    mr, tr = h.main_rotor, h.tail_rotor
    print(f"m g = {mg:.4f} N; main cd = {mr.cd}, tail cd = {tr.cd}")
    for name, rot, s1, s2 in (("main", mr, s.S_TM1, s.S_TM2), ("tail", tr, s.S_TT1, s.S_TT2)):
        k, o = printed_linear_terms(0.0, rot.rho, rot.Omega, rot.a, rot.b, rot.c, rot.R1, rot.R0)
        print(f"{name}: Eq.(7) first two terms {k:.2f} theta + {o:.3f} N (S: {s1} theta + {s2})")
    for kind, label in ((BEMT, "BEMT"), (PRINTED, "PRINTED")):
        th = brentq(lambda t, kd=kind: thrust_torque(kd, t, 0.0, mr)[0] - mg, -0.5, 0.5, xtol=1e-14)
        T03 = thrust_torque(kind, 0.03, 0.0, mr)[0]
        T10 = thrust_torque(kind, 0.100, 0.0, mr)[0]
        Qh = thrust_torque(kind, th, 0.0, mr)[1]
        print(
            f"{label}: hover theta_M = {th:.5f} rad, Q_M(hover) = {Qh:.4f} N m, "
            f"T(0.030) = {T03:.3f} N, T(0.100) = {T10:.3f} N, T(0) = "
            f"{thrust_torque(kind, 0.0, 0.0, mr)[0]:.4f} N"
        )
    th_s = (mg - s.S_TM2) / s.S_TM1
    print(
        f"design (30): hover theta_M = {th_s:.5f} rad, "
        f"Q_M^s = S_QM1 theta + S_QM2 = {s.S_QM1 * th_s + s.S_QM2:.4f} N m"
    )
    dev = max(
        abs(thrust_torque(PRINTED, t, 0.0, mr)[0] - (s.S_TM1 * t + s.S_TM2))
        for t in [i * 0.23 / 230 for i in range(231)]
    )
    print(f"PRINTED main vs S_TM1 theta + S_TM2 on [0, 0.23]: max |dT| = {dev:.4f} N")
    # BEMT main-rotor torque at its hover collective, split and versus cd
    thb = brentq(lambda t: thrust_torque(BEMT, t, 0.0, mr)[0] - mg, 0.0, 0.5, xtol=1e-14)
    r0 = mr.__class__(**{**mr.__dict__, "cd": 0.0})
    Qi = thrust_torque(BEMT, thb, 0.0, r0)[1]
    Qp = 0.5 * mr.rho * mr.Omega**2 * mr.b * mr.c * (mr.R1**4 - mr.R0**4) / 4.0
    Pid = mg**1.5 / math.sqrt(2.0 * mr.rho * math.pi * (mr.R1**2 - mr.R0**2))
    print(
        f"BEMT main hover: induced torque {Qi:.4f} N m, profile torque {Qp:.2f} cd N m; "
        f"ideal (uniform) induced power {Pid:.1f} W = {Pid / mr.Omega:.4f} N m"
    )
    for cd in (0.008, 0.01, 0.012, 0.016, 0.02, 0.024):
        Q = Qi + Qp * cd
        print(f"  cd = {cd:.3f}: Q_M = {Q:.3f} N m, figure of merit {Pid / (Q * mr.Omega):.3f}")
    # torque slopes around hover versus S_QM1
    for kind, label in ((BEMT, "BEMT"), (PRINTED, "PRINTED")):
        q1 = thrust_torque(kind, thb + 0.01, 0.0, mr)[1]
        q0 = thrust_torque(kind, thb - 0.01, 0.0, mr)[1]
        print(f"{label} dQ_M/dtheta at {thb:.3f} rad: {(q1 - q0) / 0.02:.2f} N m/rad")
    import numpy as np

    tt = np.linspace(0.0, 0.23, 231)
    slope, icpt = np.polyfit(tt, [thrust_torque(BEMT, t, 0.0, r0)[1] for t in tt], 1)
    q01 = thrust_torque(BEMT, 0.1, 0.0, r0)[1]
    print(
        f"BEMT cd = 0 torque, line fit on [0, 0.23]: {slope:.2f} theta + {icpt:.3f} N m "
        f"(cd for S_QM2: {(s.S_QM2 - icpt) / Qp:.4f}); cd matching S_QM at theta = 0.1: "
        f"{(s.S_QM1 * 0.1 + s.S_QM2 - q01) / Qp:.4f}"
    )
    At = 0.5 * tr.a * tr.b * tr.c * tr.Omega
    print(
        f"PRINTED tail radicand clamp from theta_T = {-At / (16 * math.pi * tr.Omega * tr.R1):.4f}"
    )
    # rejected reading: the printed thrust factor 1/Omega also on the induced (sqrt) terms of Eq. (8)
    from scipy.integrate import quad

    def q_alt(t: float) -> float:
        A = 0.5 * mr.a * mr.b * mr.c * mr.Omega
        m2 = 16.0 * math.pi * mr.Omega * A

        def f(r: float) -> float:
            u = -A / (8.0 * math.pi) + math.sqrt(A * A + m2 * t * r) / (8.0 * math.pi * mr.Omega)
            phi = u / (mr.Omega * r)
            return (
                0.5
                * mr.rho
                * mr.b
                * mr.c
                * (mr.Omega * r) ** 2
                * (mr.a * (t - phi) * phi + mr.cd)
                * r
            )

        return quad(f, mr.R0, mr.R1, epsrel=1e-12)[0]

    print(
        f"rejected torque reading (1/Omega on induced terms of (8)): Q_M(0) = {q_alt(0.0):.4f}, "
        f"Q_M(0.030) = {q_alt(0.03):.4f}, dQ_M/dtheta = {(q_alt(0.04) - q_alt(0.02)) / 0.02:.2f} N m/rad"
    )
    # closed form versus quadrature over theta in [0, 0.25] (with 1e-8, 1e-5), |Vc| <= 2
    worst = {BEMT: [0.0, 0.0], PRINTED: [0.0, 0.0]}
    ths = [1e-8, 1e-5] + [0.25 * i / 25 for i in range(1, 26)]
    for rot in (mr, tr):
        p = (rot.rho, rot.Omega, rot.a, rot.b, rot.c, rot.R1, rot.R0, rot.cd)
        for kind in (BEMT, PRINTED):
            for t in ths:
                for v in (-2.0, -1.0, -0.3, 0.0, 0.3, 1.0, 2.0):
                    T, Q = rotor_thrust_torque(kind, t, v, *p)
                    Tq, Qq = rotor_thrust_torque_quadrature(kind, t, v, *p)
                    if abs(Tq) > 1e-3 or t < 1e-4:
                        worst[kind][0] = max(worst[kind][0], abs(T - Tq) / abs(Tq))
                    worst[kind][1] = max(worst[kind][1], abs(Q - Qq) / abs(Qq))
    for kind, label in ((BEMT, "BEMT"), (PRINTED, "PRINTED")):
        print(
            f"{label}: max rel |closed form - quadrature|, both rotors, theta in [1e-8, 0.25], "
            f"|Vc| <= 2 (|T| > 1e-3 N): T {worst[kind][0]:.2e}, Q {worst[kind][1]:.2e}"
        )
    # limits of ideal momentum theory near theta = 0 (docs/rotor.md, "Limits")
    for rot, name in ((mr, "main"), (tr, "tail")):
        lim = 0.5 * rot.a * rot.b * rot.c * rot.Omega / (4.0 * math.pi)
        print(f"{name}: A/(4 pi) = {lim:.3f} m/s")
        for v in (1.0, 2.0, 5.0, 10.0):
            jump = thrust_torque(BEMT, 1e-12, v, rot)[0] - thrust_torque(BEMT, -1e-12, v, rot)[0]
            grid = [i * 1e-4 for i in range(0, 1001)]
            Ts = [thrust_torque(BEMT, t, v, rot)[0] for t in grid]
            tmin = grid[Ts.index(min(Ts))]
            print(
                f"  Vc = {v:4.1f}: T(0+) - T(0-) = {jump:9.4f} N; on theta in [0, 0.1] "
                f"min T = {min(Ts):8.4f} N at theta = {tmin:.4f} rad"
            )
    # tail
    for kind, label in ((BEMT, "BEMT"), (PRINTED, "PRINTED")):
        for t in (-0.054, 0.0, 0.054):
            T, Q = thrust_torque(kind, t, 0.0, tr)
            print(f"{label} tail theta_T = {t:+.3f}: T_T = {T:.4f} N, Q_T = {Q:.5f} N m")


if __name__ == "__main__":  # pragma: no cover
    _report()
