"""H-infinity state feedback with integral action: Theorem 1 on the augmented channels.

Each feedback-linearized channel of Eq. (35)-(36) gets the integral of its
output (the tracking error) as ``nbar`` more states in front of the chain,

.. math:: \\dot\\zeta = y = C x, \\qquad
          x_a = [\\zeta; x], \\qquad \\dot x_a = A_a x_a + B_a v + f(x) + D_a \\Delta,

with ``A_a`` again the block super-diagonal identity (one more block), ``B_a
= [0; B]``, ``D_a = [0; D]`` (the same disturbance input) and ``C_a = [0, C]``
(the same output: the tracking error). ``||f(x)|| <= sigma ||x|| <= sigma
||x_a||``, so the uncertainty bound (37) holds with the same sigma and
Theorem 1, i.e. LMI (55), applies unchanged to ``(A_a, B_a, C_a, D_a,
sigma)``. ``v = K_a x_a = K_I zeta + K x``.

**Decay constraint.** LMI (55) is written for the shifted plant ``A + s I``,
``s = (1 + sigma^2) / 2`` (Eq. 54): it forces every closed-loop pole left of
``-s`` and the ``s``-shifted loop's norm below gamma. Solving it at a larger
shift ``alpha >= s`` (:func:`synthesize_decay`; the same LMI with the bound
``sigma_alpha = sqrt(2 alpha - 1)``) adds the decay-rate region ``Re lambda <
-alpha`` with the same X. Because ``G_s(j w) = G_alpha(j w + alpha - s)`` and
the norm of a stable transfer function is its peak over the closed right
half-plane, the certificate at ``alpha`` implies Theorem 1 at the true sigma,
which :func:`heliafc.control.hinf.verify` checks on the true channel.
The objective is that of :func:`heliafc.control.hinf.synthesize` (``peak``:
the least control effort certified); it leaves the integrator pole near
``-2 alpha``, so ``alpha`` sets the bandwidth, and :func:`design_channel`
bisects it until the slowest closed-loop pole magnitude equals the target
(the fairness rule of :mod:`heliafc.control.controllers.tuning`).

Offline code: numpy / cvxpy + Clarabel through :mod:`heliafc.control.hinf`.

References
----------
He and Han (2010), Eq. (35)-(55), Theorem 1. Boyd, S., El Ghaoui, L., Feron,
E., Balakrishnan, V., Linear Matrix Inequalities in System and Control Theory,
SIAM, 1994 (Sec. 7.2: decay rate). Chilali, M., Gahinet, P., "H-infinity
design with pole placement constraints: an LMI approach", IEEE TAC 41(3), 1996.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from heliafc.control import hinf

__all__ = [
    "IntegralDesign",
    "augmented_channel",
    "axis_gain",
    "design_channel",
    "equilibration",
    "slowest_pole",
    "synthesize_decay",
]

FloatArray = npt.NDArray[np.float64]

#: Tolerance on alpha, relative to the target, of the root search.
_ALPHA_XTOL = 1e-6


def augmented_channel(base: hinf.Channel) -> hinf.Channel:
    """``base`` with the integral of its output prepended: state ``[zeta, x]``.

    Returns the channel ``(A_a, B_a, C_a, D_a, sigma)`` of the module
    docstring (``nblocks + 1`` blocks of ``nbar``). ``C_a = [0, C]`` keeps the
    tracking error as the output, so the result must not be rebuilt by
    :meth:`~heliafc.control.hinf.Channel.chain` (whose C picks the first
    block): :func:`design_channel` solves one axis itself.
    """
    nb, n, m = base.nbar, base.n, base.mbar
    A = np.zeros((n + nb, n + nb))
    A[:nb, nb:] = base.C  # zeta' = y
    A[nb:, nb:] = base.A
    B = np.vstack([np.zeros((nb, nb)), base.B])
    C = np.hstack([np.zeros((nb, nb)), base.C])
    D = np.vstack([np.zeros((nb, m)), base.D])
    return hinf.Channel(
        f"{base.name} + integral", A, B, C, D, base.sigma, base.nbar, base.nblocks + 1
    )


def slowest_pole(channel: hinf.Channel, K: npt.ArrayLike) -> float:
    """Slowest closed-loop pole magnitude ``min |lambda(A + B K)|``, rad/s."""
    return float(np.min(np.abs(np.linalg.eigvals(hinf.closed_loop(channel, K)))))


def synthesize_decay(
    axis: hinf.Channel,
    alpha: float,
    state_scale: npt.ArrayLike,
    input_scale: float,
    gamma: float = 1.0,
) -> tuple[FloatArray, hinf.SynthesisResult]:
    """LMI (55) for a one-axis channel at the shift ``alpha`` (decay rate), ``objective="peak"``.

    The problem is handed to :func:`heliafc.control.hinf.synthesize` in
    scaled coordinates ``x' = T x``, ``v' = v / b`` (``T = diag(state_scale)``,
    ``b = input_scale``): an exact change of variables (poles, norms and the
    minimiser of the peak objective are unchanged, the peak bound is divided
    by ``b``) that only conditions the solver's problem (:func:`equilibration`).

    Returns
    -------
    K : ndarray, shape (1, n)
        The gain in the channel's own coordinates, ``b K' T``.
    result : SynthesisResult
        The solver's result in the scaled coordinates.
    """
    if axis.nbar != 1:
        raise ValueError(f"synthesize_decay needs a one-axis channel, got nbar = {axis.nbar}")
    if not alpha >= axis.shift:
        raise ValueError(f"alpha = {alpha:g} is below the shift {axis.shift:g} of Eq. (54)")
    t = np.asarray(state_scale, dtype=float)
    T, Tinv, b = np.diag(t), np.diag(1.0 / t), float(input_scale)
    scaled = hinf.Channel(
        f"{axis.name}, decay {alpha:.6g}",
        T @ axis.A @ Tinv,
        b * (T @ axis.B),
        axis.C @ Tinv,
        T @ axis.D,
        math.sqrt(2.0 * alpha - 1.0),  # shift (1 + sigma_alpha^2) / 2 = alpha
        1,
        axis.n,
    )
    res = hinf.synthesize(scaled, gamma=gamma, objective="peak")
    return np.asarray(b * res.K @ T, dtype=float), res


def equilibration(axis: hinf.Channel, scale: float, gamma: float = 1.0) -> tuple[FloatArray, float]:
    """State and input scaling for :func:`synthesize_decay` on ``axis``.

    First pass at the channel's own shift, time-scaled by ``scale`` (state
    ``i`` divided by ``scale^(i-1)``, the input by ``scale^n``: entries of
    order ``scale`` instead of ``scale^n``); then ``T = diag(X_ii)^(-1/2)`` of
    that solution (in the channel's coordinates) and ``b`` = its peak bound, so
    that X has a unit diagonal and the objective is of order one. Without
    this Clarabel stalls on the 5-state position chain, and a plain time
    scaling leaves the gain noisy at the 1e-3 level (X ill-conditioned).
    """
    t0 = scale ** -np.arange(axis.n, dtype=float)
    b0 = scale**axis.n
    _, res = synthesize_decay(axis, axis.shift, t0, b0, gamma)
    X = res.X / np.outer(t0, t0)  # back to the channel's coordinates
    return 1.0 / np.sqrt(np.diag(X)), b0 * res.peak_bound


@dataclass(frozen=True, eq=False)
class IntegralDesign:
    """An integral-action H-infinity design of one channel.

    Attributes
    ----------
    channel : Channel
        The augmented channel (all axes, the true sigma).
    K : ndarray, shape (nbar, n)
        ``K_a = [K_I, K]`` (``kron(k, I)`` for the position channel).
    k_axis : ndarray, shape (nblocks,)
        The one-axis gain ``[k_I, k_1, ..., k_n]``.
    alpha : float
        Shift (decay rate) the LMI was solved at.
    target : float
        Slowest closed-loop pole magnitude asked for, rad/s.
    gamma : float
        L2 gain bound of Theorem 1.
    synthesis : SynthesisResult
        The solver's result at ``alpha`` (scaled coordinates).
    verification : Verification
        :func:`heliafc.control.hinf.verify` of ``K`` on ``channel``.
    """

    channel: hinf.Channel
    K: FloatArray
    k_axis: FloatArray
    alpha: float
    target: float
    gamma: float
    synthesis: hinf.SynthesisResult
    verification: hinf.Verification

    @property
    def bandwidth(self) -> float:
        """The slowest closed-loop pole magnitude reached, rad/s."""
        return slowest_pole(self.channel, self.K)


def axis_gain(channel: hinf.Channel, k: npt.ArrayLike) -> FloatArray:
    """The full gain ``kron(k, I_nbar)`` of a per-axis gain ``k`` on ``channel``."""
    k_ = np.atleast_2d(np.asarray(k, dtype=float))
    return np.asarray(np.kron(k_, np.eye(channel.nbar)), dtype=float)


def design_channel(base: hinf.Channel, target: float, gamma: float = 1.0) -> IntegralDesign:
    """Integral-action gain of ``base`` whose slowest closed-loop pole magnitude is ``target``.

    Brent's root search (``scipy.optimize.brentq``, a safeguarded bisection)
    on the shift ``alpha`` of :func:`synthesize_decay`, bracketed by the
    channel's own shift (Eq. 54) and the first ``s + j target`` (j = 1, 2,
    ...) that is fast enough, to ``1e-6 target`` in alpha. The one-axis problem is solved (the position
    channel is three identical chains, ``D = kron(Dbar, I3)``) and the gain
    expanded with ``kron(k, I3)``; it is checked by
    :func:`heliafc.control.hinf.verify` on the full augmented channel.

    Raises
    ------
    ValueError
        If ``base`` is not a set of identical axes, or the least-effort gain at
        the channel's own shift is already faster than ``target``.
    RuntimeError
        If the gain fails the verification (it should not: see the module docstring).
    """
    axis = base.axis_channel()
    if axis is None:
        raise ValueError(f"the {base.name} channel is not a set of identical axes")
    aug_axis = augmented_channel(axis)
    channel = augmented_channel(base)

    t, b = equilibration(aug_axis, target, gamma)
    solved: dict[float, tuple[FloatArray, hinf.SynthesisResult]] = {}

    def excess(alpha: float) -> float:
        if alpha not in solved:
            solved[alpha] = synthesize_decay(aug_axis, alpha, t, b, gamma)
        return slowest_pole(aug_axis, solved[alpha][0]) - target

    lo = aug_axis.shift
    if excess(lo) > 0.0:
        raise ValueError(
            f"{base.name}: the least-effort integral gain at the shift {lo:g} of Eq. (54) is "
            f"already faster ({excess(lo) + target:.4g} rad/s) than the target {target:.4g} rad/s"
        )
    hi = next((lo + j * target for j in range(1, 9) if excess(lo + j * target) >= 0.0), None)
    if hi is None:
        raise ValueError(
            f"{base.name}: no shift up to {lo + 8 * target:g} reaches {target:.4g} rad/s"
        )
    alpha = float(brentq(excess, lo, hi, xtol=_ALPHA_XTOL * target))
    excess(alpha)
    k, res = solved[alpha]
    K = axis_gain(channel, k)
    check = hinf.verify(channel, K, gamma)
    if not check.passes:
        raise RuntimeError(f"{channel.name}: the gain at alpha = {alpha:g} fails Theorem 1")
    return IntegralDesign(channel, K, k.ravel().copy(), alpha, target, gamma, res, check)
