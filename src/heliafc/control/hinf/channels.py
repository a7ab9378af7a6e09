"""The error channels of Theorem 1 in the block-chain form (35)-(36), their closed loop
and DC gain (Eq. 56).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


def _frozen(a: npt.ArrayLike) -> FloatArray:
    out = np.array(a, dtype=np.float64)
    out.setflags(write=False)
    return out


# --------------------------------------------------------------------------- channels


@dataclass(frozen=True, eq=False)
class Channel:
    """One error channel in the block-chain form of Eq. (35)-(36).

    Parameters
    ----------
    name : str
        Label used in reports (``"position"``, ``"yaw"``).
    A : ndarray, shape (n, n)
        Block super-diagonal identity, ``n = nbar * nblocks``.
    B : ndarray, shape (n, nbar)
        ``[0; ...; 0; I]``.
    C : ndarray, shape (nbar, n)
        ``[I 0 ... 0]``: the output is the tracking error ``x_1``.
    D : ndarray, shape (n, mbar)
        Disturbance input matrix ``[(d_ij)]`` of Eq. (36).
    sigma : float
        Bound of the nonlinear uncertainty, ``||f(x)|| <= sigma ||x||`` (37).
    nbar : int
        Block size.
    nblocks : int
        Number of blocks (the relative degree of the chain).

    References
    ----------
    Eq. (35)-(41).
    """

    name: str
    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    sigma: float
    nbar: int
    nblocks: int

    def __post_init__(self) -> None:
        n = self.nbar * self.nblocks
        for label, arr, shape in (
            ("A", self.A, (n, n)),
            ("B", self.B, (n, self.nbar)),
            ("C", self.C, (self.nbar, n)),
        ):
            if np.shape(arr) != shape:
                raise ValueError(
                    f"Channel {self.name}: {label} has shape {np.shape(arr)}, expected {shape}"
                )
        if np.ndim(self.D) != 2 or np.shape(self.D)[0] != n:
            raise ValueError(f"Channel {self.name}: D must have {n} rows, got {np.shape(self.D)}")
        if not (math.isfinite(self.sigma) and self.sigma >= 0.0):
            raise ValueError(f"Channel {self.name}: sigma must be finite and >= 0")
        for label in ("A", "B", "C", "D"):
            object.__setattr__(self, label, _frozen(getattr(self, label)))

    @classmethod
    def chain(cls, name: str, nbar: int, nblocks: int, D: npt.ArrayLike, sigma: float) -> Channel:
        """Build a channel with the A, B, C of Eq. (36) and the given D and sigma."""
        n = nbar * nblocks
        A = np.asarray(np.kron(np.eye(nblocks, k=1), np.eye(nbar)), dtype=np.float64)  # Eq. (36)
        B = np.zeros((n, nbar))
        B[-nbar:, :] = np.eye(nbar)  # Eq. (36)
        C = np.zeros((nbar, n))
        C[:, :nbar] = np.eye(nbar)  # Eq. (36)
        return cls(name, A, B, C, np.asarray(D, dtype=float), float(sigma), nbar, nblocks)

    @property
    def n(self) -> int:
        """State dimension ``nbar * nblocks``."""
        return self.nbar * self.nblocks

    @property
    def mbar(self) -> int:
        """Number of disturbance components."""
        return int(self.D.shape[1])

    @property
    def shift(self) -> float:
        """The shift ``(1 + sigma^2) / 2`` of Eq. (53)-(54)."""
        return 0.5 * (1.0 + self.sigma**2)

    def D_block(self, i: int) -> FloatArray:
        """Block row ``i`` (1-based, as in the paper) of D, shape (nbar, mbar): ``d_{i,.}``."""
        if not 1 <= i <= self.nblocks:
            raise IndexError(f"block index {i} outside 1..{self.nblocks}")
        return self.D[(i - 1) * self.nbar : i * self.nbar, :]

    def K_block(self, K: npt.ArrayLike, i: int) -> FloatArray:
        """Block ``k_i`` (1-based) of ``K = [k_1, ..., k_n]``, shape (nbar, nbar)."""
        Km = check_gain(self, K)
        return Km[:, (i - 1) * self.nbar : i * self.nbar]

    def axis_channel(self) -> Channel | None:
        """The single-axis channel if ``D = kron(Dbar, I_nbar)``, else None.

        The position channel is three identical decoupled chains; its LMI can
        be solved on one axis and expanded with ``kron(k, I3)``.
        """
        if self.nbar == 1:
            return self
        if self.mbar % self.nbar:
            return None
        Dbar = self.D[:: self.nbar, :: self.nbar]
        if not np.array_equal(np.kron(Dbar, np.eye(self.nbar)), self.D):
            return None
        return Channel.chain(f"{self.name} (one axis)", 1, self.nblocks, Dbar, self.sigma)


def position_channel() -> Channel:
    """Position error channel, Eq. (32), (38), (39).

    State ``x = [e1, e1', e3, e4]`` (12), disturbance ``[Delta1, Delta2]`` (6)
    entering ``e1'' = e3 + Delta1`` (block 2) and ``e4' = v1 + Delta2``
    (block 4); ``sigma = sqrt(3)``.

    References
    ----------
    Eq. (32), (36), (38), (39).
    """
    Dbar = np.zeros((4, 2))
    Dbar[1, 0] = 1.0  # Eq. (32): e1'' = e3 + Delta1
    Dbar[3, 1] = 1.0  # Eq. (32): e4' = v1 + Delta2
    return Channel.chain("position", 3, 4, np.kron(Dbar, np.eye(3)), math.sqrt(3.0))  # Eq. (39)


def yaw_channel() -> Channel:
    """Yaw error channel, Eq. (33), (40), (41): ``x = [e2, e2']``, ``D = [0; 1]``, sigma 0.

    References
    ----------
    Eq. (33), (40), (41).
    """
    return Channel.chain("yaw", 1, 2, [[0.0], [1.0]], 0.0)  # Eq. (40), (41)


def check_gain(channel: Channel, K: npt.ArrayLike) -> FloatArray:
    """Return K as a float array of shape (nbar, n) or raise ValueError naming the shape."""
    Km = np.atleast_2d(np.asarray(K, dtype=float))
    if Km.shape != (channel.nbar, channel.n):
        raise ValueError(
            f"gain for the {channel.name} channel must have shape "
            f"({channel.nbar}, {channel.n}), got {Km.shape}"
        )
    if not np.all(np.isfinite(Km)):
        raise ValueError(f"gain for the {channel.name} channel has non-finite entries")
    return Km


def closed_loop(channel: Channel, K: npt.ArrayLike, shifted: bool = False) -> FloatArray:
    """``A + B K`` (Eq. 56 with ``v~ = 0``), plus ``(1 + sigma^2)/2 I`` if shifted (Eq. 54)."""
    Km = check_gain(channel, K)
    Acl = channel.A + channel.B @ Km
    if shifted:
        Acl = Acl + channel.shift * np.eye(channel.n)  # Eq. (54)
    return Acl


# --------------------------------------------------------------------------- DC gain


def dc_gain(channel: Channel, K: npt.ArrayLike) -> FloatArray:
    """Steady tracking error per unit constant disturbance, ``-C (A + B K)^-1 D``.

    Computed from the unshifted closed loop ``x' = (A + B K) x + D Delta``
    (Eq. 56 with ``v~ = 0``): ``y_ss = -C (A + B K)^-1 D Delta``. For the paper's
    K1 this is ``k3/k1 = 347.9/4173.8 = 0.0834`` per unit Delta1 and ``-1/k1``
    per unit Delta2 on each axis; for K2 it is ``-1/k1 = 1/2.53`` (docs/control.md,
    section 6).

    Returns
    -------
    ndarray, shape (nbar, mbar)

    References
    ----------
    Eq. (32), (33), (56); :func:`dc_gain_formula` for the closed form.
    """
    Acl = closed_loop(channel, K)
    return np.asarray(-channel.C @ np.linalg.solve(Acl, channel.D), dtype=float)


def dc_gain_formula(channel: Channel, K: npt.ArrayLike) -> FloatArray:
    """Closed form of :func:`dc_gain` for the block chain.

    In steady state block rows ``i < n`` give ``x_{i+1} = -d_i Delta`` and the
    last row ``0 = sum_i k_i x_i + d_n Delta``, so

    .. math:: y_{ss} = k_1^{-1}\\Big(\\sum_{i=2}^{n} k_i d_{i-1} - d_n\\Big)\\Delta .

    References
    ----------
    Eq. (36), (56).
    """
    acc = -channel.D_block(channel.nblocks)
    for i in range(2, channel.nblocks + 1):
        acc = acc + channel.K_block(K, i) @ channel.D_block(i - 1)
    return np.asarray(np.linalg.solve(channel.K_block(K, 1), acc), dtype=float)
