"""Benchmark of learning on a many-joint walker: the five-link RABBIT learning an optimised gait
against the same learning loop built on ``solve_ivp`` steps, the loop a user would write.

Ours: :func:`ilc.walker.run.jobs.run_spec` (norm-optimal law, periodic LQR feedback, the gait
optimiser's gait), prepared once outside the timing, every trial one compiled call with error
control at ``rtol = atol = 1e-9`` (``--rtol``: Dormand-Prince 5(4), the method of
``solve_ivp``'s RK45, :mod:`ilc.sim.compiled_step`). The baseline integrates every ZOH torque
sample with ``solve_ivp`` RK45 on the generated dynamics called from Python (the sample's torque
from the same feedback law at the sample start), a terminal heel-strike event, the generated impact
map, the missing sample by one more sample without the event, and the same law update. It is
timed over a few steps and extrapolated.

The headline baseline runs at ``rtol = atol = 1e-12``, as the compass gait's ``walk_learn_<n>``
entries do (both sides' post-impact errors against a DOP853 rtol 1e-13 run are reported). The
entry also gives ``matched_ratio``: against the loosest tolerance whose error is no worse than
ours, the ratio a user who tunes ``solve_ivp`` down to our accuracy would see, and
``same_tolerance_ratio``: against ``solve_ivp`` RK45 at our own tolerance, the same method and
the same error control, so the ratio is the implementation's alone.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from benchmarks.timing import best, entry

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.walker.run.setup import LearnSetup

GROUP = "walkers"
ORDER = 90
STEMS = {"walk_learn_five_link": 55}

STEPS = 1000
OURS_RTOL = 1e-9
CHOICES = dict(
    law="norm-optimal",
    reference="optimised",
    period=0.6,
    step_length=0.45,
    feedback="lqr",
    rtol=OURS_RTOL,
)
PARAMS = {"slope": 0.0}
MIN_FOOT_AHEAD = 1e-3  # m: the heel strike counts once the swing foot is ahead
MAX_SAMPLES = 100
BASELINE_TOL = 1e-12  # as the compass gait's walk_learn_<n> baseline


def solve_ivp_trial(
    model: WalkerModel,
    x0: np.ndarray,
    u_ff: np.ndarray,
    setup: LearnSetup,
    method: str = "RK45",
    tol: float = 1e-10,
    params: dict[str, float] = PARAMS,
):
    """One learning trial by ``solve_ivp``, one integration per ZOH sample.

    Parameters
    ----------
    model : WalkerModel
        A one-phase walker (heel strike only).
    x0 : ndarray, shape (n_x,)
        The post-impact state starting the step.
    u_ff : ndarray, shape (M, n_u)
        The feedforward samples (the last one held past ``M Ts``).
    setup : ilc.walker.run.setup.LearnSetup
        Gives the reference (``M``, ``Ts``, ``x*``) and the feedback gains ``k_fb``
        (feedback scale 1).
    method : str
        The ``solve_ivp`` method.
    tol : float
        Its ``rtol`` and ``atol``.
    params : dict
        Parameter overrides (default flat ground).

    Returns
    -------
    x_post : ndarray, shape (n_x,)
        The post-impact state.
    x_samples : ndarray, shape (min(K, M) + 1, n_x)
        The sample states before the impact, and the missing sample if the step was short.
    """
    from scipy.integrate import solve_ivp

    ref, k_fb = setup.reference, setup.k_fb
    m, ts = ref.samples, ref.sample_time

    def heel(t, x):
        foot = model.swing_foot(x[: model.n_q], **params)
        return foot[1] if foot[0] > MIN_FOOT_AHEAD else 1.0

    heel.terminal, heel.direction = True, -1
    x, samples = np.asarray(x0, dtype=float), []
    for k in range(MAX_SAMPLES):
        samples.append(x)
        gain = k_fb if k_fb.ndim == 2 else k_fb[min(k, len(k_fb) - 1)]
        u = u_ff[min(k, m - 1)] + gain @ (ref.x[min(k, m)] - x)

        def rhs(t, z, u=u):
            return model.dynamics(z, u, **params)

        opts = dict(method=method, rtol=tol, atol=tol)
        sol = solve_ivp(rhs, (0.0, ts), x, events=heel, **opts)
        if sol.t_events[0].size:
            if len(samples) <= m:  # the missing sample: this sample's dynamics, no event
                samples.append(solve_ivp(rhs, (0.0, ts), x, **opts).y[:, -1])
            x_post = model.impact(sol.y_events[0][0], **params)
            return np.asarray(x_post, dtype=float), np.array(samples[: m + 1])
        x = sol.y[:, -1]
    raise RuntimeError(f"solve_ivp baseline: no heel strike within {MAX_SAMPLES} samples")


def baseline_steps(model: WalkerModel, setup: LearnSetup, n: int, tol: float) -> None:
    """``n`` steps of the learning loop on :func:`solve_ivp_trial`, from ``x*(0)`` and zero
    feedforward: the trial length ``min(K, M)``, the shorter of two consecutive steps updated
    by the setup's law, as :func:`ilc.walker.pd_ilc.pd_ilc` does."""
    ref = setup.reference
    x0, u, n_prev = ref.x0.copy(), np.zeros_like(ref.u), ref.samples
    for _ in range(n):
        x_post, xs = solve_ivp_trial(model, x0, u, setup, "RK45", tol)
        length = min(len(xs) - 1, n_prev)
        if length >= 2:
            e = ref.x[: length + 1] - xs[: length + 1]
            u = u.copy()
            u[:length] = setup.law.update(u[:length], e, x_post - x0)
        x0, n_prev = x_post, len(xs) - 1


def run(quick: bool) -> list[dict]:
    """The entry ``walk_learn_five_link_1000``: RABBIT's learning loop against the baseline.

    Returns
    -------
    list of dict
        One entry, with both sides' post-impact errors of one reference trial, the run's
        state error reduction and final feedback share, and the baseline's tolerance.
    """
    import generated
    from ilc.sim.steps import SimulationOptions
    from ilc.walker.run import WalkLearnSpec, prepare, run_spec
    from ilc.walker.trials import run_trial

    fl = generated.get("five_link")
    choices = WalkLearnSpec(**CHOICES)
    setup = prepare(fl, choices)
    ref = setup.reference
    exact = solve_ivp_trial(fl, ref.x0, ref.u, setup, "DOP853", 1e-13)[0]
    options = SimulationOptions(rtol=OURS_RTOL)
    ours_x = run_trial(fl, ref.x0, ref.u, ref, PARAMS, 1.0, setup.k_fb, options).x_post
    ours_err = float(np.max(np.abs(ours_x - exact)))

    def error_at(tol):
        return float(np.max(np.abs(solve_ivp_trial(fl, ref.x0, ref.u, setup, tol=tol)[0] - exact)))

    matched_tol, matched_err = None, None
    for matched_tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        matched_err = error_at(matched_tol)
        if matched_err <= ours_err:
            break
    tol = BASELINE_TOL
    err = error_at(tol)
    n_base = 2 if quick else 4
    per_step = best(lambda: baseline_steps(fl, setup, n_base, tol), 1) / n_base
    matched_step = best(lambda: baseline_steps(fl, setup, 2, matched_tol), 1) / 2
    same_step = best(lambda: baseline_steps(fl, setup, 2, OURS_RTOL), 1) / 2
    spec = choices.replace(steps=STEPS)
    t0 = time.perf_counter()
    res = run_spec(fl, spec, prepared=setup)
    ours = time.perf_counter() - t0
    if res.fell:
        raise RuntimeError(f"walk_learn_five_link_{STEPS}: the walker fell")
    return [
        entry(
            f"walk_learn_five_link_{STEPS}",
            ours,
            f"the same learning loop with solve_ivp RK45 steps on the generated dynamics, "
            f"rtol=atol={tol:g} (as walk_learn_<n>), extrapolated from {n_base} steps",
            per_step * STEPS,
            ours_error=ours_err,
            baseline_error=err,
            baseline_step_s=per_step,
            matched_tolerance=matched_tol,
            matched_error=matched_err,
            matched_ratio=matched_step * STEPS / ours,
            same_tolerance_ratio=same_step * STEPS / ours,
            same_tolerance_error=error_at(OURS_RTOL),
            ours_rtol=OURS_RTOL,
            steps_per_s=STEPS / ours,
            state_error_reduction=res.state_error_reduction,
            feedback_share=res.feedback_share,
        )
    ]
