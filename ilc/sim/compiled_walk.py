"""A walk under one input, in compiled calls of many steps (``SimulationOptions.rtol``).

Every step starts from the last one's post-impact state under the same input; a call of
:meth:`generated._trial_loop.TrialLoop.walk` runs up to :data:`CHUNK_STEPS` of them, with
progress and ``KeyboardInterrupt`` between calls. The steps' records come back from the C
loop (states, events, energies, the work with ``measure_work``) and are built here.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

import numpy as np

from generated._trial_loop import STATUS_REASON
from ilc.errors import InputError
from ilc.sim.compiled_step import compiled_input, inputs_started, trial_loop
from ilc.sim.inputs import StepInput
from ilc.sim.steps import EventRecord, Fall, SimulationOptions, Step, WalkResult

if TYPE_CHECKING:
    from collections.abc import Callable

    from generated._trial_types import WalkOutcome
    from generated.protocol import WalkerModel


def compiled_walk(
    model: WalkerModel,
    x0: np.ndarray,
    n_steps: int,
    step_input: StepInput | None,
    params: dict,
    options: SimulationOptions,
    progress: Callable[[int], None] | None = None,
    keep: int | None = None,
    terrain: Callable[[int], float] | None = None,
    first_index: int = 0,
) -> WalkResult:
    """:func:`ilc.sim.hybrid.walk` with ``options.rtol``: the same input every step, the walk
    in compiled calls of up to :data:`CHUNK_STEPS` steps (progress and ``KeyboardInterrupt``
    between them), the kept steps' records built from the C loop's energies.

    Parameters
    ----------
    model, x0, n_steps, params, options, progress, keep, terrain
        As for :func:`~ilc.sim.hybrid.walk` (``x0`` of shape ``(n_x,)``).
    step_input : StepInput or None
        One input for every step (``None``: passive).
    first_index : int
        The first step's index (and ``terrain``'s argument).

    Returns
    -------
    WalkResult
    """
    if options.record_trajectory:
        raise InputError(
            "record_trajectory needs the fixed-step RK4 simulator: leave rtol unset to record"
        )
    loop = trial_loop(model, params, options)
    u_ff, ts, tau = compiled_input(model, step_input, loop.max_time)
    sample_time = getattr(step_input, "sample_time", None)
    result = WalkResult()
    kept = deque(maxlen=keep)
    x, k = np.asarray(x0, dtype=float), 0
    try:
        while k < n_steps:
            n = min(CHUNK_STEPS, n_steps - k)
            grounds = None
            if terrain is not None:
                grounds = np.array([terrain(first_index + k + i) for i in range(n)], dtype=float)
            out = loop.walk(x, n, u_ff, ts, grounds, tau, work=options.measure_work)
            first = max(0, out.steps - (keep or out.steps))
            kept.extend(
                _steps_of(
                    model,
                    params,
                    options,
                    out,
                    u_ff,
                    ts,
                    sample_time,
                    grounds,
                    k + first_index,
                    first,
                )
            )
            k += out.steps
            result.steps_completed = k
            if progress is not None:
                for i in range(k - out.steps, k):
                    progress(i)
            if out.status:
                result.fall = _fall(out, kept, first_index + k)
                if result.fall.step_index < first_index + k:  # its last step was not a step
                    k -= 1
                    result.steps_completed = k
                break
            x = out.posts[-1]
    except KeyboardInterrupt:
        result.interrupted = True
    result.steps = list(kept)
    return result


def _fall(out: WalkOutcome, kept: deque, index: int) -> Fall:
    """The fall that ended a compiled walk at step ``index``.

    The compiled loop finds a non-finite state at the start of the step after the impact
    that made it; a step whose post-impact state is not finite is no step, so it is taken
    off ``kept`` and the fall put at its impact, as the fixed-step walk reports it.
    """
    reason = STATUS_REASON[out.status]
    if reason == "non_finite_state" and kept and not np.isfinite(kept[-1].x_post).all():
        bad = kept.pop()
        return Fall(bad.index, bad.t_impact, reason, bad.x_post)
    return Fall(index, out.fall_time, reason, out.fall_state)


CHUNK_STEPS = 500  # steps per compiled call of a walk: progress at least every 0.1 s or so


def _steps_of(
    model: WalkerModel,
    params: dict,
    options: SimulationOptions,
    out: WalkOutcome,
    u_ff: np.ndarray,
    ts: float,
    sample_time: float | None,
    grounds: np.ndarray | None,
    index0: int,
    first: int,
) -> list[Step]:
    """The :class:`Step` records of ``out``'s steps ``first..`` (energies from the C loop)."""
    work = options.measure_work
    steps = []
    for i in range(first, out.steps):
        records = [EventRecord(*event) for event in out.events[i]]
        steps.append(
            Step.from_heel(
                index0 + i,
                out.starts[i].copy(),
                records,
                float(out.step_lengths[i]),
                inputs_started(u_ff, records[-1].time, ts),
                sample_time,
                ground_height=0.0 if grounds is None else grounds[i],
                positive_work=float(out.positive_work[i]) if work else None,
                net_work=float(out.net_work[i]) if work else None,
            )
        )
    return steps
