"""Hybrid simulation of a walker: compiled swing phases, located heel strikes, impact maps.

A step runs like this. The swing phase is integrated in segments by the generated RK4
walking loop (``walk_segment``: one compiled call per input sample, or per ``chunk_time``
when the input is constant). After every RK4 step that loop evaluates the guard, the
swing-foot position and the hip height, and stops at the first event. A heel strike is an
interval in which the guard falls from above the ground to on or below it, with the swing
foot more than ``min_step_length`` ahead of the stance foot at both ends; Newton on the
length of the last RK4 step (``rk4_guard`` returns the guard and its derivative) locates
it to about 1e-13 s. The impact map is applied and the step is recorded.

Why the foot must be ahead: the guard ``q2 = -2 q1`` also holds at the start of every step
(both feet down, swing foot behind) and when the swing foot passes the stance foot at
mid-stance (scuffing: the foot crosses the ground line exactly as it passes ``x = 0``, so the
interval starts with the foot behind). The legs are assumed to retract there (docs/conventions.md),
so neither ends a step.

Falls end a walk with a :class:`Fall` that names the step, the time in the step and the
reason: ``hip_too_low`` (below ``min_hip_height``), ``stance_leg_horizontal`` (the hip reached
the ground line), ``no_heel_strike`` (no strike within ``max_step_time``) or
``non_finite_state``.

Inputs per step (:mod:`ilc.sim.inputs`): passive, an angular impulse at the start of the step,
zero-order-hold torque samples, or a feedback law evaluated once per sample.

Here are the entry points (:func:`simulate_step`, :func:`walk`); the step itself is
:mod:`ilc.sim.one_phase` (one phase), :mod:`ilc.sim.multiphase` (several) or, with
``SimulationOptions.rtol``, :mod:`ilc.sim.compiled_step` (one compiled call).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.resources import check_budget
from ilc.core.validation import finite_vector, positive_int
from ilc.errors import InputError, WalkerFell
from ilc.sim.compiled_step import compiled_simulate_step
from ilc.sim.compiled_walk import compiled_walk
from ilc.sim.inputs import Passive, StepInput
from ilc.sim.memory import walk_memory_bytes
from ilc.sim.multiphase import multi_phase_step
from ilc.sim.one_phase import one_phase_step
from ilc.sim.steps import (
    DEFAULT_OPTIONS,
    FALL_REASONS,
    EventRecord,
    Fall,
    SimulationOptions,
    Step,
    StepSensitivity,
    WalkResult,
    upright_hip_height,
)

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = [
    "FALL_REASONS",
    "EventRecord",
    "Fall",
    "SimulationOptions",
    "Step",
    "StepSensitivity",
    "WalkResult",
    "WalkerFell",
    "check_state",
    "simulate_step",
    "upright_hip_height",
    "walk",
    "walk_memory_bytes",
]


def check_state(model: WalkerModel, x, what: str = "state") -> np.ndarray:
    """``x`` as a finite state vector, shape ``(n_x,)``; ``what`` names it in an InputError.

    Parameters
    ----------
    model : WalkerModel
    x : array_like, shape (n_x,)
    what : str
        What the state is, for the error message.

    Returns
    -------
    ndarray, shape (n_x,)
    """
    return finite_vector(x, model.state_names, what)


def simulate_step(
    model: WalkerModel,
    x0,
    step_input: StepInput | None = None,
    params: dict | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
    step_index: int = 0,
    sensitivities: bool = False,
    ground_height: float = 0.0,
) -> Step:
    """Simulate one step from ``x0`` (post-impact, in the model's coordinates).

    Returns the :class:`Step`; raises :class:`WalkerFell` on a fall and ``ValueError`` on bad
    input. With ``sensitivities=True`` the step carries a :class:`StepSensitivity`.

    Parameters
    ----------
    model : WalkerModel
        A walker (one phase or several).
    x0 : array_like, shape (n_x,)
        The state at the start of the step (just after the previous impact).
    step_input : StepInput, optional
        The step's input (:mod:`ilc.sim.inputs`); default :class:`~ilc.sim.inputs.Passive`.
    params : dict, optional
        Model parameters (e.g. ``{"slope": -0.05}``); default the model's.
    options : SimulationOptions, optional
        Step size, limits, event tolerance, trajectory recording.
    step_index : int, optional
        The step's number, stored in the :class:`Step` and in a :class:`Fall`.
    sensitivities : bool, optional
        Also compute the event-corrected derivatives of the step's outcome.
    ground_height : float, optional
        Height of the next foothold above the ground line through the stance foot (m, along
        the ground's normal; rough ground, :mod:`ilc.sim.terrain`): the heel strike is where
        the swing foot comes down to it.

    Returns
    -------
    Step
        ``x_start``, ``x_pre``, ``x_post`` of shape ``(n_x,)``; ``inputs`` ``(K, n_u)``, one row
        per input sample (or segment) used; with ``options.record_trajectory``, ``t`` ``(N,)``
        and ``x`` ``(N, n_x)`` from the start to the pre-impact state.

    Raises
    ------
    WalkerFell
        On a fall; ``exc.fall`` is the :class:`Fall`.
    InputError
        On bad input (a ``ValueError``) or, with ``sensitivities``, a tangential heel strike.
    """
    params = dict(params or {})
    x_start = check_state(model, x0, "initial state")
    if options.rtol is not None:  # error-controlled: the whole step in one compiled call
        # (its loop validates the parameters whenever they change)
        return compiled_simulate_step(
            model, x_start, step_input, params, options, step_index, sensitivities, ground_height
        )
    model.param_vector(**params)  # validate once, with a clear error
    step_input = step_input or Passive(model.n_u)
    limits = options.limits(model, params)
    _check_sample_lengths(step_input, limits[0])
    if model.multi_phase:
        return multi_phase_step(
            model, x_start, step_input, params, options, step_index, sensitivities, ground_height
        )
    return one_phase_step(
        model,
        x_start,
        step_input,
        params,
        options,
        limits,
        step_index,
        sensitivities,
        ground_height,
    )


def _check_sample_lengths(step_input: StepInput, max_time: float) -> None:
    """Refuse an input sample longer than the step-time limit."""
    longest = step_input.sample_time
    if getattr(step_input, "breakpoints", None) is not None:
        longest = float(np.max(np.diff(step_input.breakpoints)))
    if longest is not None and longest > max_time:
        raise InputError(
            f"an input sample of {longest:g} s is longer than the step-time limit "
            f"({max_time:g} s, SimulationOptions.max_step_time)"
        )


StepInputs = None | StepInput | Sequence[StepInput] | Callable[[int, np.ndarray], StepInput]


def _input_for(inputs: StepInputs, index: int, x: np.ndarray) -> StepInput | None:
    """Step ``index``'s input (from its start state ``x`` for a callable)."""
    if inputs is None or isinstance(inputs, StepInput):
        return inputs
    if callable(inputs):
        return inputs(index, x)
    return inputs[index]


def walk(
    model: WalkerModel,
    x0,
    n_steps: int,
    inputs: StepInputs = None,
    params: dict | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
    progress: Callable[[int], None] | None = None,
    keep: int | None = None,
    max_memory: int | None = None,
    terrain: Callable[[int], float] | None = None,
) -> WalkResult:
    """Walk up to ``n_steps`` steps from the post-impact state ``x0``; stops at a fall.

    Parameters
    ----------
    model : WalkerModel
    x0 : array_like, shape (n_x,)
        Post-impact state of the first step.
    n_steps : int
        Steps to walk.
    inputs : StepInput, sequence of StepInput, or callable ``(step_index, x_start) -> StepInput``
        The input of every step (default: passive).
    params, options
        As for :func:`simulate_step`, for every step.
    progress : callable, optional
        ``progress(k)`` after each completed step ``k`` (0-based).
    keep : int, optional
        Keep only the last ``keep`` steps in ``result.steps`` (long walks); default all.
    max_memory : int, optional
        Refuse (before walking) a walk whose kept steps need more bytes than this (default:
        half the available memory; see :func:`walk_memory_bytes`).
    terrain : callable, optional
        ``terrain(k)``: the height of step ``k``'s next foothold above its stance foot's
        ground line (:class:`ilc.sim.terrain.RoughGround`); default flat.

    Returns
    -------
    WalkResult
        The kept steps, the number completed and the :class:`Fall` that ended it (not raised).

    Raises
    ------
    InputError
        If ``n_steps``, ``keep`` or ``x0`` is invalid, or a step's input or parameters are.
    MemoryBudgetError
        If the kept steps would need more than ``max_memory``.

    A ``KeyboardInterrupt`` ends the walk early with ``result.interrupted`` set.
    """
    n_steps = positive_int(n_steps, "the number of steps n_steps")
    keep = None if keep is None else positive_int(keep, "keep")
    x = check_state(model, x0, "initial state")
    check_budget(
        walk_memory_bytes(model, int(n_steps), options, keep),
        f"a walk of {n_steps} steps",
        max_memory,
        hint="keep only the last steps (keep=N, --keep last:N)",
    )
    if options.rtol is not None and (inputs is None or isinstance(inputs, StepInput)):
        # One input for every step: the walk runs in compiled calls of many steps.
        params = dict(params or {})
        model.param_vector(**params)
        return compiled_walk(
            model, x, int(n_steps), inputs, params, options, progress, keep, terrain
        )
    result = WalkResult()
    steps = result.steps if keep is None else deque(maxlen=int(keep))
    try:
        for k in range(int(n_steps)):
            try:
                step = simulate_step(
                    model,
                    x,
                    _input_for(inputs, k, x),
                    params,
                    options,
                    step_index=k,
                    ground_height=0.0 if terrain is None else terrain(k),
                )
            except WalkerFell as exc:
                result.fall = exc.fall
                break
            if not np.isfinite(step.x_post).all():  # as the compiled walk reports it
                result.fall = Fall(k, step.t_impact, "non_finite_state", step.x_post)
                break
            steps.append(step)
            result.steps_completed = k + 1
            x = step.x_post
            if progress is not None:
                progress(k)
    except KeyboardInterrupt:
        result.interrupted = True
    if keep is not None:
        result.steps = list(steps)
    return result
