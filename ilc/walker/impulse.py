"""Cyclic D-ILC with impulsive torques (thesis section 6.1): each step is a trial.

An angular impulse ``tau(k)`` acts at the start of step ``k`` (our reading: ``dq += M^-1
tau``), the walker is passive afterwards, and the impulse is updated by eq. 6.1
``tau(k+1) = tau(k) + Kd (e(k+1) - e(k))`` with ``e(k) = x* - x0(k)`` (eq. 6.2), ``x*`` the
thesis initial state :data:`ilc.sim.THESIS_X0` and ``Kd`` the gain of eq. 6.3.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ilc.sim import THESIS_X0
from ilc.sim.hybrid import SimulationOptions, WalkerFell, simulate_step
from ilc.sim.inputs import Impulse

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

THESIS_KD_IMPULSE = np.array([[0.25, 0.0, -0.25, 0.0], [0.0, 0.25, 0.0, 0.25]])  # eq. 6.3


@dataclass
class ImpulseRun:
    """The history of one :func:`impulse_dilc` run (``S`` completed steps).

    Attributes
    ----------
    torques : ndarray, shape (S, n_u)
        The impulse applied at the start of each step (N m s).
    post_impact : ndarray, shape (S, n_x)
        The post-impact state ending each step.
    rms_state_error : ndarray, shape (S,)
        RMS of ``x* - x0`` after each step.
    fell : bool
        Whether the run ended in a fall (step ``S`` fell).
    fall : ilc.sim.hybrid.Fall or None
        Where, when and why it fell.
    steps : list of ilc.sim.hybrid.Step
        The recorded steps (with trajectories), only with ``record_trajectory``.
    """

    torques: np.ndarray
    post_impact: np.ndarray
    rms_state_error: np.ndarray
    fell: bool
    fall: object | None
    steps: list = field(default_factory=list)


def impulse_dilc(
    model: WalkerModel,
    steps: int,
    params: dict | None = None,
    kd: np.ndarray = THESIS_KD_IMPULSE,
    x_star: np.ndarray = THESIS_X0,
    record_trajectory: bool = False,
    progress: Callable[[int, float, float], None] | None = None,
) -> ImpulseRun:
    """Cyclic D-ILC with one impulse per step (eqs. 6.1-6.3), from ``x0 = x*`` and ``tau = 0``.

    Parameters
    ----------
    model
        The compass gait (``generated.compass_gait``): ``n_x = 4`` states, ``n_u = 2`` inputs.
    steps : int
        Steps (trials) to run; the run stops earlier if the walker falls.
    params : dict, optional
        Model parameters (``slope`` in rad, masses, ...); the model's defaults otherwise.
    kd : ndarray, shape (n_u, n_x)
        The learning gain of eq. 6.1 (default: eq. 6.3).
    x_star : ndarray, shape (n_x,)
        The desired post-impact state, also the first step's initial state.
    record_trajectory : bool
        Keep every step, with its trajectory, in :attr:`ImpulseRun.steps`.
    progress : callable, optional
        ``progress(k, rms_state_error, |tau|)`` after each step ``k``.

    Returns
    -------
    ImpulseRun

    Raises
    ------
    ValueError
        The torque became non-finite (the learning diverged).
    """
    params = dict(params or {})
    options = SimulationOptions(record_trajectory=record_trajectory)
    x, tau = x_star.copy(), np.zeros(model.n_u)
    e_prev = x_star - x
    torques, posts, rms, kept = [], [], [], []
    fall = None
    for k in range(steps):
        try:
            step = simulate_step(model, x, Impulse(tau), params, options, step_index=k)
        except WalkerFell as exc:
            fall = exc.fall
            break
        torques.append(tau.copy())
        x = step.x_post
        posts.append(x)
        e = x_star - x
        rms.append(float(np.sqrt(np.mean(e**2))))
        if record_trajectory:
            kept.append(step)
        tau = tau + kd @ (e - e_prev)
        e_prev = e
        if not np.all(np.isfinite(tau)):
            raise ValueError(f"D-ILC diverged at step {k}: non-finite torque")
        if progress:
            progress(k, rms[-1], float(np.linalg.norm(tau)))
    return ImpulseRun(
        np.array(torques).reshape(-1, model.n_u),
        np.array(posts).reshape(-1, model.n_x),
        np.array(rms),
        fall is not None,
        fall,
        kept,
    )
