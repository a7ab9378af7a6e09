"""Design of ``adrc``: bandwidth parameterization of the controller and of the extended
state observer (ESO), its exact discretization, the tuning file and the design report
(docs/baselines.md, "adrc: linear active disturbance rejection").

On the feedback-linearized plant (Eq. 19) each position axis is the chain
``e1^(4) = v + f`` and yaw ``e2'' = v + f``, with ``f`` the lumped disturbance
(the Delta terms of Eq. 32-33). Per channel of order ``n`` the continuous
bandwidth parameterization is ``v = -sum_j k_j x^_(j+1) - f^`` with
``(s + omega_c)^n`` and an ESO of order ``n + 1`` (states ``[e, ..., e^(n-1), f]``)
with ``(s + omega_o)^(n+1)``, ``omega_o = k omega_c``: ``k_j = binom(n, j)
omega_c^(n-j)``, ``l_i = binom(n+1, i) omega_o^i``.

The controller runs at the sample period ``h``; its discrete counterpart (Miklosovic,
Radke and Gao 2006) is what is run: the chain with ``f`` held constant is
discretized exactly with ``v`` held (``Ad``, ``bd``: zero-order hold, scipy), and the
gains are placed (Ackermann, python-control) so that every pole sits at the image
of the continuous one, ``exp(-omega h)``:

- controller: ``eig(Ad_n - bd_n K) = exp(-omega_c h)`` (n-fold);
- current-form ESO: correction ``z = z^- + L (y - z^-_1)``, prediction
  ``z^-+ = Ad z + bd v``; its error obeys ``e+ = (Ad - Ad L c) e`` with
  ``eig = exp(-omega_o h)`` ((n+1)-fold).

The exact ZOH of the *continuous* observer would not do this: it holds the
measured output over the sample, and its error poles then spread far from
``exp(-omega_o h)`` (by tens of percent for the fifth-order position ESO at 1 kHz).

References
----------
Gao, Z., "Scaling and bandwidth-parameterization based controller tuning",
Proc. American Control Conference, 2003. Han, J., "From PID to active
disturbance rejection control", IEEE Trans. Industrial Electronics 56(3), 2009.
Miklosovic, R., Radke, A. and Gao, Z., "Discrete implementation and generalization
of the extended state observer", Proc. American Control Conference, 2006.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from math import comb
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg
import scipy.signal

__all__ = [
    "DEFAULT_OBSERVER_RATIO",
    "ESO_INPUTS",
    "AdrcTuning",
    "chain_discrete",
    "closed_loop_matrix",
    "controller_gains",
    "design_tuning",
    "discrete_gains",
    "gain_margins",
    "noise_gains",
    "observer_error_matrix",
    "observer_gains",
    "spectral_radius",
    "tuning_text",
    "write_tuning",
]

#: Observer over controller bandwidth, omega_o = k omega_c (Gao 2003: 3 to 5 rule of thumb).
DEFAULT_OBSERVER_RATIO = 5.0
#: What the ESO is told the input was: the v the applied (saturated) inputs give, or the
#: commanded v.
ESO_INPUTS = ("applied", "commanded")
#: Chain orders: position axes (Eq. 32 with the dynamic extension), yaw (Eq. 33).
POSITION_ORDER, YAW_ORDER = 4, 2


@dataclass(frozen=True)
class AdrcTuning:
    """The numbers of an ``adrc`` tuning file.

    Attributes
    ----------
    omega_c_position, omega_c_yaw : float
        Controller bandwidths, rad/s: all poles of the position (yaw) chain at -omega_c.
    observer_ratio : float
        k = omega_o / omega_c, the same for both channels (the noise-bandwidth knob).
    eso_input : {"applied", "commanded"}
        The input the ESO is told (docs/baselines.md, "adrc").
    """

    omega_c_position: float
    omega_c_yaw: float
    observer_ratio: float
    eso_input: str = "applied"

    def __post_init__(self) -> None:
        for name in ("omega_c_position", "omega_c_yaw", "observer_ratio"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise ValueError(f"field '{name}' must be a finite number > 0, got {value!r}")
        if self.eso_input not in ESO_INPUTS:
            raise ValueError(
                f"field 'eso_input' must be one of {', '.join(ESO_INPUTS)}, got {self.eso_input!r}"
            )

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The fields a tuning file must have."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str) -> AdrcTuning:
        """From a loaded tuning file; ValueError naming ``source`` and the field."""
        unknown = sorted(set(data) - set(cls.field_names()))
        if unknown:
            raise ValueError(f"{source}: field '{unknown[0]}' is not an adrc tuning field")
        try:
            return cls(**{name: data[name] for name in cls.field_names()})
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{source}: {exc}") from None

    @property
    def omega_o_position(self) -> float:
        """Position observer bandwidth, rad/s."""
        return self.observer_ratio * self.omega_c_position

    @property
    def omega_o_yaw(self) -> float:
        """Yaw observer bandwidth, rad/s."""
        return self.observer_ratio * self.omega_c_yaw


def design_tuning(observer_ratio: float = DEFAULT_OBSERVER_RATIO) -> AdrcTuning:
    """The fairness rule: omega_c = the paper's bandwidth per channel."""
    from heliafc.control.controllers.tuning import paper_bandwidths

    w_pos, w_yaw = paper_bandwidths()
    return AdrcTuning(w_pos, w_yaw, float(observer_ratio))


def controller_gains(n: int, omega_c: float) -> np.ndarray:
    """[k_0, ..., k_(n-1)] with ``s^n + k_(n-1) s^(n-1) + ... + k_0 = (s + omega_c)^n``."""
    return np.array([comb(n, j) * omega_c ** (n - j) for j in range(n)], dtype=float)


def observer_gains(n: int, omega_o: float) -> np.ndarray:
    """ESO gains [l_1, ..., l_(n+1)]: ``det(sI - A + l c) = (s + omega_o)^(n+1)``."""
    return np.array([comb(n + 1, i) * omega_o**i for i in range(1, n + 2)], dtype=float)


def chain_discrete(n: int, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, bd): the chain ``y^(n) = v + f`` with ``f`` constant, state ``[y, ..., y^(n-1),
    f]``, discretized exactly with ``v`` held over ``period`` (zero-order hold)."""
    A = np.eye(n + 1, k=1)  # z_i' = z_(i+1); f' = 0
    b = np.zeros((n + 1, 1))
    b[n - 1, 0] = 1.0  # y^(n) = v + f
    Ad, bd, *_ = scipy.signal.cont2discrete((A, b, np.eye(n + 1), np.zeros((n + 1, 1))), period)
    return np.ascontiguousarray(Ad), np.ascontiguousarray(bd[:, 0])


def discrete_gains(
    n: int, omega_c: float, omega_o: float, period: float
) -> tuple[np.ndarray, np.ndarray]:
    """(K (n), L (n + 1)): controller and current-form ESO gains with every pole at
    ``exp(-omega_c h)`` and ``exp(-omega_o h)`` (Ackermann's formula)."""
    import control

    Ad, bd = chain_discrete(n, period)
    K = np.reshape(control.acker(Ad[:n, :n], bd[:n, None], [math.exp(-omega_c * period)] * n), n)
    c = np.zeros((n + 1, 1))
    c[0, 0] = 1.0
    Lp = np.reshape(control.acker(Ad.T, c, [math.exp(-omega_o * period)] * (n + 1)), n + 1)
    return np.asarray(K, dtype=float), np.linalg.solve(Ad, Lp)  # Ad L = the prediction gain


def closed_loop_matrix(
    n: int, omega_c: float, omega_o: float, period: float, gain_ratio: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The sampled nominal loop of one channel, state [chain (n), ESO prediction (n + 1)].

    The chain ``y^(n) = gain_ratio v`` (``gain_ratio``: the true over the assumed
    input gain) with ``v`` held, the ESO fed ``y + noise``, ``v = -K z - f^``.
    Returns (A, b, c, d): ``state+ = A state + b noise``, ``v = c state + d noise``.
    """
    Ad, bd = chain_discrete(n, period)
    K, L = discrete_gains(n, omega_c, omega_o, period)
    g = np.append(-K, -1.0)  # v = g . z (corrected estimate z)
    c = np.zeros(n + 1)
    c[0] = 1.0
    corr = np.eye(n + 1) - np.outer(L, c)  # z = corr z^- + L y
    N = 2 * n + 1
    A = np.zeros((N, N))
    cv = np.zeros(N)
    cv[n:] = g @ corr
    cv[0] = g @ L
    A[:n, :n] = Ad[:n, :n]
    A[:n] += gain_ratio * np.outer(bd[:n], cv)
    A[n:, n:] = Ad @ corr
    A[n:, 0] = Ad @ L
    A[n:] += np.outer(bd, cv)
    d = float(g @ L)
    b_noise = np.concatenate([gain_ratio * bd[:n] * d, Ad @ L + bd * d])
    return A, b_noise, cv, d


def _balanced(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A similar, better-scaled matrix (the ESO states span many orders of magnitude)."""
    B, T = scipy.linalg.matrix_balance(A, permute=False)
    return B, T


def spectral_radius(A: np.ndarray) -> float:
    """Largest eigenvalue magnitude, computed on the balanced matrix."""
    return float(np.max(np.abs(np.linalg.eigvals(_balanced(A)[0]))))


def noise_gains(n: int, omega_c: float, omega_o: float, period: float) -> tuple[float, float]:
    """RMS of the output error and of v per unit RMS of white noise on the measured output,
    in the stationary sampled loop of :func:`closed_loop_matrix` (discrete Lyapunov)."""
    A, b, c, d = closed_loop_matrix(n, omega_c, omega_o, period)
    Ab, T = _balanced(A)
    bb = np.linalg.solve(T, b)
    X = T @ scipy.linalg.solve_discrete_lyapunov(Ab, np.outer(bb, bb)) @ T.T
    return math.sqrt(X[0, 0]), math.sqrt(c @ X @ c + d * d)


def gain_margins(n: int, omega_c: float, omega_o: float, period: float) -> tuple[float, float]:
    """The range of true over assumed input gain for which the sampled nominal loop is
    stable (bisection on the spectral radius, each side of 1)."""

    def stable(ratio: float) -> bool:
        return spectral_radius(closed_loop_matrix(n, omega_c, omega_o, period, ratio)[0]) < 1.0

    out = []
    for far in (1e-3, 1e3):
        lo, hi = 0.0, math.log(far)  # log-ratio: stable at lo, unstable beyond hi?
        if stable(far):
            out.append(far)
            continue
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            if stable(math.exp(mid)):
                lo = mid
            else:
                hi = mid
        out.append(math.exp(lo))
    return out[0], out[1]


def observer_error_matrix(n: int, omega_o: float, period: float) -> np.ndarray:
    """``Ad - Ad L c``: the estimation-error dynamics of the current-form ESO."""
    Ad, _ = chain_discrete(n, period)
    _, L = discrete_gains(n, 1.0, omega_o, period)
    c = np.zeros(n + 1)
    c[0] = 1.0
    return np.asarray(Ad - np.outer(Ad @ L, c))


def tuning_text(t: AdrcTuning) -> str:
    """The TOML text of a tuning file (what ``--write`` ships)."""
    lines = [
        '# Tuning of the baseline `adrc` (docs/baselines.md, "adrc: linear active disturbance',
        '# rejection"). Written by `python -m heliafc.control.controllers.adrc --write` from',
        "# the paper's bandwidths; edit a copy and name it in a scenario to change it.",
    ]
    units = {
        "omega_c_position": "  # rad/s",
        "omega_c_yaw": "  # rad/s",
        "observer_ratio": "  # omega_o / omega_c",
        "eso_input": '  # "applied" or "commanded"',
    }
    for name, value in asdict(t).items():
        text = f'"{value}"' if isinstance(value, str) else repr(float(value))
        lines.append(f"{name} = {text}{units[name]}")
    return "\n".join(lines) + "\n"


def write_tuning(path: Path) -> None:
    """Write the default tuning file to ``path``."""
    from heliafc.support.files import write_text

    write_text(path, tuning_text(design_tuning()))
