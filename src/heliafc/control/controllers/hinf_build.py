"""Build of ``hinf`` and ``afc_hinf`` (Python): the gains (Eq. 66-67, the LMI solution or a
gains file) and the AFC prefilter matrices (Eq. 59, 63, 68) packed into the parameter
layout of :mod:`heliafc.control.controllers.hinf`.
"""

from __future__ import annotations

import hashlib
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from heliafc.control.controllers.hinf import C_NZP, C_NZY
from heliafc.control.controllers.interface import ControllerData, ControllerSetup

__all__ = ["afc_matrices", "gains_stamp", "hinf_build", "load_hinf_gains"]


def gains_stamp(gains: str) -> str:
    """Content hash of a gains file ('' for the named gain sets), so an edited file is read
    again by :func:`afc_matrices`."""
    if gains in ("paper", "synthesized"):
        return ""
    try:
        return hashlib.sha256(Path(gains).read_bytes()).hexdigest()
    except OSError:
        return ""


def load_hinf_gains(gains: str) -> tuple[np.ndarray, np.ndarray]:
    """K1 (3, 12) and K2 (1, 2): Eq. (66)-(67), the LMI solution, or a gains file."""
    return _load_gains(gains, gains_stamp(gains))


@lru_cache(maxsize=16)
def _load_gains(gains: str, stamp: str) -> tuple[np.ndarray, np.ndarray]:
    from heliafc.control import gains as gain_sets
    from heliafc.control import hinf

    if gains == "paper":
        K1, K2 = gain_sets.PAPER_K1, gain_sets.PAPER_K2
    elif gains == "synthesized":
        K1 = hinf.synthesize(hinf.position_channel()).K
        K2 = hinf.synthesize(hinf.yaw_channel()).K
    else:  # a gains file written by `heliafc synth --save` or by hand
        user = gain_sets.load_gains(gains)
        K1, K2 = user.K1, user.K2
    return (
        np.ascontiguousarray(K1, dtype=float),
        np.ascontiguousarray(np.reshape(K2, (1, 2)), dtype=float),
    )


@lru_cache(maxsize=16)
def afc_matrices(
    gains: str,
    stamp: str,
    sample_period: float | None,
    afc_cutoffs: tuple[float, float, float],
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """AFC prefilter systems (Eq. 59, 63, 68 and the yaw prefilter of docs/control.md).

    Returns ((Az, Bz, Cz, Phi, Gamma) position, the same for yaw); Phi, Gamma
    are the exact zero-order-hold discretization over ``sample_period``
    (empty in the continuous mode).
    """
    from heliafc.control import afc, hinf

    K1, K2 = _load_gains(gains, stamp)
    c_pos, c_d2, c_yaw = afc_cutoffs
    position_filters = (afc.Prefilter.binomial(3, c_pos),) * 3 + (
        afc.Prefilter.binomial(1, c_d2),
    ) * 3
    yaw_filters = (afc.Prefilter.binomial(1, c_yaw),)
    out = []
    for sys_ in (
        afc.build_afc(hinf.position_channel(), K1, position_filters),  # Eq. (59), (63), (68)
        afc.build_afc(hinf.yaw_channel(), K2, yaw_filters),
    ):
        if sample_period is None:
            n = sys_.Az.shape[0]
            Phi, Gam = np.zeros((n, n)), np.zeros(sys_.Bz.shape)
        else:
            Phi, Gam = afc.discretize(sys_, sample_period)
        out.append(
            tuple(
                np.ascontiguousarray(a, dtype=float) for a in (sys_.Az, sys_.Bz, sys_.Cz, Phi, Gam)
            )
        )
    return out[0], out[1]


def hinf_build(setup: ControllerSetup, afc: bool) -> ControllerData:
    """Parameters and initial state of ``hinf`` (``afc=False``) or ``afc_hinf``."""
    cfg = setup.config
    K1, K2 = load_hinf_gains(cfg.gains)
    parts = [np.zeros(2), K1.ravel(), K2.ravel()]
    nzp = nzy = 0
    if afc:
        cutoffs = tuple(float(c) for c in cfg.afc_cutoffs)
        if len(cutoffs) != 3 or not all(c > 0.0 and math.isfinite(c) for c in cutoffs):
            raise ValueError(f"afc_cutoffs must be three finite numbers > 0, got {cfg.afc_cutoffs}")
        pos, yaw = afc_matrices(
            cfg.gains,
            gains_stamp(cfg.gains),
            setup.control_period,
            (cutoffs[0], cutoffs[1], cutoffs[2]),
        )
        nzp, nzy = pos[0].shape[0], yaw[0].shape[0]
        parts += [a.ravel() for a in (*pos, *yaw)]
    cp = np.concatenate(parts)
    cp[C_NZP], cp[C_NZY] = nzp, nzy
    xc = np.zeros(2 + nzp + nzy)
    xc[0] = setup.design.body.m * setup.design.g  # T_M starts at the design model's hover thrust
    return ControllerData(cp, xc, setup.hover_inputs.copy())
