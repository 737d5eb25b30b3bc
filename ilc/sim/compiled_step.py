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
bit), and the positive work is Simpson's rule on the dense output, integrated only with
``SimulationOptions.measure_work`` (the states do not depend on it). Sensitivities are not
computed here: the lifted operators of a learning law come from the RK4 simulator once,
before the run.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import TYPE_CHECKING

import numpy as np

from generated._trial_loop import STATUS_REASON, TrialLoop, TrialOutcome
from ilc.core.validation import finite_vector
from ilc.errors import InputError, WalkerFell
from ilc.sim.inputs import Impulse, Passive, StepInput, ZeroOrderHold
from ilc.sim.steps import (
    EventRecord,
    Fall,
    SimulationOptions,
    Step,
    StepSensitivity,
)

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

_LOOPS: OrderedDict[tuple, TrialLoop] = OrderedDict()
_CACHED = 8  # trial loops kept (each holds a few kB of buffers)


def trial_loop(model: WalkerModel, params: dict, options: SimulationOptions) -> TrialLoop:
    """The compiled trial loop for ``model`` and ``options`` (cached), set to ``params``.

    One loop per model and options: new parameters (a slope schedule, a mass error) are
    copied into it, with the limits that depend on them, instead of building another.

    Parameters
    ----------
    model : WalkerModel
        A walker, C back end.
    params : dict
        Model parameters.
    options : SimulationOptions
        With ``rtol`` set.

    Returns
    -------
    TrialLoop
    """
    key = (id(model), options)
    loop = _LOOPS.get(key)
    pkey = tuple(sorted(params.items()))
    if loop is None:
        vec = model.param_vector(**params)
        max_time, min_step, min_hip = options.limits(model, params)
        atol = options.atol if options.atol is not None else options.rtol
        loop = TrialLoop(
            model,
            vec,
            min_step,
            min_hip,
            max_time,
            options.rtol,
            atol,
            options.event_tol,
            method=options.method,
        )
        loop.params_key = pkey
        _LOOPS[key] = loop
        while len(_LOOPS) > _CACHED:
            _LOOPS.popitem(last=False)
    else:
        _LOOPS.move_to_end(key)
        if loop.params_key != pkey:
            vec = model.param_vector(**params)
            max_time, min_step, min_hip = options.limits(model, params)
            loop.set_params(vec, min_step, min_hip, max_time)
            loop.params_key = pkey
    return loop


def compiled_step(
    model: WalkerModel,
    x0: np.ndarray,
    u_ff: np.ndarray,
    sample_time: float,
    x_ref: np.ndarray,
    gain: np.ndarray | None,
    alpha: float,
    params: dict,
    options: SimulationOptions,
    step_index: int = 0,
    ground_height: float = 0.0,
) -> tuple[Step, TrialOutcome]:
    """One step under the sampled law above, error-controlled.

    Parameters
    ----------
    model : WalkerModel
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
        The outcome's work is NaN unless ``options.measure_work``.

    Raises
    ------
    WalkerFell
        On a fall (``hip_too_low``, ``stance_leg_horizontal``, ``no_heel_strike``,
        ``non_finite_state``).
    """
    loop = trial_loop(model, params, options)
    work = options.measure_work
    out = loop.run(x0, u_ff, sample_time, x_ref, gain, alpha, ground_height, work=work)
    if out.status:
        reason = STATUS_REASON[out.status]
        raise WalkerFell(Fall(step_index, out.t_end, reason, out.fall_state))
    step = Step.from_heel(
        step_index,
        np.asarray(x0, dtype=float),
        [EventRecord(*event) for event in out.events],
        out.step_length,
        out.u_applied,
        sample_time,
        ground_height=ground_height,
        positive_work=out.positive_work if work else None,
        net_work=out.net_work if work else None,
    )
    return step, out


def compiled_input(
    model: WalkerModel, step_input: StepInput | None, max_time: float
) -> tuple[np.ndarray, float, np.ndarray | None]:
    """``(u_ff, ts, tau)`` of a step input the compiled loop runs: passive, an impulse at the
    start of the step, or zero-order-hold samples (``after="zero"`` adds a zero sample).

    Parameters
    ----------
    model : WalkerModel
    step_input : StepInput or None
        ``None``: passive.
    max_time : float
        The step-time limit (s): one sample of a passive step or an impulse lasts it.

    Returns
    -------
    u_ff : ndarray, shape (M, n_u)
    ts : float
        The sample time (s).
    tau : ndarray, shape (n_u,), or None
        The impulse at the start of the step.

    Raises
    ------
    InputError
        For inputs computed in Python per sample (a feedback law, piecewise-constant samples
        of their own lengths): they need the fixed-step RK4 simulator.
    """
    n_u = model.n_u
    if step_input is None or type(step_input) in (Passive, StepInput):
        return _zeros(n_u), max_time, None
    if isinstance(step_input, Impulse):
        tau = finite_vector(step_input.impulse(), model.input_names, "impulse")
        return _zeros(n_u), max_time, tau
    if isinstance(step_input, ZeroOrderHold):
        if step_input.sample_time > max_time:
            raise InputError(
                f"an input sample of {step_input.sample_time:g} s is longer than the step-time "
                f"limit ({max_time:g} s, SimulationOptions.max_step_time)"
            )
        samples = np.asarray(step_input.samples, dtype=float)
        if samples.shape[1] != n_u or not np.all(np.isfinite(samples)):
            raise InputError(f"the torque samples must be finite, {n_u} per sample")
        if step_input.after == "zero":
            samples = np.vstack([samples, np.zeros(n_u)])
        return samples, float(step_input.sample_time), None
    raise InputError(
        f"error-controlled integration (rtol) takes passive, impulse and zero-order-hold "
        f"inputs; a {type(step_input).__name__} needs the fixed-step RK4 (no rtol)"
    )


def _zeros(n_u: int) -> np.ndarray:
    """One zero input sample, shape (1, n_u), shared and read-only."""
    z = _ZEROS.get(n_u)
    if z is None:
        z = _ZEROS[n_u] = np.zeros((1, n_u))
        z.setflags(write=False)
    return z


_ZEROS: dict = {}


def inputs_started(u_ff: np.ndarray, t_impact: float, ts: float) -> np.ndarray:
    """The samples of ``u_ff`` (shape ``(M, n_u)``, ``ts`` apart) started before the heel
    strike at ``t_impact``: a copy, shape ``(K, n_u)``."""
    return u_ff[: min(int(t_impact // ts) + 1, len(u_ff))].copy()


def compiled_simulate_step(
    model: WalkerModel,
    x_start: np.ndarray,
    step_input: StepInput | None,
    params: dict,
    options: SimulationOptions,
    step_index: int = 0,
    sensitivities: bool = False,
    ground_height: float = 0.0,
) -> Step:
    """:func:`ilc.sim.hybrid.simulate_step` with ``options.rtol``: one compiled call.

    With ``sensitivities`` the step carries ``post_x0``, ``pre_x0`` and ``time_x0`` (the
    Poincare map's Jacobian and its pre-impact and time rows) by central differences of the
    compiled step map, with steps ``rtol^(1/3)`` (relative, at least that absolute): accurate
    to about ``rtol^(2/3)``, since the adaptive step sequence makes the map smooth only to
    ``rtol``. The input sensitivities need the RK4 simulator's chain (leave rtol unset).

    Parameters
    ----------
    model, step_input, params, options, step_index, sensitivities, ground_height
        As for :func:`~ilc.sim.hybrid.simulate_step`.
    x_start : ndarray, shape (n_x,)
        The checked start state.

    Returns
    -------
    Step
    """
    loop = trial_loop(model, params, options)
    u_ff, ts, tau = compiled_input(model, step_input, loop.max_time)
    x = x_start
    if tau is not None:
        x = model.velocity_impulse(x_start, tau, **params)[0]
    measured = options.measure_work
    status, events, t_end, work, net, length, fall_state = loop.step(
        x, u_ff, ts, float(ground_height), work=measured
    )
    if status:
        raise WalkerFell(Fall(step_index, t_end, STATUS_REASON[status], fall_state))
    records = [EventRecord(*event) for event in events]
    step = Step.from_heel(
        step_index,
        x_start,
        records,
        length,
        inputs_started(u_ff, records[-1].time, ts),
        getattr(step_input, "sample_time", None),
        ground_height=ground_height,
        positive_work=work if measured else None,
        net_work=net if measured else None,
    )
    if sensitivities:
        grounds = None if not ground_height else np.array([float(ground_height)])
        step.sensitivity = _differenced(loop, x_start, u_ff, ts, grounds, tau, options, step)
        records[-1].sensitivity = step.sensitivity
    return step


def _differenced(
    loop: TrialLoop,
    x: np.ndarray,
    u_ff: np.ndarray,
    ts: float,
    grounds: np.ndarray | None,
    tau: np.ndarray | None,
    options: SimulationOptions,
    step: Step,
) -> StepSensitivity:
    """Central differences of (x_post, x_pre, t_impact) by the start state (no work)."""
    n = x.size
    eps = options.rtol ** (1.0 / 3.0) * np.maximum(1.0, np.abs(x))
    cols = []
    for i in range(n):
        plus, minus = x.copy(), x.copy()
        plus[i] += eps[i]
        minus[i] -= eps[i]
        a, b = (loop.walk(z, 1, u_ff, ts, grounds, tau, work=False) for z in (plus, minus))
        if a.status or b.status:
            raise InputError(
                "a perturbed step fell: the step's sensitivities are undefined at this state"
            )
        cols.append(
            [
                (a.posts[0] - b.posts[0]) / (2 * eps[i]),
                (a.pres[0] - b.pres[0]) / (2 * eps[i]),
                (a.times[0] - b.times[0]) / (2 * eps[i]),
            ]
        )
    post = np.column_stack([c[0] for c in cols])
    pre = np.column_stack([c[1] for c in cols])
    time = np.array([c[2] for c in cols])
    return StepSensitivity(post, [], pre, [], time, [])
