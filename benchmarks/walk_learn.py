"""Benchmark of the walker's learning loop: the compass gait learning its PD reference
(:func:`ilc.walker.run.jobs.run_spec`) against the same loop built on ``solve_ivp`` steps.

Ours runs every trial as one compiled, error-controlled call at ``rtol = 1e-12`` (the
baseline's tolerance); the default fixed-step RK4 run is timed too (``rk4_s``,
``rk4_ratio``, ``rk4_error``). The baseline integrates every ZOH torque sample with
``solve_ivp`` RK45 on the hand-written NumPy dynamics (:mod:`benchmarks.baselines`), is
timed over a few steps and extrapolated. Both sides' post-impact errors of one reference
trial are measured against a ``solve_ivp`` run at ``rtol = atol = 1e-13``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry

GROUP = "walk_learn"
ORDER = 70

OURS_RTOL = 1e-12  # error-controlled trials (DOP853), as tight as the baseline's tolerance
BASELINE_TOL = 1e-12
EXACT_TOL = 1e-13
BASELINE_SLOPE_DEG = -3.0


def baseline_steps(reference, kp: np.ndarray, kd: np.ndarray, n: int) -> None:
    """``n`` steps of the PD learning loop on ``solve_ivp`` steps, from zero torque.

    The same algorithm as ours, on the -3 degree slope: the trial length ``min(K, M)``, the
    missing sample computed, the shorter of two consecutive steps updated.

    Parameters
    ----------
    reference : ilc.walker.reference.WalkerReference
        The reference (``M`` samples of ``Ts`` seconds, ``x*`` of shape ``(M + 1, 4)``).
    kp, kd : ndarray, shape (2, 4)
        The PD learning gains.
    n : int
        How many steps to walk.
    """
    from ilc.learn.laws import PDModified
    from ilc.walker.trials import dims

    x0, u, n_prev = reference.x0.copy(), np.zeros_like(reference.u), reference.samples
    for _ in range(n):
        x_post, xs = baselines.solve_ivp_zoh_step(
            x0,
            u,
            reference.sample_time,
            BASELINE_TOL,
            BASELINE_TOL,
            params={"slope": math.radians(BASELINE_SLOPE_DEG)},
            missing_sample=True,
        )
        length = min(len(xs) - 1, reference.samples, n_prev)
        e = reference.x[: length + 1] - xs[: length + 1]
        u[:length] = (
            PDModified(kp, kd)
            .lifted(dims(), length)
            .update(u[:length].ravel(), e.ravel())
            .reshape(length, 2)
        )
        x0, n_prev = x_post, min(len(xs) - 1, reference.samples)


def trial_errors(cg, reference) -> dict[str, float]:
    """Post-impact errors of one reference trial on flat ground, against ``solve_ivp``.

    Returns
    -------
    dict
        ``{"ours": ..., "rk4": ..., "baseline": ...}``: the largest state errors of our
        error-controlled trial, the default RK4 trial and the baseline's ``solve_ivp`` step.
    """
    from ilc.sim.steps import SimulationOptions
    from ilc.walker.trials import run_trial

    adaptive = SimulationOptions(rtol=OURS_RTOL)
    flat = {"slope": 0.0}
    x0, u, ts = reference.x0, reference.u, reference.sample_time
    ours_x = run_trial(cg, x0, u, reference, flat, options=adaptive).x_post
    rk4_x = run_trial(cg, x0, u, reference, flat).x_post
    exact = baselines.solve_ivp_zoh_step(x0, u, ts, EXACT_TOL, EXACT_TOL)[0]
    base_x = baselines.solve_ivp_zoh_step(x0, u, ts, BASELINE_TOL, BASELINE_TOL)[0]
    return {
        "ours": float(np.max(np.abs(ours_x - exact))),
        "rk4": float(np.max(np.abs(rk4_x - exact))),
        "baseline": float(np.max(np.abs(base_x - exact))),
    }


def _run_length(cg, prepared, n: int, per_step: float, n_base: int, errors) -> dict:
    """The ``walk_learn_<n>`` entry: ours and the RK4 default over ``n`` steps."""
    from ilc.walker.run import WalkLearnSpec, run_spec

    fields = dict(steps=n, continuation_steps=min(1000, n // 2))
    ours_spec = WalkLearnSpec(rtol=OURS_RTOL, **fields)
    rk4_spec = WalkLearnSpec.defaults_for(cg, **fields)  # the published results' RK4
    t0 = time.perf_counter()
    res = run_spec(cg, ours_spec, prepared=prepared)
    ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    rk4 = run_spec(cg, rk4_spec, prepared=prepared)
    rk4_s = time.perf_counter() - t0
    return entry(
        f"walk_learn_{n}",
        ours,
        f"the same learning loop with solve_ivp RK45 steps (rtol 1e-12), "
        f"extrapolated from {n_base} steps",
        per_step * n,
        ours_error=errors["ours"],
        baseline_error=errors["baseline"],
        steps_per_s=n / ours,
        converged=res.converged and rk4.converged,
        ours_rtol=OURS_RTOL,
        rk4_s=rk4_s,
        rk4_ratio=per_step * n / rk4_s,
        rk4_error=errors["rk4"],
    )


def run(quick: bool) -> list[dict]:
    """The walker's PD learning loop against the same loop built on ``solve_ivp`` steps.

    Returns
    -------
    list of dict
        One ``walk_learn_<steps>`` entry per run length (500, and 4000 unless ``quick``),
        with both sides' errors.
    """
    from generated import compass_gait as cg
    from ilc.walker.learning_operator import design_gains
    from ilc.walker.reference import make_reference

    reference = make_reference(cg)
    kp, kd, _, _ = design_gains(cg, reference)
    errors = trial_errors(cg, reference)
    n_base = 2 if quick else 4
    per_step = best(lambda: baseline_steps(reference, kp, kd, n_base), 1) / n_base
    return [
        _run_length(cg, (reference, kp, kd), n, per_step, n_base, errors)
        for n in ((500,) if quick else (500, 4000))
    ]
