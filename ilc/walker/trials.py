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
from typing import List, Optional

import numpy as np

from ilc.sim.hybrid import SimulationOptions, simulate_step
from ilc.sim.inputs import SampledFeedback
from ilc.walker.reference import WalkerReference


@dataclass
class Trial:
    """One step as a learning trial (``K`` samples started before the impact, ``M`` in the
    reference).

    Attributes
    ----------
    x_samples : ndarray, shape (min(K, M) + 1, n_x)
        The ``K' = min(K, M)`` measured sample states and one more: the state at ``K' Ts``,
        measured if the step lasted that long, else computed from the swing dynamics.
    u_applied : ndarray, shape (K, n_u)
        What acted in each sample (feedforward + feedback).
    x_post : ndarray, shape (n_x,)
        The post-impact state, which starts the next trial.
    t_impact : float
        The step time (s).
    samples_before_impact : int
        ``K``.
    """

    x_samples: np.ndarray
    u_applied: np.ndarray
    x_post: np.ndarray
    t_impact: float
    samples_before_impact: int

    @property
    def length(self) -> int:
        """Samples this trial can teach: ``min(K, M)``."""
        return len(self.x_samples) - 1


def run_trial(
    model,
    x0,
    u_ff: np.ndarray,
    reference: WalkerReference,
    params: dict,
    feedback_gain: float = 0.0,
    k_fb: Optional[np.ndarray] = None,
    options: SimulationOptions = SimulationOptions(),
    step_index: int = 0,
) -> Trial:
    """One step under feedforward samples ``u_ff`` plus ``feedback_gain * k_fb (x*(i) - x)``.

    Parameters
    ----------
    model
        The compass gait.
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
    k_fb : ndarray, shape (n_u, n_x), optional
        The feedback gain; needed when ``feedback_gain`` is non-zero.
    options : ilc.sim.hybrid.SimulationOptions
        Integration options (``options.h`` also sets the missing sample's step).
    step_index : int
        The step's index, for fall reports.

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
    seen: List[np.ndarray] = []

    def law(k, t, x):
        seen.append(np.array(x))
        i = min(k, m - 1)
        u = u_ff[i].copy()
        if feedback_gain:
            u += feedback_gain * (k_fb @ (reference.x[min(k, m)] - x))
        return u

    step = simulate_step(
        model, x0, SampledFeedback(law, ts, model.n_u), params, options, step_index
    )
    applied = step.inputs
    k_seen = len(seen)  # samples started before the impact
    xs = [np.asarray(x) for x in seen[: m + 1]]
    if k_seen <= m:  # the instant k_seen * Ts lies after the impact: from the swing dynamics
        n = max(1, int(math.ceil(ts / options.h - 1e-9)))
        xs.append(model.rollout(seen[-1], applied[k_seen - 1], ts / n, n, **params)[-1])
    return Trial(np.array(xs), applied, step.x_post, step.t_impact, k_seen)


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
