"""The reference loops integrated as a user of solve_ivp or python-control would.

Continuous loop: one ``solve_ivp`` call on :meth:`ClosedLoop.rhs`
(:func:`solve_ivp_response`), or three python-control ``NonlinearIOSystem`` s
joined with ``interconnect`` (:func:`python_control_response`). Sampled loop:
``solve_ivp`` restarted at every sample (:func:`sampled_solve_ivp_response`),
or one ``input_output_response`` of the plant per sample
(:func:`sampled_python_control_response`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from heliafc.experiments.bench.loops import ClosedLoop, SampledLoop
from heliafc.model.layout import N_STATE

__all__ = [
    "python_control_plant",
    "python_control_response",
    "python_control_system",
    "sampled_python_control_response",
    "sampled_solve_ivp_response",
    "solve_ivp_response",
]


def solve_ivp_response(
    loop: ClosedLoop,
    duration: float,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float | None = None,
    t_eval: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Integrate the closed loop with ``scipy.integrate.solve_ivp``.

    Parameters
    ----------
    loop : ClosedLoop
    duration : float
        Simulated time, s.
    method : str
        ``solve_ivp`` method (``RK45``, ``DOP853``, ...).
    rtol, atol : float
        Tolerances (``atol`` defaults to ``rtol``).
    t_eval : ndarray, optional
        Output times (default: the end only).

    Returns
    -------
    t : ndarray (N,)
    X : ndarray (n, N)
        States at ``t``.
    nfev : int
        Right-hand-side evaluations.
    """
    from scipy.integrate import solve_ivp

    if t_eval is None:
        t_eval = np.array([duration])
    sol = solve_ivp(
        loop.rhs,
        (0.0, duration),
        loop.X0,
        method=method,
        rtol=rtol,
        atol=rtol if atol is None else atol,
        t_eval=t_eval,
    )
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol.t, sol.y, int(sol.nfev)


def python_control_system(loop: ClosedLoop) -> Any:
    """The closed loop as three python-control ``NonlinearIOSystem`` s, interconnected.

    ``plant`` (states: the 13 plant states; inputs: u; outputs: the state and
    the accelerations), ``law`` (states T_M, T_M'; inputs: the state and v~;
    outputs: u and T_M; Eq. 19, 31, 59) and ``afc`` (states z; inputs: state,
    accelerations, u, T_M; outputs v~; Eq. 62, 68), connected by signal name.
    Three systems (as in the paper's block diagram, Fig. 3) rather than two:
    the plant's output (accelerations) has feedthrough from u, and
    python-control resolves such feedthrough by at most n + 1 sweeps over n
    systems.

    Parameters
    ----------
    loop : ClosedLoop

    Returns
    -------
    control.InterconnectedSystem
        States ordered [plant, law, afc], the same layout as ``loop.X0``.
    """
    import control as ct

    xs = [f"x{i}" for i in range(N_STATE)]
    accs = [f"acc{i}" for i in range(6)]
    us = [f"u{i}" for i in range(4)]
    vts = [f"vt{i}" for i in range(4)]
    nx = N_STATE

    def plant_upd(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        loop.n_rhs += 1
        return loop.plant(t, x, u)[0]

    def plant_out(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        return np.concatenate([x, loop.plant(t, x, u)[1]])

    def law_upd(t: float, s: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        _, TMdd = loop.law(t, np.ascontiguousarray(y[:nx]), s[0], s[1], y[nx:])
        return np.array([s[1], TMdd])

    def law_out(t: float, s: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        u, _ = loop.law(t, np.ascontiguousarray(y[:nx]), s[0], s[1], y[nx:])
        return np.append(u, s[0])

    def afc_upd(t: float, z: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        x = np.ascontiguousarray(y[:nx])
        acc = np.ascontiguousarray(y[nx : nx + 6])
        u = np.ascontiguousarray(y[nx + 6 : nx + 10])
        return loop.afc_derivative(x, acc, u, float(y[nx + 10]), z)

    def afc_out(t: float, z: np.ndarray, y: np.ndarray, params: Any) -> np.ndarray:
        return loop.afc_output(z)

    nz = loop.nzp + loop.nzy
    plant = ct.nlsys(plant_upd, plant_out, name="plant", states=nx, inputs=us, outputs=xs + accs)
    law = ct.nlsys(law_upd, law_out, name="law", states=2, inputs=xs + vts, outputs=us + ["TM"])
    afc = ct.nlsys(
        afc_upd, afc_out, name="afc", states=nz, inputs=xs + accs + us + ["TM"], outputs=vts
    )
    return ct.interconnect([plant, law, afc], inplist=[], outlist=xs, name="closed_loop")


def python_control_response(
    loop: ClosedLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
    timepts: np.ndarray | None = None,
    system: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Simulate :func:`python_control_system` with ``input_output_response``.

    Parameters
    ----------
    loop : ClosedLoop
    duration : float
        Simulated time, s.
    method : str
        ``solve_ivp_method`` (python-control's default is RK45).
    rtol, atol : float
        Tolerances passed to ``solve_ivp`` (``atol`` defaults to ``rtol``).
    timepts : ndarray, optional
        Output times (default: the start and the end).
    system : control.InterconnectedSystem, optional
        A system from :func:`python_control_system` (built when omitted).

    Returns
    -------
    t : ndarray (N,)
    X : ndarray (n, N)
        States at ``t``.
    """
    import control as ct

    sys_ = python_control_system(loop) if system is None else system
    if timepts is None:
        timepts = np.array([0.0, duration])
    resp = ct.input_output_response(
        sys_,
        timepts,
        0.0,
        loop.X0,
        solve_ivp_method=method,
        solve_ivp_kwargs={"rtol": rtol, "atol": rtol if atol is None else atol},
    )
    return np.asarray(resp.time), np.asarray(resp.states)


def sampled_solve_ivp_response(
    loop: SampledLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The sampled closed loop with ``solve_ivp`` restarted at every sample.

    Parameters
    ----------
    loop : SampledLoop
    duration : float
        Simulated time, s (a whole number of samples).
    method : str
        ``solve_ivp`` method.
    rtol, atol : float
        Tolerances (``atol`` defaults to ``rtol``).

    Returns
    -------
    t : ndarray (N + 1,)
        Sample times.
    X : ndarray (13, N + 1)
        Plant states at the samples.
    nfev : int
        Right-hand-side evaluations (all intervals).
    """
    from scipy.integrate import solve_ivp

    n = loop.n_samples(duration)
    h = loop.h
    tol_a = rtol if atol is None else atol
    X = np.empty((N_STATE, n + 1))
    X[:, 0] = x = loop.x0.copy()
    u, c = loop.u0.copy(), loop.c0.copy()
    nfev = 0
    for k in range(n):
        t = k * h
        u, c = loop.sample(t, x, u, c)
        sol = solve_ivp(
            loop.plant_derivative,
            (t, (k + 1) * h),
            x,
            method=method,
            rtol=rtol,
            atol=tol_a,
            args=(u,),
        )
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
        nfev += int(sol.nfev)
        X[:, k + 1] = x = sol.y[:, -1]
    return np.arange(n + 1) * h, X, nfev


def python_control_plant(loop: ClosedLoop) -> Any:
    """The plant alone as a python-control ``NonlinearIOSystem``.

    States: the 13 plant states; inputs: u; outputs: the state and the
    accelerations [p'', w'] (what the sampled controller measures).

    Parameters
    ----------
    loop : ClosedLoop

    Returns
    -------
    control.NonlinearIOSystem
    """
    import control as ct

    def plant_upd(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        loop.n_rhs += 1
        return loop.plant(t, np.ascontiguousarray(x), np.ascontiguousarray(u))[0]

    def plant_out(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        acc = loop.plant(t, np.ascontiguousarray(x), np.ascontiguousarray(u))[1]
        return np.concatenate([x, acc])

    return ct.nlsys(
        plant_upd,
        plant_out,
        name="plant",
        states=N_STATE,
        inputs=[f"u{i}" for i in range(4)],
        outputs=[f"x{i}" for i in range(N_STATE)] + [f"acc{i}" for i in range(6)],
    )


def sampled_python_control_response(
    loop: SampledLoop,
    duration: float,
    method: str = "RK45",
    rtol: float = 1e-9,
    atol: float | None = None,
    plant: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The sampled closed loop with python-control, one ``input_output_response`` per sample.

    python-control 0.10 cannot ``interconnect`` a continuous-time plant with a
    discrete-time (``dt = h``) controller ("Systems have incompatible
    timebases"), so this does what a user has to: at each sample read the
    accelerations from the plant system's output function
    (``plant.output``), run the controller (:meth:`SampledLoop.sample`), and
    simulate the plant over the sample period with the inputs held.

    Parameters
    ----------
    loop : SampledLoop
    duration : float
        Simulated time, s (a whole number of samples).
    method : str
        ``solve_ivp_method`` (python-control's default is RK45).
    rtol, atol : float
        Tolerances passed to ``solve_ivp`` (``atol`` defaults to ``rtol``).
    plant : control.NonlinearIOSystem, optional
        A system from :func:`python_control_plant` (built when omitted).

    Returns
    -------
    t : ndarray (N + 1,)
        Sample times.
    X : ndarray (13, N + 1)
        Plant states at the samples.
    """
    import control as ct

    sys_ = python_control_plant(loop) if plant is None else plant
    n = loop.n_samples(duration)
    h = loop.h
    kwargs = {"rtol": rtol, "atol": rtol if atol is None else atol}
    X = np.empty((N_STATE, n + 1))
    X[:, 0] = x = loop.x0.copy()
    u, c = loop.u0.copy(), loop.c0.copy()
    for k in range(n):
        t = k * h
        acc = np.asarray(sys_.output(t, x, u))[N_STATE:]
        u, c = loop.sample(t, x, u, c, acc)
        resp = ct.input_output_response(
            sys_,
            np.array([t, (k + 1) * h]),
            np.column_stack([u, u]),
            x,
            solve_ivp_method=method,
            solve_ivp_kwargs=kwargs,
        )
        X[:, k + 1] = x = np.asarray(resp.states)[:, -1]
    return np.arange(n + 1) * h, X
