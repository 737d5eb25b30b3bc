"""Benchmark of the compiled model code itself: compass-gait dynamics calls, one state and
batched, and fixed-step RK4 rollouts, against the code a user would otherwise call.

The baselines are SymPy ``lambdify`` of the same equations, the hand-written NumPy of
:mod:`benchmarks.baselines`, a ``casadi.Function`` call and a Python loop of NumPy RK4 steps.
SymPy is imported only here, inside :func:`lambdified_dynamics`, when the group runs.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry

GROUP = "dynamics"
ORDER = 20
STEMS = {"rk4_rollout": 20}

BATCH_STATES = 100_000
ROLLOUT_STEPS = 100_000
ROLLOUT_H = 1e-4
STATE = (0.2, -0.4, -0.8, 2.1)
PARAMETER_ORDER = ("m", "m_h", "a", "b", "g", "slope")


def random_states(n: int, seed: int = 0) -> np.ndarray:
    """``n`` compass-gait states drawn uniformly from a box around the gait.

    Returns
    -------
    ndarray, shape (n, 4)
    """
    rng = np.random.default_rng(seed)
    return rng.uniform([-0.4, -0.8, -2.0, -3.0], [0.4, 0.8, 2.0, 3.0], size=(n, 4))


def lambdified_dynamics() -> Callable[..., list]:
    """SymPy ``lambdify`` of the same compass-gait dynamics (explicit 2x2 solve).

    Returns
    -------
    callable
        ``f(q1, q2, dq1, dq2, u1, u2, *params) -> [dq1, dq2, ddq1, ddq2]``, with the
        parameters in :data:`PARAMETER_ORDER`; arguments may be arrays of one shape.
    """
    import sympy as sp

    from symbolic import derive
    from symbolic.models import load

    d = derive(load("compass_gait"))
    ddq = d.mass_matrix.LUsolve(d.generalised_force)
    dx = sp.Matrix.vstack(d.dq, ddq)
    return sp.lambdify([*d.x, *d.u, *d.params], list(dx), modules="numpy")


def _single_calls(lam, quick: bool) -> list[dict]:
    """The ``dynamics_call*`` entries: one state, against lambdify, NumPy and CasADi."""
    import casadi as ca

    from generated import compass_gait as cg

    p = baselines.THESIS_PARAMS
    pv = [p[k] for k in PARAMETER_ORDER]
    x, u = np.array(STATE), np.zeros(2)
    reps, number = (3, 2000) if quick else (7, 20000)
    ours = best(lambda: cg.dynamics(x, u), reps, number)
    lam_s = best(lambda: lam(*x, *u, *pv), reps, number // 4)
    numpy_s = best(lambda: baselines.dynamics(x, u, **p), reps, number // 4)
    f_ca, pdm = cg.casadi_function("dynamics"), ca.DM(pv)
    casadi_s = best(lambda: f_ca(x, u, pdm), reps, number // 4)
    return [
        entry("dynamics_call", ours, "sympy lambdify, one state", lam_s),
        entry("dynamics_call_numpy", ours, "hand-written numpy, one state", numpy_s),
        entry(
            "dynamics_call_casadi", ours, "casadi.Function call (DM in/out), one state", casadi_s
        ),
    ]


def _batch_calls(lam, quick: bool) -> list[dict]:
    """The ``dynamics_batch*`` entries: :data:`BATCH_STATES` states in one call."""
    from generated import compass_gait as cg
    from generated._backends import batch_threads

    p = baselines.THESIS_PARAMS
    pv = [p[k] for k in PARAMETER_ORDER]
    X = random_states(BATCH_STATES)
    U = np.zeros((BATCH_STATES, 2))
    reps = 3 if quick else 10
    ours = best(lambda: cg.dynamics(X, U), reps)
    numpy_s = best(lambda: baselines.dynamics(X, U, **p), reps)
    cols = [X[:, i] for i in range(4)] + [U[:, 0], U[:, 1]]
    lam_s = best(lambda: lam(*cols, *pv), reps)
    extras = dict(states_per_s=BATCH_STATES / ours, threads=batch_threads())
    return [
        entry(
            "dynamics_batch",
            ours,
            f"hand-written vectorised numpy, {BATCH_STATES} states",
            numpy_s,
            **extras,
        ),
        entry(
            "dynamics_batch_lambdify",
            ours,
            f"sympy lambdify on numpy arrays, {BATCH_STATES} states",
            lam_s,
            **extras,
        ),
    ]


def _rollout(quick: bool) -> dict:
    """The ``rk4_rollout_step`` entry: one compiled rollout against a Python RK4 loop."""
    from generated import compass_gait as cg

    p = baselines.THESIS_PARAMS
    x, u, h = np.array(STATE), np.zeros(2), ROLLOUT_H
    ours = best(lambda: cg.rollout(x, u, h, ROLLOUT_STEPS), 3 if quick else 7) / ROLLOUT_STEPS
    n_py = 2000 if quick else 10000

    def python_loop():
        xs = x.copy()
        for _ in range(n_py):
            xs = baselines.rk4_step(xs, u, h, p)

    base = best(python_loop, 3 if quick else 5) / n_py
    return entry("rk4_rollout_step", ours, "python loop of numpy RK4 steps (per step)", base)


def run(quick: bool) -> list[dict]:
    """Compass-gait dynamics calls, one state and batched, and RK4 rollouts.

    Returns
    -------
    list of dict
        The entries ``dynamics_call``, ``dynamics_call_numpy``, ``dynamics_call_casadi``,
        ``dynamics_batch``, ``dynamics_batch_lambdify`` and ``rk4_rollout_step``.
    """
    lam = lambdified_dynamics()
    return [*_single_calls(lam, quick), *_batch_calls(lam, quick), _rollout(quick)]
