"""Benchmark of passive walking: one compass-gait step and a passive walk on the -3 degree
slope, against ``solve_ivp`` RK45 with a heel-strike event (the thesis' equations in NumPy).

Ours is the error-controlled compiled step at ``rtol = 1e-12`` (Dormand-Prince 8(5,3), one
compiled call per step, one per walk); the default fixed-step RK4 is timed too (``rk4_s``,
``rk4_ratio``, ``rk4_error``). The baseline's tolerance is the loosest whose post-impact error
is no worse than ours.
"""

from __future__ import annotations

import math
import time

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry

GROUP = "walking"
ORDER = 30
STEMS = {"passive_step": 45, "walk_": 57}

PASSIVE_RTOL = 1e-12  # ours: DOP853, post-impact error 6e-13 (the default RK4's: 1.7e-12)
SLOPE_DEG = -3.0
REFERENCE_TOL = 2.3e-14  # just above scipy's floor (100 eps)
BASELINE_TOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13)


def matched_tolerance(
    x0: np.ndarray, slope: float, reference: np.ndarray, ours_err: float
) -> tuple[float | None, float | None]:
    """The loosest RK45 tolerance whose post-impact error is no worse than ``ours_err``.

    Parameters
    ----------
    x0 : ndarray, shape (4,)
        The post-impact state starting the step.
    slope : float
        The slope (rad).
    reference : ndarray, shape (4,)
        The exact post-impact state the errors are measured against.
    ours_err : float
        Our step's largest post-impact error.

    Returns
    -------
    tol, err : float
        The tolerance and its error (the tightest tried, if none is as accurate as ours).
    """
    tol, err = None, None
    for tol in BASELINE_TOLS:
        x_post = baselines.solve_ivp_step(x0, slope, "RK45", tol, tol)[0]
        err = float(np.max(np.abs(x_post - reference)))
        if err <= ours_err:
            break
    return tol, err


def _passive_step(cg, x0, params, quick: bool) -> dict:
    """The ``passive_step`` entry (its ``baseline_s`` prices the walk too)."""
    from ilc.sim.hybrid import SimulationOptions, simulate_step

    slope = params["slope"]
    adaptive = SimulationOptions(rtol=PASSIVE_RTOL)
    reference = baselines.solve_ivp_step(x0, slope, "DOP853", REFERENCE_TOL, REFERENCE_TOL)[0]
    ours_x = simulate_step(cg, x0, params=params, options=adaptive).x_post
    ours_err = float(np.max(np.abs(ours_x - reference)))
    ours = best(lambda: simulate_step(cg, x0, params=params, options=adaptive), 5 if quick else 50)
    rk4_err = float(np.max(np.abs(simulate_step(cg, x0, params=params).x_post - reference)))
    rk4 = best(lambda: simulate_step(cg, x0, params=params), 5 if quick else 20)
    tol, err = matched_tolerance(x0, slope, reference, ours_err)
    base = best(lambda: baselines.solve_ivp_step(x0, slope, "RK45", tol, tol), 2 if quick else 3)
    matched = "matched" if err <= ours_err else "closest reachable"
    return entry(
        "passive_step",
        ours,
        f"solve_ivp RK45 + events, numpy RHS, rtol=atol={tol:g} ({matched} accuracy)",
        base,
        ours_error=ours_err,
        baseline_error=err,
        ours_rtol=PASSIVE_RTOL,
        rk4_s=rk4,
        rk4_ratio=base / rk4,
        rk4_error=rk4_err,
    )


def _walk(cg, x0, params, step_s: float, quick: bool) -> dict:
    """The ``walk_<steps>`` entry, against ``step_s`` (the baseline's step) times the steps."""
    from ilc.sim.hybrid import SimulationOptions, walk

    n = 200 if quick else 1000
    t0 = time.perf_counter()
    result = walk(cg, x0, n, params=params, options=SimulationOptions(rtol=PASSIVE_RTOL))
    ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    rk4_walk = walk(cg, x0, n, params=params)
    rk4_s = time.perf_counter() - t0
    if result.fell or rk4_walk.fell:
        raise RuntimeError(f"walk_{n}: the passive walker fell")
    return entry(
        f"walk_{n}",
        ours,
        f"the passive_step baseline x {n} (extrapolated)",
        step_s * n,
        steps_per_s=n / ours,
        ours_rtol=PASSIVE_RTOL,
        rk4_s=rk4_s,
        rk4_ratio=step_s * n / rk4_s,
    )


def run(quick: bool) -> list[dict]:
    """One passive step and a passive walk against ``solve_ivp`` RK45 with events.

    Returns
    -------
    list of dict
        The entries ``passive_step`` and ``walk_<steps>`` (200 steps when ``quick``, else
        1000).
    """
    from generated import compass_gait as cg
    from ilc.sim.poincare import fixed_point

    params = {"slope": math.radians(SLOPE_DEG)}
    x0 = fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params=params).state
    step = _passive_step(cg, x0, params, quick)
    return [step, _walk(cg, x0, params, step["baseline_s"], quick)]
