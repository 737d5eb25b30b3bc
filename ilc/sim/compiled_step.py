"""A sampled-feedback step in one compiled call, with error control (``SimulationOptions.rtol``).

The step's input is ``u(k) = u_ff[min(k, M - 1)] + alpha K_k (x*(min(k, M)) - x(k Ts))``, held
for each sample ``k``: the learning trial's law (:func:`ilc.walker.trials.trial_input`),
evaluated inside C. Dormand-Prince 5(4) integrates it (scipy's RK45 tableau and error norm),
events are located on the dense output, and the step comes back as the same
:class:`~ilc.sim.steps.Step` the RK4 simulator returns, plus the trial's sample states and its
missing sample (:class:`generated._trial_loop.TrialOutcome`).

What differs from the RK4 path, on purpose: the step size adapts (chosen afresh at the start
of each step, as ``solve_ivp`` does, and carried across the samples within it, so that a
trial depends on its inputs alone and a resumed run repeats the uninterrupted one bit for
bit), and the positive work is Simpson's rule on the dense output. Sensitivities are not
computed here: the lifted operators of a learning law come from the RK4 simulator once,
before the run.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Optional, Tuple

import numpy as np

from generated._trial_loop import STATUS_REASON, TrialLoop, TrialOutcome
from ilc.errors import WalkerFell
from ilc.sim.steps import EventRecord, Fall, SimulationOptions, Step

_LOOPS: "OrderedDict[tuple, TrialLoop]" = OrderedDict()
_CACHED = 8  # trial loops kept (each holds a few kB of buffers)


def trial_loop(model, params: dict, options: SimulationOptions) -> TrialLoop:
    """The compiled trial loop for ``model`` at ``params`` and ``options`` (cached)."""
    vec = model.param_vector(**params)
    key = (id(model), vec.tobytes(), options)
    loop = _LOOPS.get(key)
    if loop is None:
        max_time, min_step, min_hip = options.limits(model, params)
        atol = options.atol if options.atol is not None else options.rtol
        loop = TrialLoop(
            model, vec, min_step, min_hip, max_time, options.rtol, atol, options.event_tol
        )
        _LOOPS[key] = loop
        while len(_LOOPS) > _CACHED:
            _LOOPS.popitem(last=False)
    else:
        _LOOPS.move_to_end(key)
    return loop


def compiled_step(
    model,
    x0: np.ndarray,
    u_ff: np.ndarray,
    sample_time: float,
    x_ref: np.ndarray,
    gain: Optional[np.ndarray],
    alpha: float,
    params: dict,
    options: SimulationOptions,
    step_index: int = 0,
    ground_height: float = 0.0,
) -> Tuple[Step, TrialOutcome]:
    """One step under the sampled law above, error-controlled.

    Parameters
    ----------
    model
        A walker with inputs, C back end.
    x0 : ndarray, shape (n_x,)
        The post-impact state starting the step.
    u_ff : ndarray, shape (M, n_u)
        Feedforward samples (the last held past ``M Ts``).
    sample_time : float
        ``Ts`` (s).
    x_ref : ndarray, shape (M + 1, n_x)
        The feedback's targets.
    gain : ndarray, shape (n_u, n_x) or (M, n_u, n_x), or None
    alpha : float
        The feedback's scale.
    params : dict
        Model parameters.
    options : SimulationOptions
        With ``rtol`` set (``atol`` defaults to it); the limits as for the RK4 simulator.
    step_index : int
        For a :class:`~ilc.sim.steps.Fall`.
    ground_height : float
        The next foothold's height (m).

    Returns
    -------
    (Step, TrialOutcome)

    Raises
    ------
    WalkerFell
        On a fall (``hip_too_low``, ``stance_leg_horizontal``, ``no_heel_strike``,
        ``non_finite_state``).
    """
    loop = trial_loop(model, params, options)
    out = loop.run(x0, u_ff, sample_time, x_ref, gain, alpha, ground_height)
    if out.status:
        reason = STATUS_REASON[out.status]
        raise WalkerFell(Fall(step_index, out.t_end, reason, out.fall_state))
    records = []
    for name, time, pre, post in out.events:
        records.append(EventRecord.of(model, name, time, pre, post, params))
    heel = records[-1]
    step_len = float(model.swing_foot(heel.x_pre[: model.n_q], **params)[0])
    step = Step(
        step_index,
        np.asarray(x0, dtype=float),
        heel.x_pre,
        heel.x_post,
        heel.time,
        step_len,
        heel.kinetic_pre,
        heel.kinetic_post,
        heel.potential,
        out.u_applied,
        sample_time,
        events=tuple(records),
        ground_height=float(ground_height),
        positive_work=out.positive_work if options.measure_work else None,
        net_work=out.net_work if options.measure_work else None,
    )
    return step, out
