"""Benchmark cases for the compiled model code: regeneration and compilation, dynamics calls
(single, batched, RK4 rollout) and passive walking, each against its plain baseline.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

from benchmarks import baselines
from benchmarks.timing import best, entry

ROOT = Path(__file__).resolve().parents[2]  # the repository (for `python -m symbolic`)
BATCH_STATES = 100_000
ROLLOUT_STEPS = 100_000


def _random_states(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform([-0.4, -0.8, -2.0, -3.0], [0.4, 0.8, 2.0, 3.0], size=(n, 4))


def _lambdified_dynamics():
    """SymPy ``lambdify`` of the same compass-gait dynamics (explicit 2x2 solve)."""
    import sympy as sp

    from symbolic import derive
    from symbolic.models import load

    d = derive(load("compass_gait"))
    ddq = d.mass_matrix.LUsolve(d.generalised_force)
    dx = sp.Matrix.vstack(d.dq, ddq)
    f = sp.lambdify([*d.x, *d.u, *d.params], list(dx), modules="numpy")
    return f


def bench_regenerate(quick: bool) -> List[Dict]:
    """Regenerating all models (against a 60 s budget) and compiling them from a cold cache.

    Returns the entries ``regenerate`` and ``compile``.
    """
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "symbolic", "regenerate", "--out", tmp],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        regen = time.perf_counter() - t0
        env = dict(os.environ, ILC_CACHE_DIR=str(Path(tmp) / "cache"))
        code = (
            "import time, pathlib; from generated import _build, manifest; t=time.perf_counter();"
            "[_build.ensure_library(n, pathlib.Path('generated')/e['c_source']) for n, e in "
            "manifest()['models'].items()]; print(time.perf_counter()-t)"
        )
        out = subprocess.run(
            [sys.executable, "-c", code],
            cwd=ROOT,
            env=env,
            check=True,
            capture_output=True,
            text=True,
        )
        compile_s = float(out.stdout.strip().splitlines()[-1])
    return [
        entry("regenerate", regen, "60 s budget for regenerating all models", 60.0),
        entry("compile", compile_s, "none (one-off cost, all models, cold cache)", None),
    ]


def bench_dynamics(quick: bool) -> List[Dict]:
    """Compass-gait dynamics calls, one state and batched, and RK4 rollouts.

    Baselines: SymPy ``lambdify``, hand-written NumPy, CasADi and a Python RK4 loop. Returns
    the ``dynamics_*`` and ``rk4_rollout_step`` entries.
    """
    from generated import compass_gait as cg
    from generated._backends import batch_threads

    p = baselines.THESIS_PARAMS
    pv = [p[k] for k in ("m", "m_h", "a", "b", "g", "slope")]
    x, u = np.array([0.2, -0.4, -0.8, 2.1]), np.zeros(2)
    reps = 3 if quick else 7
    out = []

    number = 2000 if quick else 20000
    ours = best(lambda: cg.dynamics(x, u), reps, number)
    lam = _lambdified_dynamics()
    lam_single = best(lambda: lam(*x, *u, *pv), reps, number // 4)
    out.append(entry("dynamics_call", ours, "sympy lambdify, one state", lam_single))
    np_single = best(lambda: baselines.dynamics(x, u, **p), reps, number // 4)
    out.append(entry("dynamics_call_numpy", ours, "hand-written numpy, one state", np_single))
    import casadi as ca

    f_ca = cg.casadi_function("dynamics")
    pdm = ca.DM(pv)
    ca_single = best(lambda: f_ca(x, u, pdm), reps, number // 4)
    out.append(
        entry(
            "dynamics_call_casadi", ours, "casadi.Function call (DM in/out), one state", ca_single
        )
    )

    X = _random_states(BATCH_STATES)
    U = np.zeros((BATCH_STATES, 2))
    breps = 3 if quick else 10
    ours_b = best(lambda: cg.dynamics(X, U), breps)
    numpy_b = best(lambda: baselines.dynamics(X, U, **p), breps)
    cols = [X[:, i] for i in range(4)] + [U[:, 0], U[:, 1]]
    lam_b = best(lambda: lam(*cols, *pv), breps)
    rate = BATCH_STATES / ours_b
    threads = batch_threads()  # how many threads our batch call splits across
    out.append(
        entry(
            "dynamics_batch",
            ours_b,
            f"hand-written vectorised numpy, {BATCH_STATES} states",
            numpy_b,
            states_per_s=rate,
            threads=threads,
        )
    )
    out.append(
        entry(
            "dynamics_batch_lambdify",
            ours_b,
            f"sympy lambdify on numpy arrays, {BATCH_STATES} states",
            lam_b,
            states_per_s=rate,
            threads=threads,
        )
    )

    h = 1e-4
    ours_r = best(lambda: cg.rollout(x, u, h, ROLLOUT_STEPS), reps) / ROLLOUT_STEPS
    n_py = 2000 if quick else 10000

    def python_loop():
        xs = x.copy()
        for _ in range(n_py):
            xs = baselines.rk4_step(xs, u, h, p)

    base_r = best(python_loop, 3 if quick else 5) / n_py
    out.append(
        entry("rk4_rollout_step", ours_r, "python loop of numpy RK4 steps (per step)", base_r)
    )
    return out


PASSIVE_RTOL = 1e-12  # ours: DOP853, post-impact error 6e-13 (the default RK4's: 1.7e-12)


def bench_walking(quick: bool) -> List[Dict]:
    """One passive step and a passive walk against ``solve_ivp`` RK45 with events.

    Ours is the error-controlled compiled step at ``rtol = 1e-12`` (Dormand-Prince 8(5,3),
    one compiled call per step, one per walk); the default fixed-step RK4 is timed too
    (``rk4_s``, ``rk4_ratio``, ``rk4_error``). The baseline's tolerance is the loosest whose
    post-impact error is no worse than ours. Returns the entries ``passive_step`` and
    ``walk_<steps>``.
    """
    import math

    from generated import compass_gait as cg
    from ilc.sim.hybrid import SimulationOptions, simulate_step, walk
    from ilc.sim.poincare import fixed_point

    slope = math.radians(-3.0)
    params = {"slope": slope}
    adaptive = SimulationOptions(rtol=PASSIVE_RTOL)
    x0 = fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params=params).state
    reference = baselines.solve_ivp_step(x0, slope, "DOP853", 2.3e-14, 2.3e-14)[0]
    ours_x = simulate_step(cg, x0, params=params, options=adaptive).x_post
    ours_err = float(np.max(np.abs(ours_x - reference)))
    ours = best(lambda: simulate_step(cg, x0, params=params, options=adaptive), 5 if quick else 50)
    rk4_err = float(np.max(np.abs(simulate_step(cg, x0, params=params).x_post - reference)))
    rk4 = best(lambda: simulate_step(cg, x0, params=params), 5 if quick else 20)
    # The loosest RK45 tolerance whose post-impact error is no worse than ours.
    tol, err = None, None
    for tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        err = float(
            np.max(np.abs(baselines.solve_ivp_step(x0, slope, "RK45", tol, tol)[0] - reference))
        )
        if err <= ours_err:
            break
    base = best(lambda: baselines.solve_ivp_step(x0, slope, "RK45", tol, tol), 2 if quick else 3)
    matched = "matched" if err <= ours_err else "closest reachable"
    out = [
        entry(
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
    ]
    n = 200 if quick else 1000
    t0 = time.perf_counter()
    result = walk(cg, x0, n, params=params, options=adaptive)
    ours_walk = time.perf_counter() - t0
    t0 = time.perf_counter()
    rk4_walk = walk(cg, x0, n, params=params)
    rk4_walk_s = time.perf_counter() - t0
    assert not result.fell and not rk4_walk.fell
    out.append(
        entry(
            f"walk_{n}",
            ours_walk,
            f"the passive_step baseline x {n} (extrapolated)",
            base * n,
            steps_per_s=n / ours_walk,
            ours_rtol=PASSIVE_RTOL,
            rk4_s=rk4_walk_s,
            rk4_ratio=base * n / rk4_walk_s,
        )
    )
    return out
