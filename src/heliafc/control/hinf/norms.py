"""H-infinity norms by the Hamiltonian level-set iteration, bisection and a refined
frequency sweep (Boyd and Balakrishnan 1990; Bruinsma and Steinbuch 1990)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize_scalar

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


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
