"""One step of the walker as one learning trial, of non-uniform length (thesis section 2.9.8.2).

The reference step has ``M`` samples (errors at the ``M + 1`` instants ``0, Ts, ..., M Ts``).
A step of the learner in which ``K`` samples start before its impact is a trial of length
``K' = min(K, M)``: its states at ``0..(K'-1) Ts`` are measured and the state at ``K' Ts``,
which lies after the impact, is the missing sample, computed from the swing dynamics (the last
input held for one more sample, as if the impact had not happened). A step longer than
``M Ts`` holds the last sample. How consecutive trials of different lengths update the
torque is :func:`ilc.walker.pd_ilc.pd_ilc`'s business.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.sim.compiled_step import compiled_step
from ilc.sim.hybrid import SimulationOptions, simulate_step
from ilc.sim.inputs import SampledFeedback
from ilc.sim.multiphase import first_phase
from ilc.walker.reference import WalkerReference

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

DEFAULT_OPTIONS = SimulationOptions()  # frozen: one shared default


@dataclass
class Trial:
    """One step as a learning trial (``K`` samples started before the impact, ``M`` in the
    reference).

    Attributes
    ----------
    x_samples : ndarray, shape (min(K, M) + 1, n_x)
        The ``K' = min(K, M)`` measured sample states and one more: the state at ``K' Ts``,
        measured if the step lasted that long, else computed from the dynamics of the phase
        the last sample started in.
    u_applied : ndarray, shape (K, n_u)
        What acted in each sample (feedforward + feedback).
    x_post : ndarray, shape (n_x,)
        The post-impact state, which starts the next trial.
    t_impact : float
        The step time (s).
    samples_before_impact : int
        ``K``.
    feedback_square : float
        ``sum_i |u_fb(i)|^2`` over the ``K`` samples (N^2 m^2): the feedback's share of
        :attr:`u_applied`.
    step : ilc.sim.steps.Step or None
        The simulated step (events, step length, positive work).
    """

    x_samples: np.ndarray
    u_applied: np.ndarray
    x_post: np.ndarray
    t_impact: float
    samples_before_impact: int
    feedback_square: float = 0.0
    step: object | None = None

    @property
    def length(self) -> int:
        """Samples this trial can teach: ``min(K, M)``."""
        return len(self.x_samples) - 1


def phase_at(model: WalkerModel, step, t: float) -> str | None:
    """The phase a step is in at time ``t`` (``None`` for a one-phase walker).

    Parameters
    ----------
    step : ilc.sim.steps.Step
        Its ``events`` (name, time) in the order they happened.
    """
    if not model.multi_phase:
        return None
    phase = first_phase(model)
    for event in step.events:
        if event.time > t:
            break
        for entry in model.phase(phase)["events"]:
            if entry["name"] == event.name and entry.get("next_phase"):
                phase = entry["next_phase"]
    return phase


def continue_sample(
    model: WalkerModel, step, k: int, x, u, ts: float, h: float, params: dict, sens=False
):
    """The state ``ts`` after ``x`` (the start of sample ``k``) under ``u``, by the dynamics
    of the phase sample ``k`` started in, with no event: the trial's missing sample.

    Returns ``x_end``, shape (n_x,); with ``sens``, ``(x_end, Phi, Gamma)``, the derivatives by
    ``x`` and ``u``. Without ``sens`` a one-phase walker keeps the compiled ``rollout``.
    """
    n = max(1, int(math.ceil(ts / h - 1e-9)))
    phase = phase_at(model, step, k * ts)
    if phase is None and not sens:
        return model.rollout(x, u, ts / n, n, **params)[-1]
    traj, phi, gam = model.rollout_sens(x, u, ts / n, n, phase=phase, **params)
    return (traj[-1], phi, gam) if sens else traj[-1]


def gain_at(k_fb, k: int) -> np.ndarray:
    """Sample ``k``'s feedback gain: ``k_fb`` itself (one gain, shape (n_u, n_x)) or its row
    ``min(k, M - 1)`` (per-sample gains, shape (M, n_u, n_x))."""
    return k_fb if k_fb.ndim == 2 else k_fb[min(k, len(k_fb) - 1)]


def trial_input(u_ff, reference: WalkerReference, feedback_gain: float, k_fb, seen=None, fb=None):
    """The sampled law ``u_ff[min(k, M - 1)] + feedback_gain * K_k (x*(min(k, M)) - x)``.

    ``k_fb`` is one gain, shape (n_u, n_x), or one per sample, shape (M, n_u, n_x). ``seen``
    (a list) collects the sample states; ``fb`` (a one-element list) sums the squared feedback
    torque. Returns a :class:`~ilc.sim.inputs.SampledFeedback` with its Jacobian.
    """
    m = reference.samples
    n_u, n_x = u_ff.shape[1], reference.x.shape[1]
    k_fb = np.zeros((n_u, n_x)) if k_fb is None else np.asarray(k_fb, dtype=float)
    scale = float(feedback_gain)

    def law(k, t, x):
        if seen is not None:
            seen.append(np.array(x))
        u = u_ff[min(k, m - 1)].copy()
        if scale:
            u_fb = scale * (gain_at(k_fb, k) @ (reference.x[min(k, m)] - x))
            u += u_fb
            if fb is not None:
                fb[0] += float(u_fb @ u_fb)
        return u

    def jacobian(k, t, x):
        return -scale * gain_at(k_fb, k)

    return SampledFeedback(law, reference.sample_time, n_u, jacobian=jacobian)


def run_trial(
    model: WalkerModel,
    x0,
    u_ff: np.ndarray,
    reference: WalkerReference,
    params: dict,
    feedback_gain: float = 0.0,
    k_fb: np.ndarray | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
    step_index: int = 0,
    ground_height: float = 0.0,
) -> Trial:
    """One step under feedforward samples ``u_ff`` plus ``feedback_gain * k_fb (x*(i) - x)``.

    Parameters
    ----------
    model
        A walker with inputs (any number of joints and phases).
    x0 : array_like, shape (n_x,)
        The initial (post-impact) state.
    u_ff : ndarray, shape (M, n_u)
        The feedforward torque samples; the last one is held past ``M Ts``.
    reference : WalkerReference
        Gives ``M``, ``Ts`` and the feedback's target ``x*(i)``.
    params : dict
        Model parameters (``slope`` ...).
    feedback_gain : float
        Scale of the reference feedback (0: feedforward only).
    k_fb : ndarray, shape (n_u, n_x) or (M, n_u, n_x), optional
        The feedback gain (one, or one per sample); needed when ``feedback_gain`` is non-zero.
    options : ilc.sim.hybrid.SimulationOptions
        Integration options (``options.h`` also sets the missing sample's step); with
        ``measure_work`` the step carries its positive work. With ``options.rtol`` the
        whole trial runs in one compiled, error-controlled call
        (:func:`ilc.sim.compiled_step.compiled_step`), missing sample included.
    step_index : int
        The step's index, for fall reports.
    ground_height : float
        The next foothold's height (m; rough ground).

    Returns
    -------
    Trial
        ``x_samples`` of shape ``(min(K, M) + 1, n_x)``, ``u_applied`` of shape ``(K, n_u)``
        and the post-impact state ``x_post`` of shape ``(n_x,)``.

    Raises
    ------
    ilc.errors.WalkerFell
        The step ended in a fall.
    ilc.errors.InputError
        A state, torque sample or parameter is invalid.
    """
    m, ts = reference.samples, reference.sample_time
    if options.rtol is not None:  # the whole step in one compiled call
        return _compiled_trial(
            model,
            x0,
            u_ff,
            reference,
            params,
            feedback_gain,
            k_fb,
            options,
            step_index,
            ground_height,
        )
    seen: list[np.ndarray] = []
    fb = [0.0]
    step_input = trial_input(u_ff, reference, feedback_gain, k_fb, seen, fb)
    step = simulate_step(
        model, x0, step_input, params, options, step_index, ground_height=ground_height
    )
    applied = step.inputs
    k_seen = len(seen)  # samples started before the impact
    xs = [np.asarray(x) for x in seen[: m + 1]]
    if k_seen <= m:  # the instant k_seen * Ts lies after the impact: from the phase dynamics
        k = k_seen - 1
        xs.append(continue_sample(model, step, k, seen[-1], applied[k], ts, options.h, params))
    return Trial(np.array(xs), applied, step.x_post, step.t_impact, k_seen, fb[0], step)


def _compiled_trial(
    model, x0, u_ff, reference, params, feedback_gain, k_fb, options, step_index, ground_height
) -> Trial:
    """:func:`run_trial` with error control: the whole step in one compiled call."""
    gain = None if k_fb is None or not feedback_gain else k_fb
    step, out = compiled_step(
        model,
        x0,
        u_ff,
        reference.sample_time,
        reference.x,
        gain,
        feedback_gain,
        params,
        options,
        step_index,
        ground_height,
    )
    return Trial(
        out.samples,
        out.u_applied,
        step.x_post,
        step.t_impact,
        len(out.u_applied),
        out.fb_square,
        step,
    )


def dims(n: int = 4, p: int = 2, q: int = 4):
    """The plant dimensions a lifted law needs (the walker's state is measured, ``C = I``).

    Parameters
    ----------
    n, p, q : int
        States, inputs and outputs.

    Returns
    -------
    object
        With attributes ``n``, ``p`` and ``q``, as :meth:`ilc.learn.laws.PDModified.lifted`
        expects of a plant.
    """
    return type("Dims", (), {"n": n, "p": p, "q": q})()
