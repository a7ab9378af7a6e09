"""The trigonometric functions of the compiled code: the math library's, or polynomials.

By default ``sin``, ``cos``, ``tan``, ``asin`` and ``atan2`` here are :mod:`math`'s (numba
calls the C library for them, one value at a time). In the fast mode
(``HELIAFC_FAST=1``, :data:`heliafc._jit.FAST`) they are the branch-free polynomials below,
which numba inlines and LLVM can vectorize: the reduction and kernels of fdlibm (Sun
Microsystems' freely distributable libm, as in FreeBSD's ``k_sin.c``, ``k_cos.c`` and
``s_atan.c``), with its minimax coefficients, the quadrant chosen by arithmetic instead of
branches (docs/architecture.md, "The fast mode"). Their errors against the math library are
measured by ``tests/test_fast_mode.py``: within a few units in the last place for
arguments up to 1e5 rad.
"""

from __future__ import annotations

import math
from typing import Any

from heliafc._jit import FAST, jit_inline

__all__ = ["asin", "atan2", "cos", "poly_atan2", "poly_sin_cos", "sin", "tan"]

# pi/2 in two parts: the first 33 bits (k * _PIO2_1 is exact for |k| < 2**20) and the rest
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_1T = 6.07710050650619224932e-11
# sin x ~ x + x^3 (S1 + z S2 + ... + z^5 S6), z = x^2, |x| <= pi/4 (k_sin.c)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
# cos x ~ 1 - z/2 + z^2 (C1 + z C2 + ... + z^5 C6), |x| <= pi/4 (k_cos.c)
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
# atan t ~ t - t (z aT0 + z^2 aT1 + ... + z^11 aT10), |t| <= 7/16 (s_atan.c)
_AT = (
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
_TAN_PI_8 = 0.41421356237309503  # atan's argument is reduced to |t| <= tan(pi/8)
_PIO4_HI, _PIO4_LO = 7.85398163397448278999e-01, 3.06161699786838301793e-17
_PIO2_HI, _PIO2_LO = 1.57079632679489655800e00, 6.12323399573676603587e-17
_PI_HI, _PI_LO = 3.14159265358979311600e00, 1.22464679914735317720e-16


@jit_inline
def poly_sin_cos(x: float) -> tuple[float, float]:
    """(sin x, cos x) by polynomials: x reduced by the nearest multiple k of pi/2 (two-part
    Cody-Waite), the kernels on [-pi/4, pi/4], the quadrant k mod 4 by selection."""
    k = math.floor(x * _INV_PIO2 + 0.5)
    r = (x - k * _PIO2_1) - k * _PIO2_1T
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz  # k_cos.c: the rounding of 1 - z/2 added back
    c = w + (
        ((1.0 - w) - hz) + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    )
    q = k - 4.0 * math.floor(0.25 * k)  # quadrant 0..3
    odd = q - 2.0 * math.floor(0.5 * q) == 1.0
    sin_x = c if odd else s
    cos_x = s if odd else c
    sin_x = -sin_x if q >= 2.0 else sin_x
    cos_x = -cos_x if abs(q - 1.5) < 1.0 else cos_x  # quadrants 1 and 2
    return sin_x, cos_x


@jit_inline
def poly_atan2(y: float, x: float) -> float:
    """atan2(y, x) by a polynomial: the angle of (|x|, |y|) below pi/4 reduced to
    |t| <= tan(pi/8) (t = (a - 1) / (a + 1) above it, then + pi/4), the octant and
    quadrant restored by selection (pi/2 and pi in two parts)."""
    ax, ay = abs(x), abs(y)
    hi, lo = (ay, ax) if ay > ax else (ax, ay)
    a = lo / (hi if hi > 0.0 else 1.0)
    big = a > _TAN_PI_8
    t_big = (a - 1.0) / (a + 1.0)  # both computed, one selected: no branch in a loop over runs
    t = t_big if big else a
    base_hi = _PIO4_HI if big else 0.0
    base_lo = _PIO4_LO if big else 0.0
    z = t * t
    w = z * z
    s1 = z * (_AT[0] + w * (_AT[2] + w * (_AT[4] + w * (_AT[6] + w * (_AT[8] + w * _AT[10])))))
    s2 = w * (_AT[1] + w * (_AT[3] + w * (_AT[5] + w * (_AT[7] + w * _AT[9]))))
    r = base_hi - ((t * (s1 + s2) - base_lo) - t)
    r = (_PIO2_HI - r) + _PIO2_LO if ay > ax else r
    r = (_PI_HI - r) + _PI_LO if x < 0.0 else r
    return -r if y < 0.0 else r


@jit_inline
def _fast_sin(x: float) -> float:
    return poly_sin_cos(x)[0]


@jit_inline
def _fast_cos(x: float) -> float:
    return poly_sin_cos(x)[1]


@jit_inline
def _fast_tan(x: float) -> float:
    s, c = poly_sin_cos(x)
    return s / c


@jit_inline
def _fast_asin(s: float) -> float:
    """asin s = atan2(s, sqrt((1 - s)(1 + s))), |s| <= 1."""
    return poly_atan2(s, math.sqrt((1.0 - s) * (1.0 + s)))


sin: Any = _fast_sin if FAST else math.sin
cos: Any = _fast_cos if FAST else math.cos
tan: Any = _fast_tan if FAST else math.tan
asin: Any = _fast_asin if FAST else math.asin
atan2: Any = poly_atan2 if FAST else math.atan2
