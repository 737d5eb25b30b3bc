"""``optimise_gait``: a periodic gait of any walker by collocation and IPOPT, replayed.

The guess, in order of preference: a warm start (an earlier :class:`GaitResult` with the same
intervals: continuation in slope or speed), the passive gait at these parameters (Newton from
the model's default state, then one recorded step), or configurations interpolated from a
standing start with the target step length (:mod:`ilc.gait.guess`).
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, TextIO

import numpy as np

from ilc.core.resources import check_budget
from ilc.errors import InputError, WalkerFell
from ilc.gait.collocation import GaitNLP, memory_estimate
from ilc.gait.guess import from_step, interpolated_guess, passive_guess, standing_start
from ilc.gait.interrupts import watch_interrupts
from ilc.gait.progress import infeasibility, iteration_reporter
from ilc.gait.result import GaitResult
from ilc.gait.targets import GaitOptions, GaitTargets
from ilc.sim.hybrid import SimulationOptions, simulate_step

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

CONVERGED_VIOLATION = 1e-8
INFEASIBLE = ("Infeasible_Problem_Detected", "Restoration_Failed", "Not_Enough_Degrees_Of_Freedom")


DEFAULT_TARGETS = GaitTargets(period=0.7, step_length=0.5)
DEFAULT_OPTIONS = GaitOptions()


class GaitInfeasible(InputError):
    """IPOPT found the targets infeasible (its status is in the message)."""


def _default_state(model: WalkerModel) -> np.ndarray | None:
    """The model's declared initial state, shape ``(n_x,)``, or ``None``."""
    if model.default_state:
        return np.array(model.default_state)
    return None


def default_guess(model: WalkerModel, params, targets: GaitTargets, intervals: int) -> list[dict]:
    """The passive gait where Newton finds one, else an interpolation (module docstring)."""
    from ilc.sim.poincare import NoGaitError, fixed_point

    state = _default_state(model)
    if state is not None:
        try:
            fp = fixed_point(model, state, params=params)
            return passive_guess(model, params, intervals, fp.state)
        except (NoGaitError, WalkerFell, InputError):
            pass
        try:  # no passive gait here (flat ground): one passive step from the default state
            return passive_guess(model, params, intervals, state)
        except (WalkerFell, InputError):
            pass
    period = targets.period or 0.6
    length = targets.step_length or (targets.speed * period)
    q0 = standing_start(model, params, length)
    return interpolated_guess(model, q0, period, intervals)


def warm_start(model: WalkerModel, result: GaitResult, intervals: int) -> list[dict]:
    """The per-phase guess of an earlier result (same model, same intervals per phase)."""
    if result.model != model.name or result.x0.shape != (model.n_x,):
        raise InputError(f"a warm start of model {result.model!r} cannot start {model.name!r}")
    if result.intervals != intervals:
        raise InputError(
            f"a warm start needs the same intervals per phase ({result.intervals} != {intervals})"
        )
    n_phase = len(result.x) // (intervals + 1)
    out = []
    for j in range(n_phase):
        x = result.x[j * (intervals + 1) : (j + 1) * (intervals + 1)].T
        u = result.u[j * intervals : (j + 1) * intervals].T
        b = result.breakpoints[j * intervals : (j + 1) * intervals + 1]
        out.append({"X": x, "Xm": (x[:, :-1] + x[:, 1:]) / 2, "U": u, "T": b[-1] - b[0]})
    return out


def check_guess(model: WalkerModel, nlp, guess, intervals: int) -> None:
    """A per-phase guess of the right count and shapes, or an InputError."""
    n = intervals
    shapes = {"X": (model.n_x, n + 1), "Xm": (model.n_x, n), "U": (model.n_u, n)}
    if not isinstance(guess, (list, tuple)) or len(guess) != len(nlp.phases):
        raise InputError(f"the guess needs one entry per phase ({len(nlp.phases)})")
    for j, part in enumerate(guess):
        for key, shape in shapes.items():
            value = np.asarray(part.get(key) if isinstance(part, dict) else None, dtype=float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise InputError(f"guess of phase {j}: {key} must be finite, of shape {shape}")
        if not (math.isfinite(float(part["T"])) and float(part["T"]) > 0):
            raise InputError(f"guess of phase {j}: T must be a positive duration")


def optimise_gait(
    model: WalkerModel,
    params: dict[str, float] | None = None,
    targets: GaitTargets = DEFAULT_TARGETS,
    options: GaitOptions = DEFAULT_OPTIONS,
    guess=None,
    max_memory: int | None = None,
    progress: TextIO | None = None,
) -> GaitResult:
    """The periodic gait of ``model`` that minimises ``options.cost`` for ``targets``.

    Parameters
    ----------
    model : generated walker
    params : dict, optional
        Model parameters (default: the model's).
    targets : GaitTargets
    options : GaitOptions
    guess : GaitResult, list of dict or Step, optional
        A warm start, a per-phase guess (:mod:`ilc.gait.guess`), or a recorded step.
    max_memory : int, optional
        Refuse (before building it) an NLP estimated above this many bytes (default: half
        the available memory).
    progress : file, optional
        Where IPOPT's progress of a long solve goes (:mod:`ilc.gait.progress`; default:
        nowhere).

    Returns
    -------
    GaitResult

    Raises
    ------
    KeyboardInterrupt
        If SIGINT or SIGTERM came during the solve (:mod:`ilc.gait.interrupts`): an
        interrupted solve is never returned as a failed one.
    GaitInfeasible
        If IPOPT reports the targets infeasible.
    InputError
        On bad input.
    MemoryBudgetError
        If the NLP would need more than ``max_memory``.
    """
    if not model.is_walker:
        raise InputError(f"model {model.name!r} is not a walker")
    params = dict(params or {})
    model.param_vector(**params)
    check_budget(
        memory_estimate(model, options),
        f"a gait NLP of {options.intervals} intervals per phase",
        max_memory,
        hint="use fewer --intervals",
        limit_name="--max-memory",
    )
    nlp = GaitNLP(model, params, targets, options)
    if guess is None:
        guess = default_guess(model, params, targets, options.intervals)
    elif isinstance(guess, GaitResult):
        guess = warm_start(model, guess, options.intervals)
    elif hasattr(guess, "events"):
        guess = from_step(model, guess, options.intervals)
    check_guess(model, nlp, guess, options.intervals)
    nlp.set_guess(guess)
    t0 = time.perf_counter()
    value, stats, status = solve(nlp, progress)
    solve_time = time.perf_counter() - t0
    if status in INFEASIBLE:
        raise GaitInfeasible(
            f"{model.name}: no gait meets the targets {targets.to_json()} (IPOPT: {status})"
        )
    violation = infeasibility(*(value(e) for e in (nlp.opti.g, nlp.opti.lbg, nlp.opti.ubg)))
    return _result(
        model, nlp, value, params, targets, options, status, violation, stats, solve_time
    )


def solve(nlp: GaitNLP, progress: TextIO | None = None):
    """Run IPOPT on ``nlp``: ``(value, stats, status)``, the last iterate's ``value(expr)``.

    Raises
    ------
    KeyboardInterrupt
        If SIGINT or SIGTERM came during the solve, whatever IPOPT returned.
    """
    if progress is not None:
        nlp.opti.callback(iteration_reporter(nlp.opti, progress))
    with watch_interrupts() as watch:
        try:
            value = nlp.opti.solve().value
        except RuntimeError:
            value = nlp.opti.debug.value
        stats = nlp.opti.stats()
        status = str(stats.get("return_status", "unknown"))
        watch.check(status)
    return value, stats, status


def _result(
    model: WalkerModel, nlp, value, params, targets, options, status, violation, stats, solve_time
):
    n = options.intervals
    t_parts, x_parts, u_parts, b_parts, names, events = [], [], [], [0.0], [], {}
    work = 0.0
    start = 0.0
    for ph in nlp.phases:
        T = float(value(ph.T))
        x = np.asarray(value(ph.X), dtype=float).reshape(model.n_x, n + 1)
        u = np.asarray(value(ph.U), dtype=float).reshape(model.n_u, n)
        t_parts.append(start + np.linspace(0.0, T, n + 1))
        x_parts.append(x.T)
        u_parts.append(u.T)
        xm = np.asarray(value(ph.Xm), dtype=float).reshape(model.n_x, n)
        work += _positive_work(nlp, x, xm, u, T / n)
        b_parts += list(start + np.linspace(0.0, T, n + 1)[1:])
        names += [ph.name] * n
        start += T
        events[ph.event] = start
    x0 = x_parts[0][0]
    u_all = np.vstack(u_parts)
    breaks = np.array(b_parts)
    x_all = np.vstack(x_parts)
    length = float(np.asarray(value(nlp.step_length)).ravel()[0])
    g = nlp.params["g"]
    result = GaitResult(
        model.name,
        model.params(**params),
        targets,
        options.cost,
        float(np.asarray(value(nlp.cost)).ravel()[0]),
        status == "Solve_Succeeded" and violation <= CONVERGED_VIOLATION,
        status,
        violation,
        float(breaks[-1]),
        length,
        x0,
        np.concatenate(t_parts),
        x_all,
        breaks,
        u_all,
        names,
        events,
        cost_of_transport=work / (nlp.mass * g * length) if length > 0 else math.nan,
        iterations=int(stats.get("iter_count", 0)),
        solve_time_s=solve_time,
        intervals=n,
    )
    result.replay_error = replay_error(model, result)
    return result


def _positive_work(nlp, x, xm, u, h) -> float:
    """Simpson's rule on ``sum_j max(0, u_j w_j)`` over every interval (J)."""

    def power(states):
        rates = np.asarray(nlp.joint_rates.map(states.shape[1])(states), dtype=float)
        return np.sum(np.maximum(0.0, u * rates), axis=0)

    return float(h / 6 * np.sum(power(x[:, :-1]) + 4 * power(xm) + power(x[:, 1:])))


def replay_error(model: WalkerModel, result: GaitResult) -> float:
    """``max |x_post - x0|`` of one simulated step under the gait's torques (inf on a fall)."""
    options = SimulationOptions(max_step_time=2.0 * result.period + 1.0)
    try:
        step = simulate_step(model, result.x0, result.step_input(), result.params, options)
    except (WalkerFell, InputError):
        return math.inf
    return float(np.max(np.abs(step.x_post - result.x0)))


def continuation(
    model: WalkerModel, problems, options: GaitOptions = DEFAULT_OPTIONS, guess=None
) -> list:
    """Solve ``problems`` (``(params, targets)`` pairs) in order, each warm-started from the
    solution before it: a continuation in slope, speed or any parameter.

    Returns
    -------
    list of GaitResult
        One per problem; a problem that does not converge still warm-starts the next.
    """
    out = []
    for params, targets in problems:
        result = optimise_gait(model, params, targets, options, guess)
        out.append(result)
        guess = result
    return out
