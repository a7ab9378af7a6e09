"""The parts of the per-run kernel's step that share values across a sample: the RK4 step
and the measurement given the flapping sines and cosines and the disturbance sums, against
their forms that compute those themselves. These are wiring checks (the same arithmetic on
both sides); the kernel's bookkeeping of the shared values is checked against the batched
kernel's own in tests/test_batch.py."""

from __future__ import annotations

import numpy as np

from heliafc.model.air import STILL
from heliafc.model.disturbance import DisturbanceSpec, pack_disturbances
from heliafc.model.layout import N_STATE, pack_params
from heliafc.model.loads import FULL, ROTOR_BEMT, flap_trig
from heliafc.model.plant import disturbance_tuple
from heliafc.params import load_helicopter
from heliafc.sim.kernel_layout import N_OPTS, O_PLANT, O_ROTOR
from heliafc.sim.rk4_step import measure_accel, measure_accel_given, rk4_held, rk4_held_given

H = load_helicopter("paper")
P = pack_params(H)
DIST = pack_disturbances(
    (
        DisturbanceSpec("force_sine", 0.0, (10.0, 10.0, 10.0), omega=0.2),
        DisturbanceSpec("moment_sine", 0.0, (0.2, 0.1, 0.3), omega=2.0),
    )
)
X0 = np.array([0.1, -0.2, 0.3, 0.5, -0.4, 0.2, 0.99, 0.05, -0.08, 0.1, 0.2, -0.1, 0.05])
X0[6:10] /= np.linalg.norm(X0[6:10])
U = np.array([0.01, -0.02, 0.07, 0.05])
WIND = np.zeros((1, 3))


def _opts() -> np.ndarray:
    opts = np.zeros(N_OPTS, dtype=np.int64)
    opts[O_PLANT], opts[O_ROTOR] = FULL, ROTOR_BEMT
    return opts


def test_wiring_rk4_step_given_equals_rk4_step_and_returns_the_last_stage_sums() -> None:
    dt, k = 1e-3, 1234
    t = k * dt
    a, b = X0.copy(), X0.copy()
    scratch = (np.zeros((4, N_STATE)), np.zeros(N_STATE), np.zeros(9))
    rk4_held(P, FULL, ROTOR_BEMT, dt, t, a, U, DIST, *scratch, STILL, WIND, k)
    d0 = disturbance_tuple(DIST, t, np.zeros(9))
    uu, trig = tuple(U), flap_trig(U[0], U[1])
    d_last = rk4_held_given(
        P, FULL, ROTOR_BEMT, dt, t, b, uu, trig, d0, DIST, *scratch, STILL, WIND, k
    )
    assert np.array_equal(a, b)
    assert d_last == disturbance_tuple(DIST, t + dt, np.zeros(9))


def test_wiring_measurement_given_equals_the_measurement() -> None:
    t, k = 0.75, 750
    noise_row = np.array([0.1, -0.2, 0.05, 0.01, 0.02, -0.03])
    acc, acc_given = np.zeros(6), np.zeros(6)
    R, R_given = np.zeros((3, 3)), np.zeros((3, 3))
    measure_accel(P, _opts(), t, X0, U, DIST, noise_row, acc, R, np.zeros(9), STILL, WIND, k)
    d = disturbance_tuple(DIST, t, np.zeros(9))
    trig = flap_trig(U[0], U[1])
    measure_accel_given(
        P, _opts(), t, X0, tuple(U), trig, d, noise_row, acc_given, R_given, STILL, WIND, k
    )
    assert np.array_equal(acc, acc_given) and np.array_equal(R, R_given)
    assert np.any(acc != noise_row)
