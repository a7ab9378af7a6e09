"""LMI (55): the synthesis of the H-infinity gain of Theorem 1 with cvxpy."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from heliafc.control.hinf.channels import Channel, _frozen
from heliafc.control.hinf.verification import _solve, verify

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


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
