"""Benchmark cases for learning: lifted ILC and its operator analysis, and the walker's
learning loop, each against the straightforward Python/SciPy loop.
"""

from __future__ import annotations

import time
from typing import Dict, List

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry


def _per_sample_learning(plant, kd, ref, trials):
    """The straightforward baseline: a Python loop over trials and samples (D-ILC, eq. 4.4)."""
    a, b, c = plant.A, plant.B[:, 0], plant.C
    m = ref.samples
    u = np.zeros(m)
    for _ in range(trials):
        x = ref.x[0].copy()
        e = [c @ (ref.x[0] - x)]
        for i in range(m):
            x = a @ x + b * u[i]
            e.append(c @ (ref.x[i + 1] - x))
        for i in range(m):
            u[i] = u[i] + kd @ (e[i + 1] - e[i])
    return u


def _naive_cyclic_operator(plant, kd, m):
    """Eq. 5.5 assembled entry block by entry block with matrix powers (the straightforward way)."""
    a, b, c = plant.A, plant.B, plant.C
    n = plant.n
    t = np.zeros((n + m, n + m))
    t[:n, :n] = np.linalg.matrix_power(a, m)
    for j in range(m):
        t[:n, n + j : n + j + 1] = np.linalg.matrix_power(a, m - 1 - j) @ b
    ia = np.eye(n) - a
    for i in range(m):
        t[n + i, :n] = kd @ c @ np.linalg.matrix_power(a, i) @ ia
        for j in range(i):
            t[n + i, n + j] = (kd @ c @ np.linalg.matrix_power(a, i - 1 - j) @ ia @ b)[0, 0]
        t[n + i, n + i] = 1 - (kd @ c @ b)[0, 0]
    return t


def bench_ilc(quick: bool) -> List[Dict]:
    """Lifted D-ILC on the pendulum, and the cyclic ``T_D`` analysis, against plain loops.

    Returns the entries ``learn_pendulum_<trials>`` and ``analyse_T_D_M<samples>``.
    """
    from ilc.learn.analysis import analyse
    from ilc.learn.laws import D
    from ilc.learn.operators import input_error_operator
    from ilc.learn.plants import LTIPlant, pendulum
    from ilc.learn.references import pd_tracking_reference
    from ilc.learn.runs import learn

    plant = pendulum()
    kd = np.array([[0.0, 0.5]])
    ref = pd_tracking_reference(plant, 40)
    trials = 500 if quick else 2500
    ours = best(lambda: learn(plant, D(kd), ref, trials), 3)
    base = best(lambda: _per_sample_learning(plant, kd[0], ref, trials), 1)
    out = [
        entry(
            f"learn_pendulum_{trials}",
            ours,
            "Python loop over trials and samples, numpy 2x2 algebra",
            base,
        )
    ]
    m = 300 if quick else 1000
    kd2 = np.array([[0.5, 0.5]])

    def ours_td():
        fresh = LTIPlant(plant.A, plant.B, plant.C, plant.ts)  # no cached lifting
        return analyse(input_error_operator(fresh, D(kd2), m, cyclic=True), first_input=2)

    def base_td():
        t = _naive_cyclic_operator(plant, kd2, m)
        eig, vec = np.linalg.eig(t)
        return eig, vec, np.linalg.norm(t, 2)

    ours_s = best(ours_td, 1)
    base_s = best(base_td, 1)
    out.append(
        entry(
            f"analyse_T_D_M{m}",
            ours_s,
            "entry-wise build with matrix powers + numpy eig/norm "
            "(ours adds the SVD null vector and condition number)",
            base_s,
        )
    )
    return out


OURS_RTOL = 1e-12  # error-controlled trials (DOP853), as tight as the baseline's tolerance


def bench_walk_learn(quick: bool) -> List[Dict]:
    """The walker's PD learning loop against the same loop built on ``solve_ivp`` steps.

    Ours runs every trial as one compiled, error-controlled call at ``rtol = 1e-12`` (the
    baseline's tolerance); the default fixed-step RK4 run is timed too (``rk4_s``,
    ``rk4_ratio``, ``rk4_error``).

    Returns one ``walk_learn_<steps>`` entry per run length, with both sides' errors.
    """
    import math

    from generated import compass_gait as cg
    from ilc.learn.laws import PDModified
    from ilc.sim.steps import SimulationOptions
    from ilc.walker.job import run as walk_learn
    from ilc.walker.learn_setup import LearnChoices
    from ilc.walker.learning_operator import design_gains
    from ilc.walker.reference import make_reference
    from ilc.walker.trials import dims, run_trial

    reference = make_reference(cg)
    kp, kd, _, _ = design_gains(cg, reference)
    adaptive = SimulationOptions(rtol=OURS_RTOL)
    flat = {"slope": 0.0}
    ours_x = run_trial(cg, reference.x0, reference.u, reference, flat, options=adaptive).x_post
    rk4_x = run_trial(cg, reference.x0, reference.u, reference, flat).x_post
    exact = baselines.solve_ivp_zoh_step(
        reference.x0, reference.u, reference.sample_time, 1e-13, 1e-13
    )[0]
    ours_err = float(np.max(np.abs(ours_x - exact)))
    rk4_err = float(np.max(np.abs(rk4_x - exact)))

    def baseline_steps(n):
        # The same algorithm, from zero torque on the -3 degree slope: trial length min(K, M),
        # the missing sample computed, the shorter of two consecutive steps updated.
        x0, u, n_prev = reference.x0.copy(), np.zeros_like(reference.u), reference.samples
        for _ in range(n):
            x_post, xs = baselines.solve_ivp_zoh_step(
                x0,
                u,
                reference.sample_time,
                1e-12,
                1e-12,
                params={"slope": math.radians(-3.0)},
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

    n_base = 2 if quick else 4
    per_step = best(lambda: baseline_steps(n_base), 1) / n_base
    base_err = float(
        np.max(
            np.abs(
                baselines.solve_ivp_zoh_step(
                    reference.x0, reference.u, reference.sample_time, 1e-12, 1e-12
                )[0]
                - exact
            )
        )
    )
    out = []
    for n in (500,) if quick else (500, 4000):
        kwargs = dict(continuation_steps=min(1000, n // 2), prepared=(reference, kp, kd))
        t0 = time.perf_counter()
        res = walk_learn(cg, "pd", n, choices=LearnChoices(rtol=OURS_RTOL), **kwargs)
        ours = time.perf_counter() - t0
        t0 = time.perf_counter()
        rk4 = walk_learn(cg, "pd", n, **kwargs)  # the default: the published results' RK4
        rk4_s = time.perf_counter() - t0
        out.append(
            entry(
                f"walk_learn_{n}",
                ours,
                f"the same learning loop with solve_ivp RK45 steps (rtol 1e-12), "
                f"extrapolated from {n_base} steps",
                per_step * n,
                ours_error=ours_err,
                baseline_error=base_err,
                steps_per_s=n / ours,
                converged=res.converged and rk4.converged,
                ours_rtol=OURS_RTOL,
                rk4_s=rk4_s,
                rk4_ratio=per_step * n / rk4_s,
                rk4_error=rk4_err,
            )
        )
    return out
