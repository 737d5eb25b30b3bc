"""Benchmark of a multi-phase walker: one passive kneed-walker step (knee strike, then heel
strike) against ``solve_ivp`` RK45 with terminal events, the baseline a user would write.

The baseline calls the generated per-phase dynamics from Python for every right-hand-side
evaluation (3 us each, faster than numpy code would be) and the generated impact maps, so the
ratio measures the compiled phase loop, not the model code. Its tolerance is the loosest
whose post-impact error, against a DOP853 rtol 1e-13 run of the same baseline, is no worse
than ours.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks.timing import best, entry

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

GROUP = "phases"
ORDER = 50
STEMS = {"kneed_step": 50}

SLOPE = -0.0504  # Hsu Chen (2007)


def solve_ivp_kneed_step(
    model: WalkerModel,
    x0: np.ndarray,
    params: dict[str, float],
    method: str = "RK45",
    tol: float = 1e-10,
) -> np.ndarray:
    """One step of the kneed walker by ``solve_ivp``: the post-heel-strike state.

    Parameters
    ----------
    model : WalkerModel
        The kneed walker (phases ``dynamics`` then ``dynamics_straight``).
    x0 : ndarray, shape (n_x,)
        The post-impact state starting the step.
    params : dict
        Parameter overrides.
    method : str
        The ``solve_ivp`` method.
    tol : float
        Its ``rtol`` and ``atol``.

    Returns
    -------
    ndarray, shape (n_x,)
        The state after the heel strike.
    """
    from scipy.integrate import solve_ivp

    u = np.zeros(model.n_u)

    def knee(t, x):  # armed once the knee has flexed, as declared
        return -x[2] if t > 0.05 else 1.0

    def heel(t, x):  # the swing foot ahead of the stance foot
        foot = model.swing_foot(x[: model.n_q], **params)
        return foot[1] if foot[0] > 1e-3 else 1.0

    x = np.asarray(x0, dtype=float)
    for rhs, event, reset in (
        (model.dynamics, knee, model.impact_knee_strike),
        (model.dynamics_straight, heel, model.impact),
    ):
        event.terminal, event.direction = True, -1
        sol = solve_ivp(
            lambda t, z, rhs=rhs: rhs(z, u, **params),
            (0.0, 3.0),
            x,
            method=method,
            rtol=tol,
            atol=tol,
            events=event,
        )
        x = reset(sol.y_events[0][0], **params)
    return x


def run(quick: bool) -> list[dict]:
    """The entry ``kneed_step``: our compiled multi-phase step against the baseline above."""
    from generated import kneed_walker as kw
    from ilc.sim.hybrid import simulate_step
    from ilc.sim.poincare import fixed_point

    params = {"slope": SLOPE}
    x0 = fixed_point(kw, kw.default_state, params=params).state
    reference = solve_ivp_kneed_step(kw, x0, params, "DOP853", 1e-13)
    ours_err = float(np.max(np.abs(simulate_step(kw, x0, params=params).x_post - reference)))
    ours = best(lambda: simulate_step(kw, x0, params=params), 5 if quick else 20)
    tol, err = None, None
    for tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        err = float(np.max(np.abs(solve_ivp_kneed_step(kw, x0, params, "RK45", tol) - reference)))
        if err <= ours_err:
            break
    base = best(lambda: solve_ivp_kneed_step(kw, x0, params, "RK45", tol), 2 if quick else 3)
    matched = "matched" if err <= ours_err else "closest reachable"
    return [
        entry(
            "kneed_step",
            ours,
            f"solve_ivp RK45 + events on the generated phase dynamics, rtol=atol={tol:g} "
            f"({matched} accuracy)",
            base,
            ours_error=ours_err,
            baseline_error=err,
        )
    ]
