"""LQR on the hover linearization of the design model: weights, gain, the tuning rule.

``u = u_hover - K (xi - xi_ref)`` minimises
``J = int (dxi^T Q dxi + du^T R du) dt`` on ``dxi' = A dxi + B du``
(:mod:`heliafc.control.hover_linearization`), ``K = R^-1 B^T S`` with S the
stabilising solution of the algebraic Riccati equation (python-control
``control.lqr``).

Weights (Bryson's rule): ``Q = diag(w_i / xi_max_i^2)``, ``R =
diag(1 / u_max_j^2)``, ``u_max`` the half-width of each input's range (75)
and ``w_i`` one scalar ``rho`` on the three position errors, 1 elsewhere.
The state scales ``xi_max`` (:func:`bryson_maxima`) are those of a response
of amplitude ``p0`` = 1 m in position and ``psi0`` = 0.1 rad in yaw (the
initial offsets of the paper's experiments, Sec. V) at the channel's
bandwidth ``w``: the k-th derivative of position scales as ``w^k p0``, so
velocity ``w p0``, tilt ``w^2 p0 / g`` (acceleration over g), tilt rate
``w^3 p0 / g``; yaw rate ``w_yaw psi0``. Weights of one time scale per
channel; with independent guesses (say 1 m/s, 0.2 rad, 1 rad/s) the gain
that reaches the position bandwidth asks for about 1 rad of tilt per metre
of error and the paper's 1 m initial offset overturns the vehicle.

Tuning rule (the fairness rule of :mod:`heliafc.control.controllers.tuning`):
``rho`` is found by a root search in ``log rho`` so that the slowest
closed-loop pole magnitude of the position modes equals the paper's position
bandwidth. A mode is a yaw mode when the participation factors (Perez-Arriaga
et al. 1982: ``|l_ik r_ki|`` of the left and right eigenvectors, summing to
one over the states k of mode i) of psi and r add up to more than one half;
every other mode is a position mode (translation and attitude: the paper's
position channel holds the attitude too, as e3 and e4). The yaw poles follow
from the weights and are reported (the slowest lands near ``-r_max /
psi_max = -w_yaw``, the zero of the weighted yaw output).

References
----------
Anderson, B. D. O., Moore, J. B., Optimal Control: Linear Quadratic Methods,
Prentice Hall, 1990. Bryson, A. E., Ho, Y.-C., Applied Optimal Control, 1975
(Sec. 5.4). Perez-Arriaga, I. J., Verghese, G. C., Schweppe, F. C.,
"Selective modal analysis", IEEE Trans. PAS 101(9), 1982.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from heliafc.control.hover_linearization import hover_linearization
from heliafc.params import Helicopter

__all__ = [
    "LqrDesign",
    "P0",
    "PSI0",
    "bryson_maxima",
    "design_lqr",
    "input_max",
    "lqr_gain",
    "position_bandwidth",
    "weights",
    "yaw_modes",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

#: Amplitudes of the Bryson scales: position (m) and yaw (rad), the initial offsets of the
#: paper's experiments (Sec. V).
P0, PSI0 = 1.0, 0.1
#: The states the scalar weight multiplies (position errors).
_POSITION = (0, 1, 2)
_YAW = (8, 11)


def input_max(helicopter: Helicopter) -> FloatArray:
    """Half-width of each input's range (75), rad: Bryson's ``u_max``."""
    lo, hi = np.asarray(helicopter.limits.lower), np.asarray(helicopter.limits.upper)
    return np.asarray(0.5 * (hi - lo), dtype=float)


def bryson_maxima(
    bw_position: float, bw_yaw: float, g: float, p0: float = P0, psi0: float = PSI0
) -> FloatArray:
    """The 12 state scales ``xi_max`` of the module docstring (m, m/s, rad, rad/s)."""
    w, tilt = bw_position, bw_position**2 * p0 / g
    return np.array(
        [p0, p0, p0, w * p0, w * p0, w * p0, tilt, tilt, psi0, w * tilt, w * tilt, bw_yaw * psi0]
    )


def weights(
    state_max: npt.ArrayLike, u_max: npt.ArrayLike, rho: float
) -> tuple[FloatArray, FloatArray]:
    """Bryson's Q (12, 12) and R (4, 4), with ``rho`` on the position errors."""
    q = 1.0 / np.asarray(state_max, dtype=float) ** 2
    q[list(_POSITION)] *= rho
    return np.diag(q), np.diag(1.0 / np.asarray(u_max, dtype=float) ** 2)


def lqr_gain(
    A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray
) -> tuple[FloatArray, ComplexArray]:
    """(K (4, 12), closed-loop poles of A - B K) by python-control ``control.lqr``."""
    import control

    K, _, poles = control.lqr(A, B, Q, R)
    return np.asarray(K, dtype=float), np.asarray(poles, dtype=complex)


def yaw_modes(Acl: FloatArray) -> tuple[ComplexArray, npt.NDArray[np.bool_]]:
    """(eigenvalues of ``Acl``, mask of the yaw modes by participation factors)."""
    lam, V = np.linalg.eig(Acl)
    L = np.linalg.inv(V)  # rows: left eigenvectors, L V = I
    part = np.abs(L.T * V)  # part[k, i] = |l_ik r_ki|
    part /= part.sum(axis=0)
    return lam.astype(complex), part[list(_YAW)].sum(axis=0) > 0.5


def position_bandwidth(Acl: FloatArray) -> float:
    """Slowest closed-loop pole magnitude of the position modes of ``Acl``, rad/s."""
    lam, yaw = yaw_modes(Acl)
    return float(np.min(np.abs(lam[~yaw])))


@dataclass(frozen=True, eq=False)
class LqrDesign:
    """An LQR design on the hover linearization.

    Attributes
    ----------
    A, B : ndarray
        Hover linearization (12 x 12, 12 x 4).
    K : ndarray, shape (4, 12)
        Gain, ``u = u_hover - K dxi``.
    rho : float
        Weight on the position errors.
    Q, R : ndarray
        The weights.
    state_max, u_max : ndarray
        Bryson's excursions.
    poles : ndarray
        Closed-loop poles from ``control.lqr``.
    """

    A: FloatArray
    B: FloatArray
    K: FloatArray
    rho: float
    Q: FloatArray
    R: FloatArray
    state_max: FloatArray
    u_max: FloatArray
    poles: ComplexArray

    @property
    def closed_loop(self) -> FloatArray:
        """``A - B K``."""
        return np.asarray(self.A - self.B @ self.K, dtype=float)

    @property
    def bandwidth(self) -> float:
        """Slowest pole magnitude of the position modes, rad/s."""
        return position_bandwidth(self.closed_loop)


def design_lqr(
    helicopter: Helicopter,
    bw_position: float,
    bw_yaw: float,
    state_max: npt.ArrayLike | None = None,
) -> LqrDesign:
    """The LQR gain whose position modes' slowest pole magnitude is ``bw_position`` rad/s.

    ``state_max`` defaults to :func:`bryson_maxima` at (``bw_position``,
    ``bw_yaw``). Brent's root search (``scipy.optimize.brentq``) in
    ``log10 rho`` to 1e-12, bracketed from ``rho = 1`` by factors of 10.

    Raises
    ------
    ValueError
        If no ``rho`` in [1e-6, 1e12] reaches ``bw_position``.
    """
    A, B, _ = hover_linearization(helicopter)
    xmax = (
        bryson_maxima(bw_position, bw_yaw, helicopter.g)
        if state_max is None
        else np.asarray(state_max, dtype=float)
    )
    umax = input_max(helicopter)
    target = bw_position

    def excess(log_rho: float) -> float:
        Q, R = weights(xmax, umax, 10.0**log_rho)
        K, _ = lqr_gain(A, B, Q, R)
        return position_bandwidth(A - B @ K) - target

    lo = hi = 0.0
    while excess(lo) > 0.0:
        lo -= 1.0
        if lo < -6.0:
            raise ValueError(f"no position weight down to 1e-6 is as slow as {target:g} rad/s")
    while excess(hi) < 0.0:
        hi += 1.0
        if hi > 12.0:
            raise ValueError(f"no position weight up to 1e12 reaches {target:g} rad/s")
    log_rho = float(brentq(excess, lo, hi, xtol=1e-12)) if lo < hi else lo
    rho = 10.0**log_rho
    Q, R = weights(xmax, umax, rho)
    K, poles = lqr_gain(A, B, Q, R)
    if not (math.isfinite(rho) and np.all(poles.real < 0.0)):
        raise ValueError("the LQR closed loop is not stable")
    return LqrDesign(A, B, K, rho, Q, R, xmax, umax, poles)
