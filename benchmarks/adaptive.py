"""Benchmarks of the error-controlled integrator (``SimulationOptions(rtol=...)``).

``passive_step_adaptive_<tol>``: one passive compass-gait step by :func:`simulate_step` at
``rtol = atol = tol`` with ``integrator="dop853"`` (the baseline's method, so that the ratio
is the implementation's: at 1e-6 the default Dormand-Prince 5(4) is cheaper but 15x less
accurate than DOP853 at the same tolerance), the whole step one compiled call, against
``solve_ivp`` DOP853 at the same ``rtol``/``atol``
with a terminal heel-strike event (numpy right-hand side, the thesis' equations). Both
sides' post-impact errors are reported against a ``solve_ivp`` DOP853 run at
``rtol = atol = 2.3e-14`` (scipy's floor); ours must be no worse than 10x the baseline's.
"""

from __future__ import annotations

import math

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry

GROUP = "adaptive"
ORDER = 40
STEMS = {"passive_step_adaptive": 40}

TOLERANCES = (1e-6, 1e-12)
REFERENCE_TOL = 2.3e-14  # just above scipy's floor (100 eps)
SLOPE_DEG = -3.0


def passive_limit_cycle() -> tuple[np.ndarray, dict[str, float]]:
    """The -3 degree passive gait's post-impact state (by Newton on the RK4 step map).

    Returns
    -------
    x0 : ndarray, shape (4,)
        The fixed point of the step map.
    params : dict
        The parameter overrides of the slope (``{"slope": rad}``).
    """
    from generated import compass_gait as cg
    from ilc.sim.poincare import fixed_point

    params = {"slope": math.radians(SLOPE_DEG)}
    return fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params=params).state, params


def _at_tolerance(tol: float, x0, params, reference, quick: bool) -> dict:
    """The ``passive_step_adaptive_<tol>`` entry of one tolerance."""
    from generated import compass_gait as cg
    from ilc.sim.compiled_step import trial_loop
    from ilc.sim.hybrid import simulate_step
    from ilc.sim.steps import SimulationOptions

    slope = params["slope"]
    options = SimulationOptions(rtol=tol, integrator="dop853")
    ours_x = simulate_step(cg, x0, params=params, options=options).x_post
    ours_err = float(np.max(np.abs(ours_x - reference)))
    ours = best(lambda: simulate_step(cg, x0, params=params, options=options), 5 if quick else 50)
    base_x = baselines.solve_ivp_step(x0, slope, "DOP853", tol, tol)[0]
    base_err = float(np.max(np.abs(base_x - reference)))
    base = best(lambda: baselines.solve_ivp_step(x0, slope, "DOP853", tol, tol), 2 if quick else 5)
    evals = trial_loop(cg, params, options).walk(x0, 1, np.zeros((1, 2)), 3.0).n_evals
    return entry(
        f"passive_step_adaptive_{tol:g}",
        ours,
        f"solve_ivp DOP853 + events, numpy RHS, rtol=atol={tol:g} (the same tolerance)",
        base,
        ours_error=ours_err,
        baseline_error=base_err,
        error_ratio=ours_err / base_err if base_err > 0 else math.inf,
        integrator=options.method,
        dynamics_evaluations=int(evals),
    )


def run(quick: bool) -> list[dict]:
    """The ``passive_step_adaptive_<tol>`` entries (see the module docstring).

    Returns
    -------
    list of dict
        One entry per tolerance, with ``ours_error``, ``baseline_error``, the integrator and
        the dynamics evaluations of our step.
    """
    x0, params = passive_limit_cycle()
    reference = baselines.solve_ivp_step(
        x0, params["slope"], "DOP853", REFERENCE_TOL, REFERENCE_TOL
    )[0]
    return [_at_tolerance(tol, x0, params, reference, quick) for tol in TOLERANCES]
