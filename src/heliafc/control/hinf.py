"""Nonlinear H-infinity state feedback of Sec. IV.A: channels, LMI synthesis, verification.

The error dynamics (32)-(33) are written in the block-chain form (35)-(36),

.. math:: \\dot x = A x + B v + f(x) + D \\Delta, \\quad y = C x, \\quad \\|f(x)\\| \\le \\sigma \\|x\\|,

and Theorem 1 asks for ``v = K x`` and ``P > 0`` with inequality (42). With
``P~ = 2 P`` that inequality is the bounded-real lemma for the *shifted* plant
(54), ``A + B K + (1 + sigma^2)/2 I``; so Theorem 1 holds iff the shifted closed
loop is Hurwitz and its H-infinity norm from ``Delta`` to ``y`` is at most
``gamma`` (see ``docs/control.md``). :func:`synthesize` solves LMI (55);
:func:`verify` checks the result *without* the LMI: poles, and the norm by a
Hamiltonian level-set iteration and by a refined frequency sweep
(cross-checked with python-control).

Everything here is offline code; it returns plain numpy arrays.

References
----------
He, Y. Q. and Han, J. D., "Acceleration-Feedback-Enhanced Robust Control of an
Unmanned Helicopter", JGCD 33(4), 2010, Eq. (35)-(55), Theorem 1.
Boyd, S., Balakrishnan, V., "A regularity result for the singular values of a
transfer matrix and a quadratically convergent algorithm for computing its
L-infinity norm", Systems & Control Letters 15, 1990.
Bruinsma, N. A., Steinbuch, M., "A fast algorithm to compute the H-infinity
norm of a transfer function matrix", Systems & Control Letters 14, 1990.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize_scalar

__all__ = [
    "Channel",
    "SynthesisResult",
    "Verification",
    "bounded_real_certificate",
    "check_gain",
    "closed_loop",
    "dc_gain",
    "dc_gain_formula",
    "format_report",
    "hinf_norm_bisection",
    "hinf_norm_hamiltonian",
    "hinf_norm_sweep",
    "lyapunov_residual",
    "position_channel",
    "synthesize",
    "verify",
    "yaw_channel",
]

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


# --------------------------------------------------------------------------- H-inf norms


def _sigma_max(A: FloatArray, B: FloatArray, C: FloatArray, w: float) -> float:
    """Largest singular value of ``C (j w I - A)^-1 B``."""
    n = A.shape[0]
    G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B.astype(complex))
    return float(np.linalg.svd(G, compute_uv=False)[0])


def _is_hurwitz(A: FloatArray) -> bool:
    return bool(np.all(np.linalg.eigvals(A).real < 0.0))


def _hamiltonian(A: FloatArray, B: FloatArray, C: FloatArray, g: float) -> FloatArray:
    """Hamiltonian matrix whose imaginary eigenvalues are the frequencies where sigma = g."""
    return np.block([[A, (B @ B.T) / g**2], [-C.T @ C, -A.T]])


def _imag_eigen_freqs(H: FloatArray, tol: float) -> FloatArray:
    """Sorted nonnegative frequencies w with j*w an eigenvalue of H (to tolerance)."""
    ev = np.linalg.eigvals(H)
    scale = max(1.0, float(np.max(np.abs(ev))))
    imag = ev[np.abs(ev.real) <= tol * scale]
    return np.sort(np.unique(np.round(np.abs(imag.imag), 12)))


def _initial_lower_bound(A: FloatArray, B: FloatArray, C: FloatArray) -> tuple[float, float]:
    """Lower bound from w = 0 and from the least damped pole frequency (Bruinsma-Steinbuch)."""
    cands = [0.0]
    ev = np.linalg.eigvals(A)
    if np.any(ev.imag != 0.0):
        ratios = np.abs(ev.imag / ev.real) / np.abs(ev)
        cands.append(float(np.abs(ev[int(np.argmax(ratios))])))
    else:
        cands.append(float(np.min(np.abs(ev))))
    vals = [_sigma_max(A, B, C, w) for w in cands]
    i = int(np.argmax(vals))
    return vals[i], cands[i]


def hinf_norm_hamiltonian(
    A: npt.ArrayLike,
    B: npt.ArrayLike,
    C: npt.ArrayLike,
    rtol: float = 1e-6,
    max_iter: int = 100,
    eig_tol: float = 1e-8,
) -> tuple[float, float, float]:
    """H-infinity norm of ``C (sI - A)^-1 B`` by the Hamiltonian level-set iteration.

    Boyd-Balakrishnan / Bruinsma-Steinbuch: with a lower bound ``g_lb`` (a
    singular value actually attained), test ``g = (1 + rtol) g_lb``: the
    Hamiltonian ``[[A, B B^T / g^2], [-C^T C, -A^T]]`` has imaginary
    eigenvalues ``j w_i`` exactly where ``sigma_max(G(j w)) = g``; if there are
    none, ``g`` is an upper bound and the bracket is ``[g_lb, g]``; otherwise
    ``g_lb`` is raised to the largest ``sigma_max`` at the midpoints of
    consecutive ``w_i``. Converges quadratically.

    Parameters
    ----------
    A, B, C : array_like
        Realization with A Hurwitz (no feedthrough).
    rtol : float
        Relative width of the returned bracket.
    max_iter : int
        Iteration limit.
    eig_tol : float
        Relative tolerance on the real part for an eigenvalue to count as imaginary.

    Returns
    -------
    norm : float
        Midpoint of the bracket.
    lower, upper : float
        The bracket, ``upper = (1 + rtol) lower``; the midpoint is within ``rtol/2``.

    Raises
    ------
    ValueError
        If A is not Hurwitz (the L2 gain is then infinite).

    References
    ----------
    Boyd and Balakrishnan (1990); Bruinsma and Steinbuch (1990).
    """
    A_, B_, C_ = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C))
    if not _is_hurwitz(A_):
        raise ValueError("A is not Hurwitz: the H-infinity norm (L2 gain) is infinite")
    lb, _ = _initial_lower_bound(A_, B_, C_)
    if lb == 0.0:
        lb = float(np.finfo(float).tiny)
    for _ in range(max_iter):
        g = (1.0 + rtol) * lb
        w = _imag_eigen_freqs(_hamiltonian(A_, B_, C_, g), eig_tol)
        if w.size == 0:
            return 0.5 * (lb + g), lb, g
        mids = 0.5 * (w[:-1] + w[1:]) if w.size > 1 else w
        new = max(_sigma_max(A_, B_, C_, float(m)) for m in mids)
        if new <= lb:  # eigenvalue tolerance artefact: no progress possible
            return 0.5 * (lb + g), lb, g
        lb = new
    raise RuntimeError("Hamiltonian H-infinity iteration did not converge")


def hinf_norm_bisection(
    A: npt.ArrayLike,
    B: npt.ArrayLike,
    C: npt.ArrayLike,
    rtol: float = 1e-6,
    eig_tol: float = 1e-8,
) -> float:
    """H-infinity norm by plain bisection on the Hamiltonian imaginary-eigenvalue test.

    ``g > ||G||_inf`` iff the Hamiltonian of :func:`hinf_norm_hamiltonian` has no
    imaginary eigenvalue. Used as a second opinion on the level-set iteration.

    References
    ----------
    Boyd and Balakrishnan (1990).
    """
    A_, B_, C_ = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C))
    if not _is_hurwitz(A_):
        raise ValueError("A is not Hurwitz: the H-infinity norm (L2 gain) is infinite")
    lo, _ = _initial_lower_bound(A_, B_, C_)
    hi = max(2.0 * lo, float(np.finfo(float).tiny))
    while _imag_eigen_freqs(_hamiltonian(A_, B_, C_, hi), eig_tol).size:
        lo, hi = hi, 2.0 * hi
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if _imag_eigen_freqs(_hamiltonian(A_, B_, C_, mid), eig_tol).size:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def hinf_norm_sweep(
    A: npt.ArrayLike, B: npt.ArrayLike, C: npt.ArrayLike, npts: int = 4000
) -> tuple[float, float]:
    """H-infinity norm by a dense logarithmic frequency sweep refined with scipy.optimize.

    The grid spans four decades below the slowest and above the fastest pole
    magnitude (and includes w = 0); each of the three largest local maxima is
    refined by bounded scalar minimisation of ``-sigma_max`` in ``log10 w``.

    Returns
    -------
    norm : float
        Peak of ``sigma_max(C (j w I - A)^-1 B)``.
    w_peak : float
        Frequency of the peak, rad/s.
    """
    A_, B_, C_ = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C))
    if not _is_hurwitz(A_):
        raise ValueError("A is not Hurwitz: the H-infinity norm (L2 gain) is infinite")
    mags = np.abs(np.linalg.eigvals(A_))
    lo = math.log10(max(float(np.min(mags)), 1e-12)) - 4.0
    hi = math.log10(max(float(np.max(mags)), 1e-12)) + 4.0
    u = np.linspace(lo, hi, npts)
    s = np.array([_sigma_max(A_, B_, C_, 10.0**ui) for ui in u])
    best, w_best = _sigma_max(A_, B_, C_, 0.0), 0.0
    interior = np.flatnonzero((s[1:-1] >= s[:-2]) & (s[1:-1] >= s[2:])) + 1
    for i in interior[np.argsort(s[interior])[::-1][:3]]:
        res = minimize_scalar(
            lambda x: -_sigma_max(A_, B_, C_, 10.0**x),
            bounds=(u[i - 1], u[i + 1]),
            method="bounded",
            options={"xatol": 1e-10},
        )
        if -res.fun > best:
            best, w_best = float(-res.fun), float(10.0**res.x)
    if s.max() > best:
        best, w_best = float(s.max()), float(10.0 ** u[int(np.argmax(s))])
    return best, w_best


def _control_peak(A: FloatArray, B: FloatArray, C: FloatArray, w_peak: float) -> float:
    """sigma_max by python-control's frequency response on a grid around w_peak."""
    import control

    sys = control.ss(A, B, C, np.zeros((C.shape[0], B.shape[1])))
    omega = np.concatenate(([0.0], w_peak * np.logspace(-3, 3, 601), [w_peak]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = np.asarray(sys(1j * omega, squeeze=False))  # (p, m, nw)
    return float(max(np.linalg.svd(resp[:, :, k], compute_uv=False)[0] for k in range(omega.size)))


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


# --------------------------------------------------------------------------- synthesis


Objective = Literal["peak", "feasibility"]


@dataclass(frozen=True, eq=False)
class SynthesisResult:
    """Solution of LMI (55).

    Attributes
    ----------
    channel : str
        Channel name.
    K : ndarray, shape (nbar, n)
        ``W X^-1``, expanded to the full channel.
    X, W : ndarray
        LMI variables (of the one-axis problem when ``structured``).
    gamma : float
        Design gamma.
    objective : str
        ``"peak"`` or ``"feasibility"``.
    peak_bound : float
        ``sqrt(kappa)``: bound on the peak of ``|v|`` over the states reachable
        in the shifted loop with unit-energy disturbance (nan for feasibility).
    structured : bool
        Whether the per-axis problem was solved.
    solver : str
        Solver that produced the result.
    status : str
        cvxpy status.
    lmi_max_eig : float
        Largest eigenvalue of the left side of (55) at the solution (numpy).
    """

    channel: str
    K: FloatArray
    X: FloatArray
    W: FloatArray
    gamma: float
    objective: str
    peak_bound: float
    structured: bool
    solver: str
    status: str
    lmi_max_eig: float


#: Largest eigenvalue of the left side of (55) accepted at the solver's point.
_LMI_TOL = 1e-4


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


def _lmi55(
    As: FloatArray,
    B: FloatArray,
    C: FloatArray,
    D: FloatArray,
    X: FloatArray,
    W: FloatArray,
    gamma: float,
) -> FloatArray:
    """Left side of LMI (55) as a numpy array."""
    m, p = D.shape[1], C.shape[0]
    M11 = As @ X + B @ W
    return np.block(
        [
            [M11 + M11.T, D, (C @ X).T / gamma],
            [D.T, -np.eye(m), np.zeros((m, p))],
            [C @ X / gamma, np.zeros((p, m)), -np.eye(p)],
        ]
    )  # Eq. (55)


def synthesize(
    channel: Channel,
    gamma: float = 1.0,
    objective: Objective = "peak",
    structured: bool = True,
    x_min: float = 1e-9,
) -> SynthesisResult:
    """Solve LMI (55) for X > 0, W and return ``K = W X^-1``.

    The LMI is written for the shifted plant ``A + (1 + sigma^2)/2 I`` (Eq. 54).
    Its feasible set is large; ``objective="peak"`` (default) selects one K by

    .. math:: \\min \\kappa \\ \\text{s.t. (55)}, \\
              \\begin{bmatrix}\\kappa I & W\\\\ W^T & X\\end{bmatrix} \\succeq 0,

    i.e. ``K X K^T <= kappa I``. (55) implies ``Acl X + X Acl^T + D D^T <= 0``
    for the shifted loop, so X bounds the controllability Gramian from Delta and
    the states reachable with ``||Delta||_2 <= 1`` lie in ``{x: x^T X^-1 x <= 1}``;
    ``sqrt(kappa)`` then bounds the peak of each ``|v_i|`` (energy-to-peak
    gain): the least aggressive K that this LMI certifies. ``"feasibility"``
    returns whatever point the solver finds (solver dependent).

    Parameters
    ----------
    channel : Channel
        Eq. (35)-(41).
    gamma : float
        L2 gain bound (1 in the paper, Eq. 66-67).
    objective : {"peak", "feasibility"}
        How to pick one K from the feasible set.
    structured : bool
        Solve the one-axis problem when ``D = kron(Dbar, I)`` and return
        ``kron(k, I)`` (the symmetric problem has a symmetric optimum).
    x_min : float
        ``X >= x_min I`` (numerical safeguard only; inactive at the optimum).

    Returns
    -------
    SynthesisResult

    Raises
    ------
    RuntimeError
        If no solver finds a solution, or the solver's point violates (55) by
        more than 1e-4 or fails the independent check of :func:`verify`.

    References
    ----------
    Eq. (53)-(55), Theorem 1.
    """
    import cvxpy as cp

    sub = channel.axis_channel() if structured else None
    ch = sub if sub is not None else channel
    n, nu, m, p = ch.n, ch.nbar, ch.mbar, ch.nbar
    As = ch.A + ch.shift * np.eye(n)  # Eq. (54)
    X = cp.Variable((n, n), symmetric=True)
    W = cp.Variable((nu, n))
    M11 = As @ X + ch.B @ W  # Eq. (55), block (1,1)
    lmi = cp.bmat(
        [
            [M11 + M11.T, ch.D, (ch.C @ X).T / gamma],
            [ch.D.T, -np.eye(m), np.zeros((m, p))],
            [ch.C @ X / gamma, np.zeros((p, m)), -np.eye(p)],
        ]
    )  # Eq. (55)
    cons = [0.5 * (lmi + lmi.T) << 0, X >> x_min * np.eye(n)]
    if objective == "peak":
        kappa = cp.Variable()
        epi = cp.bmat([[kappa * np.eye(nu), W], [W.T, X]])
        cons.append(0.5 * (epi + epi.T) >> 0)
        prob = cp.Problem(cp.Minimize(kappa), cons)
    elif objective == "feasibility":
        prob = cp.Problem(cp.Minimize(0), cons)
    else:
        raise ValueError(f"unknown objective {objective!r}: use 'peak' or 'feasibility'")
    solver = _solve(prob)
    if solver == "none" or X.value is None or W.value is None:
        raise RuntimeError(f"LMI (55) for the {channel.name} channel: no solution ({prob.status})")
    Xv = np.asarray(0.5 * (X.value + X.value.T), dtype=float)
    Wv = np.asarray(W.value, dtype=float)
    k = np.linalg.solve(Xv.T, Wv.T).T  # Eq. (55): K = W X^-1
    K = np.kron(k, np.eye(channel.nbar)) if sub is not None and channel.nbar > 1 else k
    resid = float(np.max(np.linalg.eigvalsh(_lmi55(As, ch.B, ch.C, ch.D, Xv, Wv, gamma))))
    peak = (
        math.sqrt(max(float(np.asarray(kappa.value)), 0.0)) if objective == "peak" else float("nan")
    )
    if resid > _LMI_TOL or not verify(channel, K, gamma).passes:
        raise RuntimeError(
            f"LMI (55) for the {channel.name} channel at gamma = {gamma:g}: the solver's point "
            f"({solver}, {prob.status}) violates (55) by {resid:.3g} or fails Theorem 1; "
            "no gain is certified (try a larger gamma)"
        )
    return SynthesisResult(
        channel=channel.name,
        K=_frozen(K),
        X=_frozen(Xv),
        W=_frozen(Wv),
        gamma=float(gamma),
        objective=objective,
        peak_bound=peak,
        structured=sub is not None,
        solver=solver,
        status=str(prob.status),
        lmi_max_eig=resid,
    )


# --------------------------------------------------------------------------- report


def _fmt_poles(p: ComplexArray) -> str:
    out: list[str] = []
    seen: list[complex] = []
    for z in p:
        if any(abs(z - s) < 1e-9 * max(1.0, abs(z)) for s in seen):
            continue
        seen.append(complex(z))
        if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
            out.append(f"{z.real:.4g}")
        elif z.imag > 0:
            out.append(f"{z.real:.4g}±{z.imag:.4g}j")
    return ", ".join(out)


def _fmt_gain(K: FloatArray, nbar: int) -> str:
    if nbar > 1 and np.array_equal(K, np.kron(K[:1, ::nbar], np.eye(nbar))):
        row = ", ".join(f"{v:.6g}" for v in K[0, ::nbar])
        return f"[{row}] (x I{nbar} per block)"
    return np.array2string(K, precision=6, max_line_width=100)


def format_report(
    verification: Verification, synthesis: SynthesisResult | None = None, nbar: int = 1
) -> str:
    """Human-readable summary of a gain and its Theorem 1 check (printed by ``heliafc synth``).

    Parameters
    ----------
    verification : Verification
        Result of :func:`verify`.
    synthesis : SynthesisResult, optional
        If the gain came from :func:`synthesize`, its solver data.
    nbar : int
        Block size, to print a block-diagonal gain compactly.
    """
    v = verification
    lines = [f"{v.channel} channel, gamma = {v.gamma:g}"]
    lines.append(f"  K = {_fmt_gain(v.K, nbar)}")
    if synthesis is not None:
        lines.append(
            f"  LMI (55): solver {synthesis.solver} ({synthesis.status}), objective "
            f"{synthesis.objective}, peak bound {synthesis.peak_bound:.6g}, "
            f"max eig {synthesis.lmi_max_eig:.3g}"
        )
    lines.append(f"  poles A+BK:           {_fmt_poles(v.poles)}")
    lines.append(f"  poles shifted (54):   {_fmt_poles(v.shifted_poles)}")
    if v.shifted_hurwitz:
        lo, hi = v.norm_bracket
        lines.append(f"  H-inf norm (Hamiltonian): {v.norm_hamiltonian:.8g}  [{lo:.8g}, {hi:.8g}]")
        lines.append(f"  H-inf norm (sweep):       {v.norm_sweep:.8g} at w = {v.w_peak:.6g} rad/s")
        lines.append(f"  H-inf norm (python-control grid): {v.norm_control:.8g}")
    else:
        lines.append("  shifted closed loop not Hurwitz: L2 gain unbounded")
    if v.certificate is not None:
        lines.append(f"  P for (42) found, max eig of (42) {v.certificate_max_eig:.3g}")
    verdict = "PASS" if v.passes else "FAIL"
    lines.append(f"  Theorem 1: {verdict}")
    return "\n".join(lines)
