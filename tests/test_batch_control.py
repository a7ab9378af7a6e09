"""The hinf / afc_hinf control law across the runs of a batch: each lane of the vectorized
loops equals the per-run function called on that lane's values, bit for bit, singular
lanes included; the inlined twins compute what the originals compute."""

from __future__ import annotations

import numpy as np
import pytest

from heliafc._jit import inline_twin
from heliafc.control.controllers.hinf import C_AFC, C_NZP, fl_law, prefilter_step
from heliafc.control.estimate import estimate_disturbance_s
from heliafc.control.feedback_linearization import error_states_s, wrap_angle
from heliafc.params import load_helicopter
from heliafc.sim import SimConfig
from heliafc.sim.batch_control import lanes_estimate, lanes_fl_law
from heliafc.sim.batch_lanes import (
    B_ACC,
    B_CT,
    B_D,
    B_OK,
    B_PSI,
    B_R,
    B_TDD,
    B_TM,
    B_U,
    B_UC,
    B_VT,
    B_X,
    B_Z,
    LANES,
    N_ROWS,
)
from heliafc.sim.batch_prefilter import N_POS, NZP, NZY, lanes_prefilter, load_prefilter
from heliafc.sim.simulate import prepare

H = load_helicopter("paper")


def _rows(S: np.ndarray) -> np.ndarray:
    return S.reshape(N_ROWS, LANES)


def _random_lanes(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A buffer with a random state, attitude, trigonometry, thrust, AFC inputs,
    accelerations and inputs per lane; lane 6 near 90 deg pitch, lane 7 without thrust
    (both singular in Eq. 19)."""
    rng = np.random.default_rng(seed)
    S = np.zeros(N_ROWS * LANES)
    V = _rows(S)
    V[B_X : B_X + 13] = rng.normal(size=(13, LANES))
    q = rng.normal(size=(4, LANES))
    q /= np.linalg.norm(q, axis=0)
    V[B_X + 6 : B_X + 10] = q
    for b in range(LANES):
        w, x, y, z = q[:, b]
        V[B_R : B_R + 9, b] = [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ]  # fmt: skip
    phi, theta = rng.uniform(-0.6, 0.6, LANES), rng.uniform(-0.6, 0.6, LANES)
    theta[6] = np.radians(89.0)
    V[B_CT : B_CT + 4] = [np.sin(phi), np.cos(phi), np.cos(theta), np.tan(theta)]
    V[B_PSI] = rng.uniform(-7.0, 7.0, LANES)  # beyond +-pi: wrap_angle's fmod branch
    V[B_TM] = rng.uniform(60.0, 120.0, LANES)
    V[B_TM, 7] = 0.0
    V[B_TM + 1] = rng.normal(size=LANES)
    V[B_VT : B_VT + 4] = rng.normal(size=(4, LANES))
    V[B_ACC : B_ACC + 6] = rng.normal(size=(6, LANES))
    V[B_U : B_U + 4] = rng.uniform(-0.2, 0.2, size=(4, LANES))
    return S, rng.normal(size=18)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lanes_fl_law_is_fl_law_of_each_lane_bit_for_bit(seed: int) -> None:
    run, data = prepare(H, SimConfig(controller="afc_hinf", duration=0.1), H)
    Pc, cp = run.Pc, data.params
    S, ref = _random_lanes(seed)
    lanes_fl_law(S, tuple(Pc), tuple(ref), tuple(cp[:C_AFC]))
    V = _rows(S)
    assert V[B_OK, 6] == 0.0 and V[B_OK, 7] == 0.0  # the two singular lanes
    for b in range(LANES):
        solved, TMdd, u, _ = fl_law(
            Pc, V[B_X : B_X + 13, b].copy(), tuple(V[B_R : B_R + 9, b]),
            *V[B_CT : B_CT + 4, b], V[B_PSI, b], V[B_TM, b], V[B_TM + 1, b],
            *V[B_VT : B_VT + 4, b], ref, cp,
        )  # fmt: skip
        assert V[B_OK, b] == (1.0 if solved else 0.0), b
        assert (
            np.array([*u, TMdd]).tobytes()
            == np.array([*V[B_UC : B_UC + 4, b], V[B_TDD, b]]).tobytes()
        ), b


def test_lanes_estimate_is_estimate_disturbance_s_of_each_lane_bit_for_bit() -> None:
    run, _ = prepare(H, SimConfig(controller="afc_hinf", duration=0.1), H)
    S, _ = _random_lanes(5)
    lanes_estimate(S, tuple(run.Pc))
    V = _rows(S)
    for b in range(LANES):
        x = V[B_X : B_X + 13, b]
        d = estimate_disturbance_s(
            run.Pc, V[B_ACC : B_ACC + 6, b].copy(), tuple(V[B_R : B_R + 9, b]),
            *V[B_CT : B_CT + 3, b], x[10], x[11], x[12], V[B_TM, b], V[B_U : B_U + 4, b].copy(),
        )  # fmt: skip
        assert np.array(d).tobytes() == V[B_D : B_D + 7, b].tobytes(), b


def test_inline_twin_computes_what_the_original_does_wiring() -> None:
    """Wiring only (the twin runs the same source): equal values, the twin's compiled
    callees are twins too, and asking twice gives the same twin."""
    twin = inline_twin(error_states_s)
    assert inline_twin(error_states_s) is twin
    assert twin.py_func.__globals__["wrap_angle"] is inline_twin(wrap_angle)
    assert twin.py_func.__globals__["wrap_angle"] is not wrap_angle
    rng = np.random.default_rng(3)
    P = prepare(H, SimConfig(duration=0.1), H)[0].Pc
    args = (P, rng.normal(size=13), tuple(rng.normal(size=9)), 0.1, 0.99, 0.98, 4.0, 90.0, 0.3)
    ref = rng.normal(size=18)
    assert np.array(twin(*args, ref)).tobytes() == np.array(error_states_s(*args, ref)).tobytes()


def test_lanes_prefilter_is_prefilter_step_of_each_lane_bit_for_bit() -> None:
    """Each lane's v~ and prefilter update equal the per-run sample (Eqs. 59, 62) on that
    lane's states and disturbance estimate, with afc_hinf's own prefilter matrices."""
    _, data = prepare(H, SimConfig(controller="afc_hinf", duration=0.1), H)
    cp = data.params
    ok, kp, ky = load_prefilter(cp)
    assert ok and len(kp) == N_POS and len(ky) == 3
    rng = np.random.default_rng(11)
    S = np.zeros(N_ROWS * LANES)
    V = _rows(S)
    V[B_Z : B_Z + NZP + NZY] = rng.normal(size=(NZP + NZY, LANES))
    V[B_D : B_D + 7] = rng.normal(size=(7, LANES))
    Z0 = V[B_Z : B_Z + NZP + NZY].copy()
    lanes_prefilter(S, kp, ky)
    for b in range(LANES):
        xc = np.zeros(2 + NZP + NZY)
        xc[2:] = Z0[:, b]
        work = np.zeros(256)  # the per-run scratch (its prefilter part fits)
        vt = prefilter_step(cp, xc, tuple(V[B_D : B_D + 7, b]), work)
        assert np.array(vt).tobytes() == V[B_VT : B_VT + 4, b].tobytes(), b
        assert xc[2:].tobytes() == V[B_Z : B_Z + NZP + NZY, b].tobytes(), b


def test_load_prefilter_declines_other_sizes() -> None:
    _, data = prepare(H, SimConfig(controller="afc_hinf", duration=0.1), H)
    cp = data.params.copy()
    cp[C_NZP] = NZP - 3
    assert load_prefilter(cp)[0] is False
