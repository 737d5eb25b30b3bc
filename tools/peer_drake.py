"""Peer benchmark: one passive compass-gait step in Drake and here, at matched accuracy.

Not part of CI, and not imported by the package: it needs Drake (``pip install drake``), which
the project does not depend on. It measures, in one run,

- Drake's ``pydrake.examples.CompassGait`` under ``Simulator`` with its ``runge_kutta3`` and
  ``runge_kutta5`` integrators, at accuracies 1e-4, 1e-6, 1e-8, 1e-10 and 1e-12 (each set twice,
  as Drake needs: ``Context.SetAccuracy``, which also sets how tightly the simulator isolates
  the foot-collision witness, and the integrator's ``set_target_accuracy``);
- our compiled step (:func:`ilc.sim.hybrid.simulate_step`), on a ladder of its own settings,

from the same post-impact state on the passive limit cycle of a -3 degree slope (Newton,
:func:`ilc.sim.poincare.fixed_point`), to the post-impact state after the next heel strike.
Each error is the max-norm distance of that post-impact state from a tight reference (``solve_ivp``
DOP853, ``rtol = atol = 1e-13``, on our generated dynamics, the heel strike located by its event
function, then our impact map), in our coordinates. Ours is matched to each Drake run by the
loosest of our settings whose error is no worse than Drake's; the ratio is Drake's time over
ours. Times are ``time.perf_counter``, the best of ``--repeats``.

Which of ours: ``SimulationOptions(rtol=...)`` (Dormand-Prince 5(4), or 8(5,3) below rtol
1e-8) when ``simulate_step`` honours ``rtol`` for a passive step, detected at run time (it
must not raise and must change the result); otherwise the fixed-step RK4,
``SimulationOptions(h=...)``. ``--ours rk4`` forces the RK4, ``--ours trial`` uses the
compiled error-controlled trial loop (:func:`ilc.sim.compiled_step.compiled_step`, zero
torque) directly.

Running it. Drake goes in a virtualenv of its own, so that the project's stays untouched::

    python3 -m venv /tmp/drake-venv && /tmp/drake-venv/bin/pip install drake numpy
    .venv/bin/python tools/peer_drake.py --drake-python /tmp/drake-venv/bin/python

Either interpreter can run the script: each side runs where it can be imported, the other in a
subprocess of this same file (``--worker drake|ours``, JSON on stdin and stdout). Our side
defaults to the project's ``.venv/bin/python``, Drake's to ``$PEER_DRAKE_PYTHON``; an
environment with both needs neither. ``--json`` prints every number instead of the table,
``--out FILE`` also writes the Markdown table (with the machine and versions) to ``FILE``.

Mapping (Drake's ``CompassGaitParams`` from ours): ``mass_leg = m``, ``mass_hip = m_h``,
``center_of_mass_leg = b`` (hip to leg mass), ``length_leg = a + b`` (so Drake's
``a = length_leg - b`` is ours), ``gravity = g``, ``slope = -slope`` (Drake walks downhill for a
positive slope, here for a negative one). Coordinates: Drake's state is
``[stance, swing, stancedot, swingdot]``, absolute leg angles from the vertical, positive with
the hip ahead of the foot; ours ``[q1, q2, dq1, dq2]``, ``q1`` the stance leg from the ground
normal, anticlockwise, ``q2`` the swing leg relative to it. With ``gamma`` Drake's slope:
``stance = gamma - q1`` and ``swing = gamma - q1 - q2`` (rates likewise, without ``gamma``).

Event handling differs. Drake isolates its witness ``max(2 gamma - stance - swing,
swing - stance)`` by bisection, to a time window set by the context's accuracy, and applies the
impact at the window's end; we locate the heel strike to 1e-13 s (Newton on the RK4 step, or
on the Dormand-Prince dense output). Both apply the same plastic impact (a floating-base
impulse, solved in a reduced form here); the script checks that the two models' dynamics and
impact maps agree. To stop Drake at its impact, one run per setting watches the witness in a
``Simulator`` monitor: it gives Drake's post-impact state, and so its error, but pays a Python
call per step (its time is in the JSON as ``drake_time_watched``). The timed runs have no
monitor: they advance to one Drake step (the largest the watched run took) past that impact
and apply any pending impact (``AdvancePendingEvents``), so the step that crosses the impact
and its witness isolation are the watched run's, plus at most one step of the next stride.
Stopping at the impact time itself would shorten that step and skip most of the isolation.

The walk columns take the per-call overheads out: the time per step of a ``--walk-steps``
walk (default 100) from the same state at the same settings, ours ``walk(..., keep=1)``, Drake
one ``AdvanceTo`` over ``n - 1/2`` strides (the limit cycle is stable, so every stride is the
first one again).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

ROOT = Path(__file__).resolve().parents[1]
ACCURACIES = (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)
SCHEMES = (("RK3", "runge_kutta3"), ("RK5", "runge_kutta5"))
SLOPE_DEG = -3.0
GUESS = (0.2, -0.4, -0.8, 2.1)
REFERENCE_TOL = 1e-13
# Our settings, loosest first.
RK4_STEPS = (5e-2, 2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4)
RTOLS = tuple(float(f"{c}e-{k}") for k in range(3, 15) for c in (3, 1))[1:]  # 1e-3 .. 1e-14


# --- coordinates -------------------------------------------------------------------------------


def to_drake(x, gamma):
    """Our ``[q1, q2, dq1, dq2]`` to Drake's ``[stance, swing, stancedot, swingdot]``."""
    q1, q2, dq1, dq2 = (float(v) for v in x)
    return [gamma - q1, gamma - q1 - q2, -dq1, -dq1 - dq2]


def from_drake(z, gamma):
    """Drake's ``[stance, swing, stancedot, swingdot]`` to our ``[q1, q2, dq1, dq2]``; with
    ``gamma = 0`` it maps a time derivative (the map is affine)."""
    stance, swing, vst, vsw = (float(v) for v in z)
    return [gamma - stance, stance - swing, -vst, vst - vsw]


def drake_parameters(p):
    """Drake's ``CompassGaitParams`` values from ours."""
    return {
        "mass_leg": p["m"],
        "mass_hip": p["m_h"],
        "length_leg": p["a"] + p["b"],
        "center_of_mass_leg": p["b"],
        "gravity": p["g"],
        "slope": -p["slope"],
    }


def max_abs_diff(x, y):
    """The largest ``|x_i - y_i|``."""
    return max(abs(float(a) - float(b)) for a, b in zip(x, y, strict=False))


def best_of(fn, repeats):
    """``(best seconds, last result)`` of ``repeats`` calls of ``fn``, after one warm-up call."""
    out = fn()
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def cpu_model():
    """The CPU's model name (from ``/proc/cpuinfo`` where there is one)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine():
    """The machine the side ran on: platform, CPU and CPU count."""
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count(),
    }


def version(dist):
    """The installed version of the distribution ``dist`` (``None`` if not installed)."""
    from importlib import metadata

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


# --- Drake's side ------------------------------------------------------------------------------


class DrakeStep:
    """Drake's compass gait under a ``Simulator``, reset to ``job["x0"]`` (ours) for each run.

    Parameters
    ----------
    job : dict
        ``params`` (ours), ``x0`` (ours) and ``max_step`` (Drake's largest step, s).
    """

    def __init__(self, job):
        import numpy as np
        from pydrake.examples import CompassGait
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.framework import EventStatus

        self._event_status = EventStatus  # (imported once: the monitor runs every step)
        self.dp = drake_parameters(job["params"])
        self.gamma = gamma = self.dp["slope"]
        if not gamma > 0:
            raise SystemExit("Drake's CompassGait walks downhill only: give a negative slope here")
        self.plant = CompassGait()
        self.sim = Simulator(self.plant)
        self.ctx = self.sim.get_mutable_context()
        par = self.ctx.get_mutable_numeric_parameter(0)
        for name, value in self.dp.items():
            getattr(par, "set_" + name)(value)
        self.z0 = np.array(to_drake(job["x0"], gamma))
        self.max_step = job["max_step"]

    def collided(self, c) -> bool:
        """Drake's own witness (CompassGait::FootCollision): at or below zero once it triggered."""
        z = c.get_continuous_state_vector().CopyToVector()
        return max(2.0 * self.gamma - z[0] - z[1], z[1] - z[0]) <= 0.0

    def monitor(self, c):
        """The simulator monitor that ends a watched run at the foot collision."""
        if self.collided(c):
            return self._event_status.ReachedTermination(self.plant, "foot collision")
        return self._event_status.DidNothing()

    def reset(self, scheme, accuracy, watch):
        """Back to the start state with integrator ``scheme`` at ``accuracy``; return it."""
        from pydrake.systems.analysis import ResetIntegratorFromFlags

        sim, ctx = self.sim, self.ctx
        ctx.SetAccuracy(accuracy)
        integrator = ResetIntegratorFromFlags(sim, scheme, self.max_step)
        integrator.set_target_accuracy(accuracy)
        ctx.SetTime(0.0)
        ctx.SetContinuousState(self.z0)
        ctx.get_mutable_discrete_state_vector().SetAtIndex(0, 0.0)  # stance toe
        ctx.SetAbstractState(0, True)  # left leg in stance
        if watch:
            sim.set_monitor(self.monitor)
        else:
            sim.clear_monitor()
        return integrator

    def advance(self, t_stop):
        """Simulate to ``t_stop`` and apply the impact if it is pending there."""
        self.sim.Initialize()
        self.sim.AdvanceTo(t_stop)
        self.sim.AdvancePendingEvents()  # the impact, if it is pending at t_stop

    def state(self):
        """The current state, in our coordinates."""
        return from_drake(self.ctx.get_continuous_state_vector().CopyToVector(), self.gamma)

    def watched_impact(self, label, scheme, accuracy, t_max) -> dict:
        """Stop at Drake's own impact time and read the states either side of it."""
        sim, ctx = self.sim, self.ctx
        integrator = self.reset(scheme, accuracy, True)
        sim.Initialize()
        status = sim.AdvanceTo(t_max)
        if not self.collided(ctx) or sim.get_num_unrestricted_updates() != 0:
            raise RuntimeError(f"Drake {label} {accuracy:g}: no foot collision ({status})")
        t_impact = ctx.get_time()
        x_pre = self.state()
        sim.AdvancePendingEvents()
        if sim.get_num_unrestricted_updates() != 1:
            raise RuntimeError(f"Drake {label} {accuracy:g}: the impact was not applied")
        return {
            "t_impact": t_impact,
            "t_stop": t_impact + integrator.get_largest_step_size_taken(),
            "x_pre": x_pre,
            "x_post": self.state(),
            "steps": integrator.get_num_steps_taken(),
            "derivative_evaluations": integrator.get_num_derivative_evaluations(),
            "target_accuracy": integrator.get_target_accuracy(),
        }

    def timed_step(self, scheme, accuracy, t_stop, repeats):
        """``(best time, (impacts, steps))``: the same step, no Python in the loop, to one
        step past the impact: the step that crosses it (and its witness isolation) is the
        watched run's; stopping at the impact time instead would shorten that step and the
        isolation with it."""

        def timed():
            self.reset(scheme, accuracy, False)
            self.advance(t_stop)
            return (
                self.sim.get_num_unrestricted_updates(),
                self.sim.get_integrator().get_num_steps_taken(),
            )

        return best_of(timed, repeats)

    def watched_time(self, scheme, accuracy, t_max, repeats) -> float:
        """The best time of the watched run (a Python monitor call per step)."""

        def watched():
            self.reset(scheme, accuracy, True)
            self.advance(t_max)

        return best_of(watched, repeats)[0]

    def timed_walk(self, scheme, accuracy, t_walk, repeats):
        """``(best time, impacts)`` of one ``AdvanceTo(t_walk)`` from the start."""

        def walked():
            self.reset(scheme, accuracy, False)
            self.sim.Initialize()
            self.sim.AdvanceTo(t_walk)
            return self.sim.get_num_unrestricted_updates()

        return best_of(walked, repeats)

    def run(self, label, scheme, accuracy, job) -> dict:
        """One Drake run: integrator ``scheme`` at ``accuracy``, watched, timed and walked."""
        repeats = job["repeats"]
        watched = self.watched_impact(label, scheme, accuracy, job["t_max"])
        t_impact, t_stop = watched["t_impact"], watched["t_stop"]
        best, (n_impacts, timed_steps) = self.timed_step(scheme, accuracy, t_stop, repeats)
        if n_impacts != 1:
            raise RuntimeError(f"Drake {label} {accuracy:g}: unwatched run missed the impact")
        best_watched = self.watched_time(scheme, accuracy, job["t_max"], max(1, repeats // 2))
        # A walk: n steps in one AdvanceTo (the limit cycle is stable), per step.
        t_walk = (job["walk_steps"] - 0.5) * t_impact
        walk_time, n_walk = self.timed_walk(scheme, accuracy, t_walk, job["walk_repeats"])
        if n_walk != job["walk_steps"] - 1:
            raise RuntimeError(f"Drake {label} {accuracy:g}: {n_walk} impacts in the walk")
        return {
            "integrator": label,
            "scheme": scheme,
            "accuracy": accuracy,
            "time": best,
            "time_watched": best_watched,
            "time_per_step_walk": walk_time * t_impact / t_walk,
            "t_impact": t_impact,
            "t_stop": t_stop,
            "timed_steps": timed_steps,
            "x_pre": watched["x_pre"],
            "x_post": watched["x_post"],
            "steps": watched["steps"],
            "derivative_evaluations": watched["derivative_evaluations"],
            "target_accuracy": watched["target_accuracy"],
        }

    def rates(self, states) -> list:
        """Drake's time derivatives at our ``states``, in our coordinates."""
        import numpy as np

        out = []
        for x in states:
            self.ctx.SetContinuousState(np.array(to_drake(x, self.gamma)))
            zdot = self.plant.EvalTimeDerivatives(self.ctx).CopyToVector()
            out.append(from_drake(zdot, 0.0))
        return out


def drake_side(job):
    """Time Drake's compass gait for one step from ``job["x0"]`` (ours), every scheme and
    accuracy; the states come back in our coordinates."""
    import numpy as np

    drake = DrakeStep(job)
    runs = [
        drake.run(label, scheme, accuracy, job)
        for label, scheme in SCHEMES
        for accuracy in job["accuracies"]
    ]
    # The two models' equations, compared at our states.
    rates = drake.rates(job["check_states"])
    return {
        "runs": runs,
        "rates": rates,
        "versions": {
            "drake": version("drake"),
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
        "machine": machine(),
        "drake_parameters": drake.dp,
        "max_step": drake.max_step,
    }


# --- our side ----------------------------------------------------------------------------------


def _ours_modules():
    """What our side needs, imported (the repository put on ``sys.path`` first)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    import generated
    from ilc.sim.hybrid import simulate_step
    from ilc.sim.poincare import fixed_point
    from ilc.sim.steps import SimulationOptions

    return generated, simulate_step, fixed_point, SimulationOptions


def reference_step(model: WalkerModel, x0, params, t_guess):
    """The tight reference: DOP853 at ``REFERENCE_TOL`` to the heel strike, then our impact."""
    import numpy as np
    from scipy.integrate import solve_ivp

    u0 = np.zeros(model.n_u)

    def rhs(t, x):
        return model.dynamics(x, u0, **params)

    tol = {"method": "DOP853", "rtol": REFERENCE_TOL, "atol": REFERENCE_TOL}
    # Leave the start (on the guard) and the mid-stance scuffing (the guard crosses zero when
    # the swing foot passes the stance foot) behind without an event, then find the strike.
    t_a = 0.8 * t_guess
    first = solve_ivp(rhs, (0.0, t_a), x0, dense_output=True, **tol)
    x_a = first.y[:, -1]
    foot = model.swing_foot(x_a[: model.n_q], **params)
    if not (model.guard(x_a, **params) > 0 and foot[0] > 0):
        raise RuntimeError("reference: the swing foot is not ahead and above the ground yet")

    def strike(t, x):
        return float(model.guard(x, **params))

    strike.terminal, strike.direction = True, -1
    second = solve_ivp(rhs, (t_a, 2.0 * t_guess), x_a, events=strike, dense_output=True, **tol)
    if not second.t_events[0].size:
        raise RuntimeError("reference: no heel strike")
    t_imp = float(second.t_events[0][0])
    x_pre = second.y_events[0][0]
    x_post = model.impact(x_pre, **params)
    times = np.linspace(0.0, t_imp, 7)
    states = [first.sol(t) if t <= t_a else second.sol(t) for t in times[:-1]] + [x_pre]
    return t_imp, x_pre, x_post, states


def our_integrators(model: WalkerModel, SimulationOptions, simulate_step, x0, params):
    """Which error-controlled path ``simulate_step`` offers: ``"rtol"`` when it accepts and
    honours ``SimulationOptions(rtol=...)`` for a passive step, else ``None`` (and why)."""
    import numpy as np

    try:
        rk4 = simulate_step(model, x0, params=params, options=SimulationOptions())
        dp5 = simulate_step(model, x0, params=params, options=SimulationOptions(rtol=1e-6))
    except Exception as exc:  # any refusal: not available
        return None, f"simulate_step refused rtol: {type(exc).__name__}: {exc}"
    if np.array_equal(rk4.x_post, dp5.x_post) and rk4.t_impact == dp5.t_impact:
        return None, "simulate_step ignores rtol for a passive step (same result as the RK4)"
    return "rtol", "simulate_step honours rtol (Dormand-Prince 5(4), or 8(5,3) below rtol 1e-8)"


def our_runner(choice, model: WalkerModel, x0, params, SimulationOptions, simulate_step):
    """How our side runs the step for the setting ``choice`` (``"trial"``, ``"rtol"`` or
    ``"rk4"``).

    Returns
    -------
    run : callable
        ``run(value) -> Step``: one step from ``x0`` at the setting ``value``.
    walk_options : callable or None
        ``walk_options(value) -> SimulationOptions`` for the walk (``None``: no walk).
    ladder : tuple of float
        The settings, loosest first.
    method : str
        What ``run`` is, for the table.
    """
    import numpy as np

    if choice == "trial":
        from ilc.sim.compiled_step import compiled_step

        max_time = SimulationOptions().limits(model, params)[0]
        u_ff, x_ref = np.zeros((1, model.n_u)), np.zeros((2, model.n_x))

        def run(value):
            opts = SimulationOptions(rtol=value)
            return compiled_step(model, x0, u_ff, max_time, x_ref, None, 0.0, params, opts)[0]

        # the trial loop has no walk
        return run, None, RTOLS, "the compiled trial loop (Dormand-Prince), zero torque"
    if choice == "rtol":

        def run(value):
            return simulate_step(model, x0, params=params, options=SimulationOptions(rtol=value))

        def walk_options(value):
            return SimulationOptions(rtol=value)

        return (
            run,
            walk_options,
            RTOLS,
            "`simulate_step`, `SimulationOptions(rtol=...)` (Dormand-Prince 5(4), "
            "or 8(5,3) below rtol 1e-8)",
        )

    def run(value):
        return simulate_step(model, x0, params=params, options=SimulationOptions(h=value))

    def walk_options(value):
        return SimulationOptions(h=value)

    return (
        run,
        walk_options,
        RK4_STEPS,
        "`simulate_step`, `SimulationOptions(h=...)` (fixed-step RK4)",
    )


def ladder_entry(value, key, run, walk_options, job, model: WalkerModel, x0, params, reference):
    """One of our settings: its time and errors (``reference``: ``(t_ref, x_post_ref)``), and
    the time per step of a walk at it; ``{"setting", "failed"}`` if it fails."""
    from ilc.sim.hybrid import walk

    t_ref, x_post_ref = reference
    try:
        best, step = best_of(lambda: run(value), job["repeats"])
    except Exception as exc:  # reported, not used
        return {"setting": f"{key}={value:g}", "failed": f"{exc}"}
    entry = {
        "setting": f"{key}={value:g}",
        key: value,
        "time": best,
        "error": max_abs_diff(step.x_post, x_post_ref),
        "t_impact_error": abs(step.t_impact - t_ref),
    }
    if walk_options is not None:
        opts, n = walk_options(value), job["walk_steps"]
        first = walk(model, x0, 1, params=params, options=opts).steps[0]
        walk_time, result = best_of(
            lambda: walk(model, x0, n, params=params, options=opts, keep=1),
            job["walk_repeats"],
        )
        if result.steps_completed == n:
            entry["time_per_step_walk"] = walk_time / n
            # The walk's first step is this same step (its error is the one above).
            entry["walk_first_step_difference"] = max_abs_diff(first.x_post, step.x_post)
    return entry


def ours_side(job):
    """Our fixed point, reference, and a ladder of our settings with times and errors."""
    import numpy as np
    import scipy

    generated, simulate_step, fixed_point, SimulationOptions = _ours_modules()
    model = generated.get("compass_gait")
    params = {"slope": job["slope"]}
    full = model.params(**params)
    fp = fixed_point(model, list(job["guess"]), params=params)
    x0 = np.asarray(fp.state, dtype=float)
    t_ref, x_pre_ref, x_post_ref, check_states = reference_step(model, x0, full, fp.period)
    fine = simulate_step(model, x0, params=params, options=SimulationOptions(h=1e-5))
    available, why = our_integrators(model, SimulationOptions, simulate_step, x0, params)
    choice = job["ours"]
    if choice == "auto":
        choice = available or "rk4"
    elif choice == "rtol" and available != "rtol":
        raise SystemExit(f"--ours rtol: {why}")
    run, walk_options, ladder, method = our_runner(
        choice, model, x0, params, SimulationOptions, simulate_step
    )
    key = "h" if ladder is RK4_STEPS else "rtol"
    reference = (t_ref, x_post_ref)
    settings = [
        ladder_entry(value, key, run, walk_options, job, model, x0, params, reference)
        for value in ladder
    ]
    return {
        "x0": x0.tolist(),
        "fixed_point_residual": float(fp.residual),
        "params": full,
        "t_ref": t_ref,
        "x_pre_ref": np.asarray(x_pre_ref).tolist(),
        "x_post_ref": np.asarray(x_post_ref).tolist(),
        "rk4_1e-5_vs_reference": max_abs_diff(fine.x_post, x_post_ref),
        "check_states": [np.asarray(s).tolist() for s in check_states],
        "rates": [model.dynamics(s, np.zeros(model.n_u), **full).tolist() for s in check_states],
        "method": method,
        "rtol_detection": why,
        "settings": settings,
        "backend": getattr(model, "backend", None),
        "versions": {
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "casadi": version("casadi"),
            "python": platform.python_version(),
        },
        "machine": machine(),
    }


def ours_impacts(job):
    """Our impact map at Drake's pre-impact states (to compare with Drake's post-impact)."""
    import numpy as np

    generated = _ours_modules()[0]
    model = generated.get("compass_gait")
    full = model.params(slope=job["slope"])
    return {"x_post": [model.impact(np.asarray(x), **full).tolist() for x in job["x_pre"]]}


WORKERS = {"drake": drake_side, "ours": ours_side, "ours-impacts": ours_impacts}


# --- orchestration -----------------------------------------------------------------------------


def importable(side):
    """Whether ``side`` (``"drake"`` or ours) can run in this process."""
    try:
        if side == "drake":
            import pydrake.examples  # noqa: F401
        else:
            _ours_modules()
    except Exception:  # missing here (or broken: the subprocess will say how)
        return False
    return True


def call(worker, job, python):
    """Run ``worker`` in this process when ``python`` is ``None``, else in a subprocess."""
    if python is None:
        return WORKERS[worker](job)
    proc = subprocess.run(
        [python, str(Path(__file__).resolve()), "--worker", worker],
        input=json.dumps(job),
        capture_output=True,
        text=True,
        cwd=str(ROOT),
    )
    if proc.returncode != 0:
        raise SystemExit(f"{worker} side ({python}) failed:\n{proc.stderr.strip()}")
    return json.loads(proc.stdout)


def interpreter(side, given):
    """``None`` (this process) or the interpreter to run ``side`` with: the one given; for
    ours the project's ``.venv`` (its pinned environment) when there is one; for Drake this
    process when it has pydrake, else ``$PEER_DRAKE_PYTHON``."""
    if not given and side == "ours":
        venv = ROOT / ".venv" / "bin" / "python"
        given = str(venv) if venv.exists() else None
    if not given and side == "drake":
        given = None if importable("drake") else os.environ.get("PEER_DRAKE_PYTHON")
        if not given and not importable("drake"):
            raise SystemExit(
                "pydrake is not importable here: pass --drake-python (or set PEER_DRAKE_PYTHON) "
                "to an interpreter with `pip install drake numpy`"
            )
    if given:
        # Not resolved: a virtualenv's python is a symlink to the base interpreter.
        return None if os.path.abspath(given) == os.path.abspath(sys.executable) else given
    if side == "ours" and not importable("ours"):
        raise SystemExit("the project is not importable here: pass --ours-python")
    return None


def match(drake_error, settings):
    """The loosest of our settings whose error is no worse than Drake's (``None``: none)."""
    for s in settings:
        if "error" in s and s["error"] <= drake_error:
            return s
    return None


def comparison_row(r, our_post, ours) -> dict:
    """One table row: the Drake run ``r`` against the loosest of our settings at least as
    accurate (``our_post``: our impact map at Drake's pre-impact state)."""
    err = max_abs_diff(r["x_post"], ours["x_post_ref"])
    mine = match(err, ours["settings"]) or {}
    walk_ours = mine.get("time_per_step_walk")
    return {
        "accuracy": r["accuracy"],
        "integrator": r["integrator"],
        "drake_time": r["time"],
        "drake_time_watched": r["time_watched"],
        "drake_error": err,
        "drake_t_impact_error": abs(r["t_impact"] - ours["t_ref"]),
        "impact_map_difference": max_abs_diff(our_post, r["x_post"]),
        "drake_steps": r["steps"],
        "drake_steps_timed": r["timed_steps"],
        "drake_derivative_evaluations": r["derivative_evaluations"],
        "our_setting": mine.get("setting"),
        "our_time": mine.get("time"),
        "our_error": mine.get("error"),
        "ratio": r["time"] / mine["time"] if mine else None,
        "drake_time_per_step_walk": r["time_per_step_walk"],
        "our_time_per_step_walk": walk_ours,
        "ratio_walk": r["time_per_step_walk"] / walk_ours if walk_ours else None,
    }


def run(args):
    """Both sides, run where they can be imported, and their comparison (JSON-ready)."""
    ours_py = interpreter("ours", args.ours_python)
    drake_py = interpreter("drake", args.drake_python)
    slope = math.radians(args.slope_deg)
    ours = call(
        "ours",
        {
            "slope": slope,
            "guess": GUESS,
            "repeats": args.repeats,
            "ours": args.ours,
            "walk_steps": args.walk_steps,
            "walk_repeats": args.walk_repeats,
        },
        ours_py,
    )
    drake = call(
        "drake",
        {
            "params": ours["params"],
            "x0": ours["x0"],
            "accuracies": list(args.accuracies),
            "repeats": args.repeats,
            "max_step": args.max_step,
            "t_max": 3.0 * ours["t_ref"],
            "walk_steps": args.walk_steps,
            "walk_repeats": args.walk_repeats,
            "check_states": ours["check_states"],
        },
        drake_py,
    )
    impacts = call(
        "ours-impacts", {"slope": slope, "x_pre": [r["x_pre"] for r in drake["runs"]]}, ours_py
    )
    ref = ours["x_post_ref"]
    rows = [
        comparison_row(r, our_post, ours)
        for r, our_post in zip(drake["runs"], impacts["x_post"], strict=False)
    ]
    rows.sort(key=lambda row: (-row["accuracy"], row["integrator"]))
    rate_diff = max(max_abs_diff(a, b) for a, b in zip(ours["rates"], drake["rates"], strict=False))
    return {
        "slope_deg": args.slope_deg,
        "x0": ours["x0"],
        "step_time": ours["t_ref"],
        "reference": {
            "method": f"solve_ivp DOP853, rtol = atol = {REFERENCE_TOL:g}",
            "x_post": ref,
            "rk4_h_1e-5_difference": ours["rk4_1e-5_vs_reference"],
        },
        "physics": {
            "dynamics_max_difference": rate_diff,
            "impact_map_max_difference": max(r["impact_map_difference"] for r in rows),
        },
        "ours": {
            "method": ours["method"],
            "rtol_detection": ours["rtol_detection"],
            "backend": ours["backend"],
            "settings": ours["settings"],
            "versions": ours["versions"],
        },
        "drake": {
            "versions": drake["versions"],
            "parameters": drake["drake_parameters"],
            "max_step": drake["max_step"],
        },
        "walk_steps": args.walk_steps,
        "machine": ours["machine"],
        "rows": rows,
    }


def fmt_time(t):
    """A time in ms or us (``"-"`` for none)."""
    return "-" if t is None else (f"{t * 1e3:.2f} ms" if t >= 1e-3 else f"{t * 1e6:.0f} us")


def fmt_err(e):
    """An error in one significant digit (``"-"`` for none)."""
    return "-" if e is None else f"{e:.1e}"


def fmt_ratio(r):
    """A ratio as ``"12.3x"`` (``"-"`` for none)."""
    return "-" if r is None else f"{r:.1f}x"


def markdown(res):
    """The comparison ``res`` (:func:`run`) as a Markdown table with its notes."""
    m, o, d = res["machine"], res["ours"], res["drake"]
    n = res["walk_steps"]
    lines = [
        f"One passive compass-gait step on a {res['slope_deg']:g} degree slope, from its limit "
        f"cycle ({res['step_time']:.4f} s to the heel strike) to the post-impact state; error: "
        f"the max-norm distance of that state from a DOP853 reference at rtol = atol = 1e-13. "
        f"Drake: `CompassGait` under `Simulator`, accuracy set on the context and the "
        f"integrator. Ours: {o['method']}, the loosest setting at least as accurate as Drake's "
        f"run. Ratio: Drake time / ours. Walk: the time per step of a {n}-step walk from the "
        f"same state (ours `walk(..., keep=1)`, Drake one `AdvanceTo`).",
        "",
        "| accuracy | Drake | Drake time | Drake error | our setting | our time | our error "
        "| ratio | Drake walk | our walk | ratio (walk) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["rows"]:
        lines.append(
            f"| {r['accuracy']:.0e} | {r['integrator']} | {fmt_time(r['drake_time'])} | "
            f"{fmt_err(r['drake_error'])} | {r['our_setting'] or 'none'} | "
            f"{fmt_time(r['our_time'])} | {fmt_err(r['our_error'])} | {fmt_ratio(r['ratio'])} | "
            f"{fmt_time(r['drake_time_per_step_walk'])} | "
            f"{fmt_time(r['our_time_per_step_walk'])} | {fmt_ratio(r['ratio_walk'])} |"
        )
    ov, dv = o["versions"], d["versions"]
    lines += [
        "",
        f"Machine: {m['cpu']}, {m['cpu_count']} CPUs, {m['platform']}. "
        f"Drake {dv['drake']} (pip wheel, max step {d['max_step']:g} s, Python {dv['python']}); "
        f"ours: {o['backend']} back end, Python {ov['python']}, NumPy {ov['numpy']}, "
        f"CasADi {ov['casadi']}. Best of the repeats, `time.perf_counter`.",
        f"Same physics: the dynamics agree to {res['physics']['dynamics_max_difference']:.0e}, "
        f"the impact maps to {res['physics']['impact_map_max_difference']:.0e}; "
        f"our RK4 at h = 1e-5 agrees with the reference to "
        f"{res['reference']['rk4_h_1e-5_difference']:.0e}.",
    ]
    for key, what in (("ratio", "one step"), ("ratio_walk", "walk")):
        rk5 = [r[key] for r in res["rows"] if r["integrator"] == "RK5"]
        if rk5 and None not in rk5:
            lines.append(f"Smallest ratio against Drake RK5 ({what}): {min(rk5):.1f}x.")
    return "\n".join(lines) + "\n"


def parse(argv=None):
    """The command line's arguments."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worker", choices=sorted(WORKERS), help=argparse.SUPPRESS)
    ap.add_argument("--drake-python", help="interpreter with pydrake (default: this one)")
    ap.add_argument("--ours-python", help="interpreter with this project (default: its .venv)")
    ap.add_argument("--ours", choices=("auto", "rk4", "rtol", "trial"), default="auto")
    ap.add_argument("--repeats", type=int, default=15, help="timed repeats, best kept")
    ap.add_argument("--walk-steps", type=int, default=100, help="steps of the walk timings")
    ap.add_argument("--walk-repeats", type=int, default=3, help="timed walks, best kept")
    ap.add_argument("--max-step", type=float, default=0.1, help="Drake's largest step (s)")
    ap.add_argument("--slope-deg", type=float, default=SLOPE_DEG)
    ap.add_argument("--accuracies", type=float, nargs="+", default=list(ACCURACIES))
    ap.add_argument("--json", action="store_true", help="print every number as JSON")
    ap.add_argument("--out", help="also write the Markdown table here")
    return ap.parse_args(argv)


def main(argv=None):
    """Run the comparison (or, with ``--worker``, one side on a JSON job from stdin)."""
    args = parse(argv)
    if args.worker:
        json.dump(WORKERS[args.worker](json.load(sys.stdin)), sys.stdout)
        return 0
    res = run(args)
    table = markdown(res)
    if args.out:
        Path(args.out).write_text(table)
    print(json.dumps(res, indent=2) if args.json else table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
