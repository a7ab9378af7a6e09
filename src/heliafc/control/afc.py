"""Acceleration-feedback enhancement of Sec. IV.B: prefilters Theta and the input v~.

With ``v = K x + v~`` (Eq. 56) and new variables ``xi_j`` (one per disturbance
component), the change of coordinates (57)

.. math:: \\hat x_1 = x_1, \\qquad
          \\hat x_i = x_i - \\sum_{l=1}^{i-1} d_l\\, \\Xi^{(i-1-l)} \\quad (i \\ge 2)

(``d_l`` the block row ``l`` of D, ``Xi = [xi_1 ... xi_m]^T``) turns the loop into
``xhat' = (A + B K) xhat + D (Theta + Delta)`` (Eq. 60, ``Theta = Xi``) iff

.. math:: \\tilde v = \\sum_{l=1}^{n-1} d_l\\, \\Xi^{(n-l)} + d_n\\, \\Xi
          - \\sum_{i=2}^{n} k_i \\sum_{l=1}^{i-1} d_l\\, \\Xi^{(i-1-l)} ,

which is Eq. (59) with its last terms ``d_{n,j} xi_j`` (not ``xi_j``-dot, as
printed; docs/control.md, "Eq. (59) derived and corrected"). Each ``xi_j`` is the
output of the prefilter (63), ``xi^(l) + k_{l-1} xi^(l-1) + ... + k_0 xi = k_l Delta_j``,
realised in controllable canonical form with states ``xi, xi', ..., xi^(l-1)``.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (56)-(64), (68), (69).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from heliafc.control.hinf import Channel, check_gain

__all__ = [
    "AfcSystem",
    "Prefilter",
    "build_afc",
    "discretize",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Prefilter:
    """Prefilter (63) for one disturbance component.

    ``xi^(l) + k_{l-1} xi^(l-1) + ... + k_1 xi' + k_0 xi = k_l Delta``.

    Parameters
    ----------
    den : tuple of float
        ``(k_0, k_1, ..., k_{l-1})``: coefficients of the monic denominator
        ``s^l + k_{l-1} s^{l-1} + ... + k_0``; its length is the order l.
    gain : float
        ``k_l``. Zero DC gain of (64) needs ``k_l = -k_0``.

    References
    ----------
    Eq. (63), (64).
    """

    den: tuple[float, ...]
    gain: float

    def __post_init__(self) -> None:
        den = tuple(float(c) for c in self.den)
        object.__setattr__(self, "den", den)
        object.__setattr__(self, "gain", float(self.gain))
        if len(den) < 1:
            raise ValueError("Prefilter: den needs at least one coefficient (order >= 1)")
        if not all(math.isfinite(c) for c in (*den, self.gain)):
            raise ValueError("Prefilter: coefficients must be finite")
        roots = np.roots(self.denominator)
        if np.any(roots.real >= 0.0):
            raise ValueError(
                f"Prefilter: denominator {self.denominator.tolist()} is not Hurwitz (roots {roots})"
            )

    @classmethod
    def binomial(cls, order: int, cutoff: float) -> Prefilter:
        """``Theta = -cutoff^l / (s + cutoff)^l Delta``: zero DC gain of (64), Eq. (68) form."""
        if order < 1 or not cutoff > 0.0:
            raise ValueError("Prefilter.binomial: order >= 1 and cutoff > 0 required")
        poly = np.poly(np.full(order, -float(cutoff)))  # highest power first, monic
        return cls(tuple(float(c) for c in poly[:0:-1]), -(float(cutoff) ** order))

    @property
    def order(self) -> int:
        """Filter order l."""
        return len(self.den)

    @property
    def denominator(self) -> FloatArray:
        """``[1, k_{l-1}, ..., k_0]`` (numpy.polyval order)."""
        return np.array((1.0, *self.den[::-1]))

    def theta_response(self, s: complex | npt.ArrayLike) -> npt.NDArray[np.complex128]:
        """``Theta(s) / Delta(s) = k_l / (s^l + ... + k_0)``, Eq. (63)."""
        s_ = np.asarray(s, dtype=complex)
        return np.asarray(self.gain / np.polyval(self.denominator, s_), dtype=complex)

    def rejection_response(self, s: complex | npt.ArrayLike) -> npt.NDArray[np.complex128]:
        """``(Theta + Delta)(s) / Delta(s)`` of Eq. (64)."""
        s_ = np.asarray(s, dtype=complex)
        den = np.polyval(self.denominator, s_)
        return np.asarray((den + self.gain) / den, dtype=complex)  # Eq. (64)

    @property
    def dc_rejection(self) -> float:
        """``(k_0 + k_l) / k_0``: the fraction of a constant disturbance left (Eq. 64 at s=0)."""
        return (self.den[0] + self.gain) / self.den[0]

    def state_space(self) -> tuple[FloatArray, FloatArray]:
        """Controllable canonical form ``(A, b)``, states ``[xi, xi', ..., xi^(l-1)]``.

        References
        ----------
        Eq. (63).
        """
        n = self.order
        A = np.eye(n, k=1)
        A[-1, :] = -np.asarray(self.den)  # Eq. (63)
        b = np.zeros((n, 1))
        b[-1, 0] = self.gain  # Eq. (63)
        return A, b


@dataclass(frozen=True, eq=False)
class AfcSystem:
    """The AFC controller ``z' = Az z + Bz Delta``, ``v~ = Cz z``, ``Theta = Ctheta z``.

    Attributes
    ----------
    channel : str
        Channel name.
    K : ndarray, shape (nbar, n)
        The H-infinity gain the correction was built for (its k_i enter v~).
    prefilters : tuple of Prefilter
        One per disturbance component.
    Az : ndarray, shape (nz, nz)
        Block-diagonal prefilter dynamics (63).
    Bz : ndarray, shape (nz, mbar)
        Disturbance input.
    Cz : ndarray, shape (nbar, nz)
        ``v~`` of Eq. (59) (corrected), strictly proper.
    Ctheta : ndarray, shape (mbar, nz)
        ``Theta = [xi_1, ..., xi_m]`` (Eq. 61).
    offsets : tuple of int
        Index in z of ``xi_j`` (``xi_j^(r)`` is at ``offsets[j] + r``).

    References
    ----------
    Eq. (59), (61), (63).
    """

    channel: str
    K: FloatArray
    prefilters: tuple[Prefilter, ...]
    Az: FloatArray
    Bz: FloatArray
    Cz: FloatArray
    Ctheta: FloatArray
    offsets: tuple[int, ...]

    @property
    def nz(self) -> int:
        """Number of prefilter states."""
        return int(self.Az.shape[0])


def build_afc(channel: Channel, K: npt.ArrayLike, prefilters: Sequence[Prefilter]) -> AfcSystem:
    """Assemble the AFC controller of Eq. (59), (63) for a channel and gain.

    ``v~ = sum_{l<n} d_l Xi^(n-l) + d_n Xi - sum_{i=2}^n k_i sum_{l<i} d_l Xi^(i-1-l)``
    (Eq. 59 with ``d_{n,j} xi_j``; derivation in the module docstring and
    docs/control.md). Only derivatives of order below the filter order are
    states; a higher one would need feedthrough of Delta.

    Parameters
    ----------
    channel : Channel
        Eq. (35)-(41).
    K : array_like, shape (nbar, n)
        H-infinity gain ``[k_1, ..., k_n]``.
    prefilters : sequence of Prefilter
        One per column of D.

    Returns
    -------
    AfcSystem

    Raises
    ------
    ValueError
        Wrong number of prefilters, or a prefilter whose order is too low for
        the derivative of ``xi_j`` that v~ needs.

    References
    ----------
    Eq. (57)-(61), (63).
    """
    Km = check_gain(channel, K)
    pf = tuple(prefilters)
    if len(pf) != channel.mbar:
        raise ValueError(
            f"{channel.name} channel has {channel.mbar} disturbance components, "
            f"got {len(pf)} prefilters"
        )
    n, nbar = channel.nblocks, channel.nbar
    offsets = tuple(int(o) for o in np.cumsum([0] + [p.order for p in pf[:-1]]))
    nz = sum(p.order for p in pf)
    # coefficient (nbar x mbar column) of each derivative order r of Xi
    coef: dict[int, FloatArray] = {}

    def add(r: int, M: FloatArray) -> None:
        coef[r] = coef.get(r, np.zeros((nbar, channel.mbar))) + M

    for l in range(1, n):
        add(n - l, channel.D_block(l))  # Eq. (59): d_l Xi^(n-l)
    add(0, channel.D_block(n))  # Eq. (59) corrected: d_n Xi (docs/control.md, section 7)
    for i in range(2, n + 1):
        k_i = Km[:, (i - 1) * nbar : i * nbar]
        for l in range(1, i):
            add(i - 1 - l, -k_i @ channel.D_block(l))  # Eq. (59): -k_i d_l Xi^(i-1-l)
    Az = np.zeros((nz, nz))
    Bz = np.zeros((nz, channel.mbar))
    Cz = np.zeros((nbar, nz))
    Ctheta = np.zeros((channel.mbar, nz))
    for j, (p, o) in enumerate(zip(pf, offsets, strict=True)):
        a, b = p.state_space()
        Az[o : o + p.order, o : o + p.order] = a  # Eq. (63)
        Bz[o : o + p.order, j] = b[:, 0]
        Ctheta[j, o] = 1.0  # Eq. (61): Theta_j = xi_j
        for r, M in coef.items():
            col = M[:, j]
            if not np.any(col != 0.0):
                continue
            if r >= p.order:
                raise ValueError(
                    f"{channel.name} channel, disturbance component {j + 1}: v~ (Eq. 59) "
                    f"needs derivative {r} of xi_{j + 1}, but its prefilter has order "
                    f"{p.order}; derivative {p.order} would need feedthrough of Delta. "
                    f"Use a prefilter of order >= {r + 1}."
                )
            Cz[:, o + r] += col
    return AfcSystem(
        channel=channel.name,
        K=Km,
        prefilters=pf,
        Az=Az,
        Bz=Bz,
        Cz=Cz,
        Ctheta=Ctheta,
        offsets=offsets,
    )


def discretize(afc: AfcSystem, h: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretization of ``z' = Az z + Bz Delta``.

    ``expm([[Az, Bz], [0, 0]] h) = [[Phi, Gamma], [0, I]]`` so that
    ``z[k+1] = Phi z[k] + Gamma Delta[k]`` for Delta held constant over a step.

    Parameters
    ----------
    afc : AfcSystem
        Continuous controller.
    h : float
        Sample period, s.

    Returns
    -------
    Phi : ndarray, shape (nz, nz)
    Gamma : ndarray, shape (nz, mbar)
    """
    if not (math.isfinite(h) and h > 0.0):
        raise ValueError(f"sample period must be positive and finite, got {h}")
    nz, m = afc.Bz.shape
    M = np.zeros((nz + m, nz + m))
    M[:nz, :nz] = afc.Az
    M[:nz, nz:] = afc.Bz
    E = sla.expm(M * h)
    return np.ascontiguousarray(E[:nz, :nz]), np.ascontiguousarray(E[:nz, nz:])
