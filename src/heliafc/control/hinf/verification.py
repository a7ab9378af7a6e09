"""The independent verifier of Theorem 1: poles, the norm by two methods, and a
bounded-real certificate P for inequality (42)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from heliafc.control.hinf.channels import Channel, _frozen, check_gain, closed_loop
from heliafc.control.hinf.norms import _control_peak, hinf_norm_hamiltonian, hinf_norm_sweep

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


def _solve(prob: object) -> str:
    """Solve with Clarabel, falling back to SCS; return the solver name used."""
    import cvxpy as cp

    assert isinstance(prob, cp.Problem)
    for solver in ("CLARABEL", "SCS"):
        kwargs = {"eps": 1e-9, "max_iters": 200000} if solver == "SCS" else {}
        try:
            with warnings.catch_warnings():
                # "optimal_inaccurate" is reported in the result's status instead
                warnings.simplefilter("ignore", UserWarning)
                prob.solve(solver=solver, **kwargs)
        except cp.error.SolverError:
            continue
        if prob.status in ("optimal", "optimal_inaccurate"):
            return solver
    return "none"


# --------------------------------------------------------------------------- verification


@dataclass(frozen=True, eq=False)
class Verification:
    """Independent check of Theorem 1 for one gain (no LMI involved in ``passes``).

    Attributes
    ----------
    channel : str
        Channel name.
    K : ndarray
        The gain checked.
    gamma : float
        Required L2 gain bound.
    poles : ndarray
        Eigenvalues of ``A + B K`` (unshifted closed loop), sorted.
    shifted_poles : ndarray
        Eigenvalues of ``A + B K + (1 + sigma^2)/2 I`` (Eq. 54).
    stable : bool
        Unshifted closed loop Hurwitz.
    shifted_hurwitz : bool
        Shifted closed loop Hurwitz (necessary for Theorem 1).
    norm_hamiltonian : float
        H-inf norm of (Acl_shift, D, C) by the level-set iteration (inf if not Hurwitz).
    norm_bracket : tuple of float
        Its bracket.
    norm_sweep : float
        The same norm by the refined frequency sweep.
    w_peak : float
        Frequency of the sweep's peak, rad/s.
    norm_control : float
        Peak singular value from python-control's frequency response near w_peak.
    passes : bool
        ``shifted_hurwitz and norm_hamiltonian <= gamma (1 + tol)``.
    certificate : ndarray or None
        A P > 0 satisfying inequality (42), if requested and found.
    certificate_max_eig : float
        Largest eigenvalue of the left side of (42) at that P (nan if none).
    """

    channel: str
    K: FloatArray
    gamma: float
    poles: ComplexArray
    shifted_poles: ComplexArray
    stable: bool
    shifted_hurwitz: bool
    norm_hamiltonian: float
    norm_bracket: tuple[float, float]
    norm_sweep: float
    w_peak: float
    norm_control: float
    passes: bool
    certificate: FloatArray | None = None
    certificate_max_eig: float = float("nan")

    @property
    def norm_relative_difference(self) -> float:
        """``|norm_sweep - norm_hamiltonian| / norm_hamiltonian`` (nan if infinite)."""
        if not math.isfinite(self.norm_hamiltonian) or self.norm_hamiltonian == 0.0:
            return float("nan")
        return abs(self.norm_sweep - self.norm_hamiltonian) / self.norm_hamiltonian


def _sorted_eig(M: FloatArray) -> ComplexArray:
    ev = np.linalg.eigvals(M).astype(complex)
    return ev[np.lexsort((ev.imag, ev.real))]


def verify(
    channel: Channel,
    K: npt.ArrayLike,
    gamma: float = 1.0,
    tol: float = 1e-6,
    certificate: bool = False,
) -> Verification:
    """Check Theorem 1 for ``v = K x`` without reusing LMI (55).

    Theorem 1 (inequality 42) holds iff the shifted closed loop
    ``Acl = A + B K + (1 + sigma^2)/2 I`` is Hurwitz and
    ``||C (sI - Acl)^-1 D||_inf <= gamma`` (bounded-real lemma with
    ``P~ = 2 P``, docs/control.md). Both norm methods are reported.

    Parameters
    ----------
    channel : Channel
        Eq. (35)-(41).
    K : array_like, shape (nbar, n)
        State-feedback gain.
    gamma : float
        L2 gain bound of Theorem 1.
    tol : float
        Relative tolerance on the norm test.
    certificate : bool
        Also search, with cvxpy, for ``P > 0`` satisfying inequality (42)
        directly (a third, LMI-based opinion; not used in ``passes``).

    Returns
    -------
    Verification

    References
    ----------
    Theorem 1, Eq. (42), (53), (54).
    """
    Km = check_gain(channel, K)
    Acl = closed_loop(channel, Km)
    Acl_s = closed_loop(channel, Km, shifted=True)  # Eq. (54)
    poles, shifted = _sorted_eig(Acl), _sorted_eig(Acl_s)
    hurwitz = bool(np.all(shifted.real < 0.0))
    if hurwitz:
        nh, lo, hi = hinf_norm_hamiltonian(Acl_s, channel.D, channel.C)
        ns, w_peak = hinf_norm_sweep(Acl_s, channel.D, channel.C)
        nc = _control_peak(Acl_s, channel.D, channel.C, w_peak)
    else:
        nh = lo = hi = ns = nc = math.inf
        w_peak = float("nan")
    P: FloatArray | None = None
    max_eig = float("nan")
    if certificate:
        P, max_eig = bounded_real_certificate(channel, Km, gamma)
    return Verification(
        channel=channel.name,
        K=_frozen(Km),
        gamma=float(gamma),
        poles=poles,
        shifted_poles=shifted,
        stable=bool(np.all(poles.real < 0.0)),
        shifted_hurwitz=hurwitz,
        norm_hamiltonian=nh,
        norm_bracket=(lo, hi),
        norm_sweep=ns,
        w_peak=w_peak,
        norm_control=nc,
        passes=hurwitz and nh <= gamma * (1.0 + tol),
        certificate=P,
        certificate_max_eig=max_eig,
    )


def lyapunov_residual(channel: Channel, K: npt.ArrayLike, P: npt.ArrayLike, gamma: float) -> float:
    """Largest eigenvalue of the left side of inequality (42) at a given P.

    References
    ----------
    Eq. (42).
    """
    Km = check_gain(channel, K)
    P_ = np.asarray(P, dtype=float)
    Acl = closed_loop(channel, Km)
    D, C = channel.D, channel.C
    lhs = (
        P_ @ Acl
        + Acl.T @ P_
        + (1.0 + channel.sigma**2) * P_
        + (2.0 / gamma**2) * P_ @ D @ D.T @ P_
        + 0.5 * C.T @ C
    )  # Eq. (42)
    return float(np.max(np.linalg.eigvalsh(0.5 * (lhs + lhs.T))))


def bounded_real_certificate(
    channel: Channel, K: npt.ArrayLike, gamma: float = 1.0, eps: float = 1e-9
) -> tuple[FloatArray | None, float]:
    """Search a ``P > 0`` satisfying inequality (42) for a fixed K (cvxpy + Clarabel).

    (42) is written as the LMI
    ``[[P Acl + Acl^T P + (1 + sigma^2) P + C^T C / 2, P D], [D^T P, -gamma^2/2 I]] <= t I``
    (Schur complement of the ``2/gamma^2 P D D^T P`` term), minimising ``t``
    (the most strictly feasible P, which keeps the solver away from the
    boundary); a P is returned only if ``t <= 0``.

    Returns
    -------
    P : ndarray or None
        The certificate, or None if the solver found none.
    max_eig : float
        Largest eigenvalue of the left side of (42) at P, computed with numpy
        (nan if no P).

    References
    ----------
    Theorem 1, Eq. (42).
    """
    import cvxpy as cp

    Km = check_gain(channel, K)
    n, m = channel.n, channel.mbar
    Acl_s = closed_loop(channel, Km, shifted=True)
    D, C = channel.D, channel.C
    P = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    top = P @ Acl_s + Acl_s.T @ P + 0.5 * C.T @ C  # Eq. (42) = Eq. (53)
    M = cp.bmat([[top, P @ D], [D.T @ P, -(gamma**2 / 2.0) * np.eye(m)]])
    cons = [0.5 * (M + M.T) << t * np.eye(n + m), P >> eps * np.eye(n)]
    prob = cp.Problem(cp.Minimize(t), cons)
    _solve(prob)
    if P.value is None or t.value is None or float(t.value) > 0.0:
        return None, float("nan")
    Pv = np.asarray(0.5 * (P.value + P.value.T), dtype=float)
    return Pv, lyapunov_residual(channel, Km, Pv, gamma)
