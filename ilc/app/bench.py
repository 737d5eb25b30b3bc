"""``ilc bench``: our compiled code against the baseline a user would write, in one run.

Each entry is ``{"name", "ours_s", "baseline", "baseline_s", "ratio"}`` with
``ratio = baseline_s / ours_s`` (above 1: we are faster), plus entry-specific extras. Times
are the best of several repetitions (``time.perf_counter``), both sides measured in the same
process and run. Entries that time one-off costs against a budget name the budget as their
baseline. New benchmarks are entries of :data:`BENCHMARKS`.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np

from ilc.app import baselines
from ilc.errors import InputError

ROOT = Path(__file__).resolve().parents[2]  # the repository (for `python -m symbolic`)
BATCH_STATES = 100_000
ROLLOUT_STEPS = 100_000


def _best(fn: Callable[[], object], repeats: int, number: int = 1) -> float:
    """Best per-call time of ``fn`` over ``repeats`` rounds of ``number`` calls."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def _entry(name, ours_s, baseline, baseline_s, **extra) -> Dict:
    ratio = None if baseline_s is None else baseline_s / ours_s
    return {
        "name": name,
        "ours_s": ours_s,
        "baseline": baseline,
        "baseline_s": baseline_s,
        "ratio": ratio,
        **extra,
    }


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


# -- entries ---------------------------------------------------------------------------------


def bench_regenerate(quick: bool) -> List[Dict]:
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
        _entry("regenerate", regen, "60 s budget for regenerating all models", 60.0),
        _entry("compile", compile_s, "none (one-off cost, all models, cold cache)", None),
    ]


def bench_dynamics(quick: bool) -> List[Dict]:
    from generated import compass_gait as cg

    p = baselines.THESIS_PARAMS
    pv = [p[k] for k in ("m", "m_h", "a", "b", "g", "slope")]
    x, u = np.array([0.2, -0.4, -0.8, 2.1]), np.zeros(2)
    reps = 3 if quick else 7
    out = []

    number = 2000 if quick else 20000
    ours = _best(lambda: cg.dynamics(x, u), reps, number)
    lam = _lambdified_dynamics()
    lam_single = _best(lambda: lam(*x, *u, *pv), reps, number // 4)
    out.append(_entry("dynamics_call", ours, "sympy lambdify, one state", lam_single))
    np_single = _best(lambda: baselines.dynamics(x, u, **p), reps, number // 4)
    out.append(_entry("dynamics_call_numpy", ours, "hand-written numpy, one state", np_single))
    import casadi as ca

    f_ca = cg.casadi_function("dynamics")
    pdm = ca.DM(pv)
    ca_single = _best(lambda: f_ca(x, u, pdm), reps, number // 4)
    out.append(
        _entry(
            "dynamics_call_casadi", ours, "casadi.Function call (DM in/out), one state", ca_single
        )
    )

    X = _random_states(BATCH_STATES)
    U = np.zeros((BATCH_STATES, 2))
    breps = 3 if quick else 10
    ours_b = _best(lambda: cg.dynamics(X, U), breps)
    numpy_b = _best(lambda: baselines.dynamics(X, U, **p), breps)
    cols = [X[:, i] for i in range(4)] + [U[:, 0], U[:, 1]]
    lam_b = _best(lambda: lam(*cols, *pv), breps)
    rate = BATCH_STATES / ours_b
    out.append(
        _entry(
            "dynamics_batch",
            ours_b,
            f"hand-written vectorised numpy, {BATCH_STATES} states",
            numpy_b,
            states_per_s=rate,
        )
    )
    out.append(
        _entry(
            "dynamics_batch_lambdify",
            ours_b,
            f"sympy lambdify on numpy arrays, {BATCH_STATES} states",
            lam_b,
            states_per_s=rate,
        )
    )

    h = 1e-4
    ours_r = _best(lambda: cg.rollout(x, u, h, ROLLOUT_STEPS), reps) / ROLLOUT_STEPS
    n_py = 2000 if quick else 10000

    def python_loop():
        xs = x.copy()
        for _ in range(n_py):
            xs = baselines.rk4_step(xs, u, h, p)

    base_r = _best(python_loop, 3 if quick else 5) / n_py
    out.append(
        _entry("rk4_rollout_step", ours_r, "python loop of numpy RK4 steps (per step)", base_r)
    )
    return out


def bench_walking(quick: bool) -> List[Dict]:
    import math

    from generated import compass_gait as cg
    from ilc.sim.hybrid import simulate_step, walk
    from ilc.sim.poincare import fixed_point

    slope = math.radians(-3.0)
    x0 = fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params={"slope": slope}).state
    reference = baselines.solve_ivp_step(x0, slope, "DOP853", 1e-13, 1e-13)[0]
    ours_x = simulate_step(cg, x0, params={"slope": slope}).x_post
    ours_err = float(np.max(np.abs(ours_x - reference)))
    ours = _best(lambda: simulate_step(cg, x0, params={"slope": slope}), 5 if quick else 20)
    # The loosest RK45 tolerance whose post-impact error is no worse than ours.
    tol, err = None, None
    for tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        err = float(
            np.max(np.abs(baselines.solve_ivp_step(x0, slope, "RK45", tol, tol)[0] - reference))
        )
        if err <= ours_err:
            break
    base = _best(lambda: baselines.solve_ivp_step(x0, slope, "RK45", tol, tol), 2 if quick else 3)
    matched = "matched" if err <= ours_err else "closest reachable"
    out = [
        _entry(
            "passive_step",
            ours,
            f"solve_ivp RK45 + events, numpy RHS, rtol=atol={tol:g} ({matched} accuracy)",
            base,
            ours_error=ours_err,
            baseline_error=err,
        )
    ]
    n = 200 if quick else 1000
    t0 = time.perf_counter()
    result = walk(cg, x0, n, params={"slope": slope})
    ours_walk = time.perf_counter() - t0
    assert not result.fell
    out.append(
        _entry(
            f"walk_{n}",
            ours_walk,
            f"the passive_step baseline x {n} (extrapolated)",
            base * n,
            steps_per_s=n / ours_walk,
        )
    )
    return out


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
    ours = _best(lambda: learn(plant, D(kd), ref, trials), 3)
    base = _best(lambda: _per_sample_learning(plant, kd[0], ref, trials), 1)
    out = [
        _entry(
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

    ours_s = _best(ours_td, 1)
    base_s = _best(base_td, 1)
    out.append(
        _entry(
            f"analyse_T_D_M{m}",
            ours_s,
            "entry-wise build with matrix powers + numpy eig/norm "
            "(ours adds the SVD null vector and condition number)",
            base_s,
        )
    )
    return out


def bench_walk_learn(quick: bool) -> List[Dict]:
    import math

    from generated import compass_gait as cg
    from ilc.learn.laws import PDModified
    from ilc.walker.job import run as walk_learn
    from ilc.walker.learning_operator import design_gains
    from ilc.walker.reference import make_reference
    from ilc.walker.trials import dims, run_trial

    reference = make_reference(cg)
    kp, kd, _, _ = design_gains(cg, reference)
    ours_x = run_trial(cg, reference.x0, reference.u, reference, {"slope": 0.0}).x_post
    exact = baselines.solve_ivp_zoh_step(
        reference.x0, reference.u, reference.sample_time, 1e-13, 1e-13
    )[0]
    ours_err = float(np.max(np.abs(ours_x - exact)))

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
    per_step = _best(lambda: baseline_steps(n_base), 1) / n_base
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
        t0 = time.perf_counter()
        res = walk_learn(
            cg, "pd", n, continuation_steps=min(1000, n // 2), prepared=(reference, kp, kd)
        )
        ours = time.perf_counter() - t0
        out.append(
            _entry(
                f"walk_learn_{n}",
                ours,
                f"the same learning loop with solve_ivp RK45 steps (rtol 1e-12), "
                f"extrapolated from {n_base} steps",
                per_step * n,
                ours_error=ours_err,
                baseline_error=base_err,
                steps_per_s=n / ours,
                converged=res.converged,
            )
        )
    return out


BENCHMARKS: Dict[str, Callable[[bool], List[Dict]]] = {
    "regenerate": bench_regenerate,
    "dynamics": bench_dynamics,
    "walking": bench_walking,
    "ilc": bench_ilc,
    "walk_learn": bench_walk_learn,
}


# Entry names (or their stems, for entries named after their size) -> the group that makes them.
ENTRY_GROUPS = (
    ("regenerate", "regenerate"),
    ("compile", "regenerate"),
    ("dynamics", "dynamics"),
    ("rk4_rollout", "dynamics"),
    ("passive_step", "walking"),
    ("walk_learn", "walk_learn"),
    ("walk_", "walking"),
    ("learn_pendulum", "ilc"),
    ("analyse_T_D", "ilc"),
)


def group_of(name: str) -> str:
    if name in BENCHMARKS:
        return name
    for stem, group in ENTRY_GROUPS:
        if name.startswith(stem):
            return group
    raise InputError(f"unknown benchmark {name!r}; groups: {', '.join(BENCHMARKS)}")


def run(quick: bool = False, only: Optional[List[str]] = None, log=print) -> List[Dict]:
    """Run the benchmark groups (all, or those that make the ``only`` entries).

    Returns the entries.
    """
    wanted = {group_of(o) for o in only} if only else set(BENCHMARKS)
    results = []
    for group in BENCHMARKS:
        if group not in wanted:
            continue
        log(f"[bench] {group} ...")
        for entry in BENCHMARKS[group](quick):
            if not only or group in only or entry["name"] in only:
                results.append(entry)
    return results


def _fmt_time(s: Optional[float]) -> str:
    if s is None:
        return "-"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if s >= scale:
            return f"{s / scale:.3g} {unit}"
    return f"{s / 1e-9:.3g} ns"


def format_table(results: List[Dict]) -> str:
    lines = [f"{'benchmark':<26} {'ours':>10} {'baseline':>10} {'ratio':>8}  baseline", "-" * 100]
    for r in results:
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.1f}x"
        extra = f"  [{r['states_per_s']:.3g} states/s]" if "states_per_s" in r else ""
        extra += f"  [{r['steps_per_s']:.0f} steps/s]" if "steps_per_s" in r else ""
        if "ours_error" in r:
            extra += f"  [errors: ours {r['ours_error']:.1e}, baseline {r['baseline_error']:.1e}]"
        lines.append(
            f"{r['name']:<26} {_fmt_time(r['ours_s']):>10} "
            f"{_fmt_time(r['baseline_s']):>10} {ratio:>8}  "
            f"{r['baseline']}{extra}"
        )
    return "\n".join(lines)
