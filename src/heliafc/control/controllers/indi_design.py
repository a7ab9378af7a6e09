"""Design of ``indi``: gains by pole placement on the nominal loops, the synchronisation
filter, the control effectiveness of the design model, the tuning file and the design
report (docs/baselines.md, "indi: incremental nonlinear dynamic inversion").

Nominal loops: with exact inversion on the design model (Eq. 12, 30) and the
measured accelerations and applied inputs filtered alike, the increments cancel
the filter (the synchronisation), so at hover the closed loops are linear chains
whose coefficients the gains set one to one:

- horizontal position (x, y), through the tilt of the thrust vector and the
  second-order attitude law: ``s^4 + 2 zeta_a w_a s^3 + w_a^2 s^2 + w_a^2 kd_h s +
  w_a^2 kp_h``;
- vertical position, the thrust acting directly: ``s^2 + kd_v s + kp_v``;
- yaw, the Euler yaw acceleration asked of the inner loop: ``s^2 + kd_y s + kp_y``.

Pole placement (the fairness rule of :mod:`heliafc.control.controllers.tuning`):
the horizontal chain has a double pole at ``-w_p`` and a double pole at
``-ATTITUDE_FACTOR w_p`` (the attitude loop faster by that factor), the vertical
and yaw loops a double pole at ``-w_p`` and ``-w_y``, with ``(w_p, w_y)`` the
paper's bandwidths (:func:`~heliafc.control.controllers.tuning.paper_bandwidths`).

References
----------
Simplicio, Pavel, van Kampen and Chu, Control Engineering Practice 21(8), 2013;
Smeur, Chu and de Croon, JGCD 39(3), 2016; Smeur, de Croon and Chu, Control
Engineering Practice 73, 2018 (the outer loop on the thrust vector).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from heliafc.model.layout import (
    P_IXX,
    P_IYY,
    P_IZZ,
    S_L1,
    S_L2,
    S_M1,
    S_M2,
    S_M3,
    S_N1,
    S_N2,
    S_QM1,
    S_QT1,
    S_TM1,
    S_TT1,
)

__all__ = [
    "ATTITUDE_FACTOR",
    "DEFAULT_CUTOFF",
    "DEFAULT_MAX_TILT",
    "IndiTuning",
    "butterworth",
    "control_effectiveness",
    "design_tuning",
    "filter_response",
    "horizontal_poles",
    "tuning_text",
    "vertical_poles",
    "yaw_poles",
]

#: Fast over slow poles of the nominal horizontal chain: the attitude loop's speed-up.
ATTITUDE_FACTOR = 4.0
#: Default cutoff of the synchronisation filter, rad/s (docs/baselines.md, "indi").
DEFAULT_CUTOFF = 50.0
#: Default bound on the commanded roll and pitch, rad (60 deg).
DEFAULT_MAX_TILT = math.radians(60.0)
#: Damping of the second-order Butterworth synchronisation filter.
FILTER_ZETA = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class IndiTuning:
    """The numbers ``indi`` runs with (the fields of its tuning file).

    Attributes
    ----------
    horizontal_kp, horizontal_kd : float
        PD gains of the horizontal position loops, 1/s^2 and 1/s.
    vertical_kp, vertical_kd : float
        PD gains of the vertical position loop.
    yaw_kp, yaw_kd : float
        PD gains of the yaw loop.
    attitude_wn, attitude_zeta : float
        Natural frequency (rad/s) and damping of the roll and pitch law.
    filter_cutoff : float
        Cutoff of the synchronisation filter, rad/s.
    max_tilt : float
        Bound on the commanded roll and pitch, rad.
    """

    horizontal_kp: float
    horizontal_kd: float
    vertical_kp: float
    vertical_kd: float
    yaw_kp: float
    yaw_kd: float
    attitude_wn: float
    attitude_zeta: float
    filter_cutoff: float
    max_tilt: float

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The fields, in file order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str) -> IndiTuning:
        """A tuning from a tuning file's values; ValueError naming ``source`` and the field
        unless every field is a number > 0 (``max_tilt`` at most pi/2)."""
        values = {}
        for name in cls.field_names():
            v = data[name]
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0.0:
                raise ValueError(f"{source}: field '{name}' must be a number > 0, got {v!r}")
            values[name] = float(v)
        if values["max_tilt"] > math.pi / 2:
            raise ValueError(
                f"{source}: field 'max_tilt' must be at most pi/2 rad, got {values['max_tilt']}"
            )
        return cls(**values)


def design_tuning(
    bandwidths: tuple[float, float] | None = None,
    factor: float = ATTITUDE_FACTOR,
    cutoff: float = DEFAULT_CUTOFF,
    max_tilt: float = DEFAULT_MAX_TILT,
) -> IndiTuning:
    """The tuning by the pole placement of the module docstring.

    ``bandwidths`` = (position, yaw), rad/s; default the paper's
    (:func:`~heliafc.control.controllers.tuning.paper_bandwidths`).
    """
    if bandwidths is None:
        from heliafc.control.controllers.tuning import paper_bandwidths

        bandwidths = paper_bandwidths()
    wp, wy = bandwidths
    # s^4 + c3 s^3 + c2 s^2 + c1 s + c0 = (s + wp)^2 (s + factor wp)^2
    _, c3, c2, c1, c0 = np.poly([-wp, -wp, -factor * wp, -factor * wp]).real
    wa = math.sqrt(c2)
    return IndiTuning(
        horizontal_kp=float(c0 / c2),
        horizontal_kd=float(c1 / c2),
        vertical_kp=wp * wp,
        vertical_kd=2.0 * wp,
        yaw_kp=wy * wy,
        yaw_kd=2.0 * wy,
        attitude_wn=wa,
        attitude_zeta=float(c3 / (2.0 * wa)),
        filter_cutoff=cutoff,
        max_tilt=max_tilt,
    )


def horizontal_poles(t: IndiTuning) -> np.ndarray:
    """Poles of the nominal horizontal chain (x or y) at hover."""
    wa2 = t.attitude_wn**2
    return np.roots(
        [
            1.0,
            2.0 * t.attitude_zeta * t.attitude_wn,
            wa2,
            wa2 * t.horizontal_kd,
            wa2 * t.horizontal_kp,
        ]
    )


def vertical_poles(t: IndiTuning) -> np.ndarray:
    """Poles of the nominal vertical loop."""
    return np.roots([1.0, t.vertical_kd, t.vertical_kp])


def yaw_poles(t: IndiTuning) -> np.ndarray:
    """Poles of the nominal yaw loop."""
    return np.roots([1.0, t.yaw_kd, t.yaw_kp])


def butterworth(cutoff: float, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Second-order Butterworth low-pass at ``cutoff`` rad/s, discretized by Tustin's rule
    prewarped at the cutoff for the sample ``period`` s: (b, a), a[0] = 1.

    Prewarping makes the discrete response at the cutoff equal the analytic
    one, ``H(j cutoff) = -j / sqrt(2)``; ValueError unless ``cutoff`` is below
    the Nyquist rate pi / period.
    """
    from scipy import signal

    nyquist = math.pi / period
    if not 0.0 < cutoff < nyquist:
        raise ValueError(
            f"filter_cutoff must be in (0, {nyquist:.6g}) rad/s (the Nyquist rate of the "
            f"{period:g} s control period), got {cutoff}"
        )
    b, a = signal.butter(2, cutoff, btype="low", fs=2.0 * math.pi / period)
    return np.asarray(b, dtype=float), np.asarray(a, dtype=float)


def filter_response(b: np.ndarray, a: np.ndarray, omega: np.ndarray, period: float) -> np.ndarray:
    """Frequency response of the discrete filter (b, a) at ``omega`` rad/s."""
    z = np.exp(1j * np.asarray(omega, dtype=float) * period)
    return np.polyval(b[::-1], 1.0 / z) / np.polyval(a[::-1], 1.0 / z)


def control_effectiveness(P: np.ndarray) -> np.ndarray:
    """G (4, 4): d[T_M^s, L^s / Ixx, M^s / Iyy, N^s / Izz] / d[a1s, b1s, theta_M, theta_T].

    The design loads of Eq. (30) are affine in the inputs (Q_M, T_M, T_T, Q_T
    of the collectives enter the moments linearly), so G is the same at every
    state and input; ``P`` is a parameter vector of :mod:`heliafc.model.layout`.
    """
    G = np.zeros((4, 4))
    G[0, 2] = P[S_TM1]
    G[1, 1] = P[S_L1] / P[P_IXX]
    G[1, 2] = P[S_L2] * P[S_QM1] / P[P_IXX]
    G[2, 0] = P[S_M1] / P[P_IYY]
    G[2, 2] = P[S_M2] * P[S_TM1] / P[P_IYY]
    G[2, 3] = P[S_M3] * P[S_QT1] / P[P_IYY]
    G[3, 2] = P[S_N1] * P[S_QM1] / P[P_IZZ]
    G[3, 3] = P[S_N2] * P[S_TT1] / P[P_IZZ]
    return G


def tuning_text(t: IndiTuning) -> str:
    """The TOML text of a tuning file (what ``--write`` ships)."""
    lines = [
        '# Tuning of the baseline `indi` (docs/baselines.md, "indi: incremental nonlinear',
        "# dynamic inversion\"), written from the paper's bandwidths by",
        "# `python -m heliafc.experiments.indi_tuning --write`;",
        "# edit a copy and name it in a scenario's tunings to change it.",
    ]
    units = {
        "horizontal_kp": "1/s^2",
        "horizontal_kd": "1/s",
        "vertical_kp": "1/s^2",
        "vertical_kd": "1/s",
        "yaw_kp": "1/s^2",
        "yaw_kd": "1/s",
        "attitude_wn": "rad/s",
        "attitude_zeta": "",
        "filter_cutoff": "rad/s",
        "max_tilt": "rad",
    }
    for name, value in asdict(t).items():
        unit = f"  # {units[name]}" if units[name] else ""
        lines.append(f"{name} = {value!r}{unit}")
    return "\n".join(lines) + "\n"


def write_tuning(path: Path) -> None:
    """Write the default tuning file to ``path``."""
    from heliafc.support.files import write_text

    write_text(path, tuning_text(design_tuning()))
