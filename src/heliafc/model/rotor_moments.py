"""The radial moments of the BEMT induced-velocity deviation, Eq. (7)-(8).

``D(r) = sqrt(m5 + beta r) - sqrt(m5)`` is the deviation of the annulus inflow
from its value at zero collective (docs/rotor.md). The rotor's thrust and torque
(:mod:`heliafc.model.rotor`) are linear in its moments ``Mn_j = Int r^j D^n dr``,
computed here by the antiderivatives of Eq. (7)-(8) or, near zero collective,
by the binomial series (no cancellation). Pure scalar functions, compiled once
and shared by every kernel.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (7)-(10).
"""

from __future__ import annotations

import math

from heliafc._jit import jit, jit_inline

__all__ = [
    "X_SERIES",
    "deviation_integrals",
    "deviation_lanes",
    "g1",
    "g2",
    "pint",
    "series_needed",
]

# Series are used for |x| = |m2 theta R1 / m5| <= X_SERIES; 0.25**27 < 1e-16.
X_SERIES = 0.25
N_SERIES = 60


@jit
def pint(k: int, R1: float, R0: float) -> float:
    """Int_{R0}^{R1} r^k dr."""
    return (R1 ** (k + 1) - R0 ** (k + 1)) / (k + 1)


@jit_inline
def _g12(r: float, m5: float, beta: float) -> tuple[float, float]:
    """(:func:`g1`, :func:`g2`) at ``r``, the radicand and its square root computed once for
    both; (0, 0) where the radicand is <= 0."""
    q = m5 + beta * r
    if q <= 0.0:
        return 0.0, 0.0
    sq = math.sqrt(q)
    v1 = 2.0 * (3.0 * beta * r - 2.0 * m5) * q * sq / (15.0 * beta * beta)  # Eq. (7)
    poly = 15.0 * beta * beta * r * r - 12.0 * m5 * beta * r + 8.0 * m5 * m5
    return v1, 2.0 * poly * q * sq / (105.0 * beta * beta * beta)  # Eq. (8), n8 term


@jit
def g1(r: float, m5: float, beta: float) -> float:
    """Antiderivative of r sqrt(m5 + beta r); 0 where the radicand is <= 0. Eq. (7)."""
    return _g12(r, m5, beta)[0]


@jit
def g2(r: float, m5: float, beta: float) -> float:
    """Antiderivative of r^2 sqrt(m5 + beta r) (the n8 term of Eq. (8))."""
    return _g12(r, m5, beta)[1]


@jit
def series_needed(m5: float, beta: float, R1: float) -> bool:
    """Whether :func:`deviation_integrals` takes the series: ``|beta| R1 <= 0.25 m5``."""
    return m5 > 0.0 and abs(beta) * R1 <= X_SERIES * m5


@jit
def _deviation_series(
    m5: float, beta: float, R1: float, R0: float, s0: float
) -> tuple[float, float, float, float]:
    """The moments of :func:`deviation_integrals` by the binomial series; s0 = sqrt(m5)."""
    z = beta / m5
    c1 = 1.0  # binom(1/2, k)
    c32 = 1.0  # binom(3/2, k)
    t1 = R1 * R1  # z^k R1^(k+2), starts at k = 0
    t0 = R0 * R0
    s11 = 0.0
    s12 = 0.0
    s21 = 0.0
    s31 = 0.0
    for k in range(1, N_SERIES):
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


@jit_inline
def _deviation_closed(
    m5: float, beta: float, R1: float, R0: float, s0: float, p1: float, p2: float
) -> tuple[float, float, float, float]:
    """The moments of :func:`deviation_integrals` by the antiderivatives (beta > 0);
    p1, p2: :func:`pint` of 1 and 2."""
    g1_1, g2_1 = _g12(R1, m5, beta)
    g1_0, g2_0 = _g12(R0, m5, beta)
    m11 = g1_1 - g1_0 - s0 * p1
    m12 = g2_1 - g2_0 - s0 * p2
    m21 = beta * p2 - 2.0 * s0 * m11
    m31 = beta * m12 - 2.0 * s0 * beta * p2 + 4.0 * s0 * s0 * m11
    return m11, m12, m21, m31


@jit
def deviation_integrals(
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
    if series_needed(m5, beta, R1):
        return _deviation_series(m5, beta, R1, R0, s0)
    return _deviation_closed(m5, beta, R1, R0, s0, pint(1, R1, R0), pint(2, R1, R0))


@jit_inline
def deviation_lanes(
    m5: float, beta: float, R1: float, R0: float, p1: float, p2: float
) -> tuple[float, float, float, float]:
    """:func:`deviation_integrals` where it takes the antiderivatives, NaN where it would
    not (beta = 0 or the series): branch-free, for loops vectorized across runs, which
    recompute the NaN cases with :func:`deviation_integrals`; p1, p2: :func:`pint` of 1
    and 2, given."""
    s0 = math.sqrt(m5)
    m11, m12, m21, m31 = _deviation_closed(m5, beta, R1, R0, s0, p1, p2)
    if beta == 0.0 or series_needed(m5, beta, R1):
        return math.nan, math.nan, math.nan, math.nan
    return m11, m12, m21, m31
