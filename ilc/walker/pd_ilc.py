"""Modified cyclic PD-ILC over the whole step (thesis sections 6.2-6.3), cyclic through impacts.

ZOH torque samples ``u(1..M)`` at ``Ts = 0.1`` s are updated by eq. 6.4 against a periodic
reference gait ``(x*(i), u*(i))`` (:mod:`ilc.walker.reference`); each step is a trial of
non-uniform length (:mod:`ilc.walker.trials`). The update takes the shorter of two consecutive
steps, ``L = min(K'_k, K'_{k-1})``, and changes ``u(1..L)`` from ``e(1..L+1)``. The torque
samples after an early impact never act in that step and are left as they are: no error speaks
about them, and a later, longer step will use them again. The next trial starts from the
actual post-impact state (cyclic, eq. 5.34): the impact carries the state error into the next
step.

Also here: the schedules a run can follow (:func:`slope_continuation`, :func:`feedback_fade`)
and the basin of initial torque errors from which learning converges (:func:`torque_basin`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ilc.learn.laws import PDModified
from ilc.sim.hybrid import SimulationOptions, WalkerFell
from ilc.walker.feedback import joint_pd
from ilc.walker.reference import REFERENCE_PD, WalkerReference
from ilc.walker.trials import dims, run_trial
from ilc.walker.walker_law import WalkerLaw

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

# After u and x0, per row: the errors, |u|, the feedback's scale, then the step's effort:
# sum of squared feedback and total torque samples, positive actuator work (J), step length
# (m) and the kinetic energy its impacts took (J).
HISTORY_SCALARS = (
    "rms_state", "rms_input", "torque", "alpha", "feedback_square", "torque_square",
    "positive_work", "step_length", "impact_loss",
)  # fmt: skip


def slope_continuation(start: float, steps: int) -> Callable[[int], float]:
    """Ground slope ``start`` (rad) flattened linearly to 0 over ``steps`` steps, then flat.

    Returns
    -------
    callable
        ``slope(k)``: the slope (rad) of step ``k``.
    """

    def slope(k: int) -> float:
        return start * max(0.0, 1.0 - k / max(steps, 1))

    return slope


def feedback_fade(hold: int, fade: int) -> Callable[[int], float]:
    """Reference PD feedback at full strength for ``hold`` steps, then linearly to zero over
    ``fade`` steps.

    Returns
    -------
    callable
        ``gain(k)`` in ``[0, 1]``: the feedback's scale in step ``k``.
    """

    def gain(k: int) -> float:
        if k < hold:
            return 1.0
        return max(0.0, 1.0 - (k - hold) / max(fade, 1))

    return gain


@dataclass
class PDRun:
    """The history of one :func:`pd_ilc` run (``S`` completed steps, ``M`` samples).

    Attributes
    ----------
    u : ndarray, shape (S, M, n_u)
        The feedforward used in each step.
    x0 : ndarray, shape (S, n_x)
        The post-impact state starting each step.
    rms_state_error, rms_input_error, torque_norm, feedback_gain : ndarray, shape (S,)
        Per step: RMS of ``x* - x`` over the trial's samples, RMS of ``u* - u``, ``|u|`` and the
        feedback's scale.
    feedback_square, torque_square : ndarray, shape (S,)
        Per step: the sums of squared feedback and applied torque samples (N^2 m^2).
    positive_work, step_length, impact_loss : ndarray, shape (S,)
        Per step: the actuators' positive work (J), the step length (m) and the kinetic
        energy the step's impacts took (J).
    energy_lost : dict of str to ndarray, shape (S,)
        Per impact (``knee_strike``, ``heel_strike`` ...), per step: the kinetic energy it
        took (J; 0 in a step where it did not happen).
    fell : bool
        Whether the run ended in a fall.
    fall : ilc.sim.hybrid.Fall or None
        Where, when and why.
    message : str
        Why the run stopped early ("" if it did not).
    diverged : bool
        Whether it stopped because the RMS state error passed the divergence bound.
    """

    u: np.ndarray
    x0: np.ndarray
    rms_state_error: np.ndarray
    rms_input_error: np.ndarray
    torque_norm: np.ndarray
    feedback_gain: np.ndarray
    feedback_square: np.ndarray
    torque_square: np.ndarray
    positive_work: np.ndarray
    step_length: np.ndarray
    impact_loss: np.ndarray
    fell: bool = False
    fall: object | None = None
    message: str = ""
    diverged: bool = False
    energy_lost: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def steps_completed(self) -> int:
        """``S``."""
        return len(self.rms_state_error)

    def feedback_share(self, last: int = 10) -> float:
        """RMS feedback torque over RMS total torque in the ``last`` steps (0 if no torque)."""
        total = float(np.sum(self.torque_square[-last:]))
        return float(np.sqrt(np.sum(self.feedback_square[-last:]) / total)) if total > 0 else 0.0


def impact_names(model: WalkerModel) -> tuple[str, ...]:
    """The model's events (its impacts), in cycle order: one history column each."""
    names = []
    for phase in model.cycle:
        names += [e["name"] for e in phase["events"] if e["name"] not in names]
    return tuple(names)


def history_width(model: WalkerModel, samples: int) -> int:
    """Float64 columns of one history row: ``u`` (``samples * n_u``), ``x0``, the
    :data:`HISTORY_SCALARS` (9; checkpoints written with the 4 of earlier versions are
    refused by their width) and the energy each impact took (:func:`impact_names`)."""
    return samples * model.n_u + model.n_x + len(HISTORY_SCALARS) + len(impact_names(model))


def pd_ilc(
    model: WalkerModel,
    reference: WalkerReference,
    steps: int,
    kp,
    kd,
    params: dict | None = None,
    u_init: np.ndarray | None = None,
    x_init: np.ndarray | None = None,
    feedback: Callable[[int], float] | None = None,
    fb_gains=REFERENCE_PD,
    slope: Callable[[int], float] | None = None,
    divergence_bound: float = 10.0,
    progress: Callable[[int, float, float], None] | None = None,
    state: dict | None = None,
    on_step: Callable[[int, dict], None] | None = None,
    law: WalkerLaw | None = None,
    fb_matrix: np.ndarray | None = None,
    terrain: Callable[[int], float] | None = None,
    rtol: float | None = None,
) -> PDRun:
    """Cyclic ILC over whole steps, through the impacts: eq. 6.4 (modified PD) by default,
    any lifted law with ``law``.

    ``state`` is one dict updated by a single ``dict.update``: at any instant (say, on
    ``KeyboardInterrupt``) it holds the last completed step, ready to checkpoint.

    Parameters
    ----------
    model
        A walker with inputs (``n_q`` joints, ``n_x`` states, ``n_u`` inputs, any phases).
    reference : WalkerReference
        ``M`` samples ``x*``, shape (M + 1, n_x), and ``u*``, shape (M, n_u).
    steps : int
        Steps in total (counting those a resumed ``state`` already holds).
    kp, kd : ndarray, shape (n_u, n_x)
        The gains of eq. 6.4 (unused with ``law``).
    params : dict, optional
        Model parameters (``slope`` defaults to 0).
    u_init : ndarray, shape (M, n_u), optional
        The first feedforward (default zero).
    x_init : ndarray, shape (n_x,), optional
        The first initial state (default ``reference.x0``).
    feedback : callable, optional
        ``feedback(k)`` scales the reference PD feedback around ``x*(i)`` in step ``k``
        (default: none).
    fb_gains : (float, float)
        The feedback's ``(Kp, Kd)`` per actuated joint (:func:`ilc.walker.feedback.joint_pd`).
    slope : callable, optional
        ``slope(k)`` sets the ground slope (rad) of step ``k`` (default: the ``params`` slope).
    divergence_bound : float
        Stop, as diverged, once the RMS state error exceeds it (or is not finite).
    progress : callable, optional
        ``progress(k, rms_state_error, |u|)`` after each step.
    state : dict, optional
        Resumes a run: ``k``, ``x0``, ``u``, ``n_prev`` and ``history`` (>= ``k`` rows of
        :func:`history_width` columns). Updated in place.
    on_step : callable, optional
        ``on_step(k, state)`` after every step.
    law : WalkerLaw or ScheduledLaw, optional
        Any lifted law (:mod:`ilc.walker.walker_law`; a scheduled one follows the feedback's
        scale); default ``PDModified(kp, kd)``.
    fb_matrix : ndarray, shape (n_u, n_x) or (M, n_u, n_x), optional
        The feedback gain itself (a periodic LQR's), instead of ``fb_gains``.
    terrain : callable, optional
        ``terrain(k)``: the foothold height (m) of step ``k`` (rough ground); default flat.
    rtol : float, optional
        Integrate every trial with error control (``atol = rtol``; one compiled call per
        step, :class:`~ilc.sim.steps.SimulationOptions`); default the fixed-step RK4.

    Returns
    -------
    PDRun
        ``S`` completed steps: ``u`` of shape ``(S, M, n_u)``, ``x0`` of shape ``(S, n_x)``
        and per-step errors of shape ``(S,)``. A fall or a divergence ends the run and is
        recorded in it, not raised.

    Raises
    ------
    InputError
        If a gain does not have shape ``(n_u, n_x)``, or a state, input or parameter is invalid.
    """
    params = dict(params or {})
    params.setdefault("slope", 0.0)
    m, n_u, n_x = reference.samples, model.n_u, model.n_x
    if law is None:  # eq. 6.4: a gain law needs only the plant's dimensions
        law = WalkerLaw(PDModified(kp, kd), dims(n_x, n_u, n_x))

    if fb_matrix is not None:
        k_fb = np.asarray(fb_matrix, dtype=float)
    else:
        k_fb = joint_pd(model, fb_gains[0], fb_gains[1], reference)
    options = SimulationOptions(measure_work=True, rtol=rtol)
    impacts = impact_names(model)
    state = _start_state(model, reference, steps, state, x_init, u_init)
    hist, rows = state["history"], state["k"]
    x0, u = np.array(state["x0"], dtype=float), np.array(state["u"], dtype=float)
    fall, message, diverged = None, "", False
    for k in range(state["k"], steps):
        alpha = feedback(k) if feedback else 0.0
        step_params = params if slope is None else dict(params, slope=slope(k))
        try:
            ground = terrain(k) if terrain is not None else 0.0
            trial = run_trial(
                model,
                x0,
                u,
                reference,
                step_params,
                alpha,
                k_fb,
                options,
                step_index=k,
                ground_height=ground,
            )
        except WalkerFell as exc:
            fall = exc.fall
            message = f"the walker fell in step {k}: {exc.fall.reason} at t = {exc.fall.time:.3f} s"
            break
        length = min(trial.length, state["n_prev"])  # the shorter of two consecutive steps
        e = reference.x[: length + 1] - trial.x_samples[: length + 1]
        rms_x = _record_step(hist[k], reference, u, x0, e, alpha, trial, impacts)
        rows = k + 1
        if not math.isfinite(rms_x) or rms_x > divergence_bound:
            message = f"learning diverged in step {k}: RMS state error {rms_x:.3g}"
            diverged = True
            break
        if length >= 2:
            u = u.copy()
            u[:length] = law.at(alpha).update(u[:length], e, trial.x_post - x0)
        x0 = trial.x_post
        state.update(k=k + 1, x0=x0, u=u, n_prev=trial.length)
        if progress:
            progress(k, rms_x, float(np.linalg.norm(u)))
        if on_step:
            on_step(k, state)
    return _pd_run(hist[:rows], rows, m, n_u, n_x, impacts, fall, message, diverged)


def _start_state(model, reference, steps, state, x_init, u_init) -> dict:
    """The loop's state dict (a new one, or ``state`` resumed), its history preallocated for
    ``steps`` rows (the caller checks the memory budget: no per-step Python lists)."""
    m, n_u = reference.samples, model.n_u
    if state is None:
        state = {
            "k": 0,
            "x0": reference.x0 if x_init is None else np.asarray(x_init, float),
            "u": np.zeros((m, n_u)) if u_init is None else np.asarray(u_init, float),
            "n_prev": m,
        }
    rows = state["k"]
    hist = np.empty((max(steps, rows), history_width(model, m)))
    if rows:
        hist[:rows] = np.asarray(state["history"])[:rows]
    state["history"] = hist
    return state


def _record_step(row: np.ndarray, reference, u, x0, e, alpha, trial, impacts) -> float:
    """Write one step's history row (torques, start, :data:`HISTORY_SCALARS`, losses per
    impact) into ``row``, shape ``(history_width,)``; returns the RMS state error."""
    m, n_u = u.shape
    n_x = x0.shape[0]
    rms_x = float(np.sqrt(np.mean(e**2)))
    rms_u = float(np.sqrt(np.mean((reference.u - u) ** 2)))
    row[: m * n_u], row[m * n_u : m * n_u + n_x] = u.ravel(), x0
    step = trial.step
    row[m * n_u + n_x :] = (
        rms_x,
        rms_u,
        float(np.linalg.norm(u)),
        alpha,
        trial.feedback_square,
        float(np.sum(trial.u_applied**2)),
        step.positive_work,
        step.step_length,
        float(sum(event.energy_lost for event in step.events)),
        *(sum(ev.energy_lost for ev in step.events if ev.name == name) for name in impacts),
    )
    return rms_x


def _pd_run(used, rows, m, n_u, n_x, impacts, fall, message, diverged) -> PDRun:
    """The :class:`PDRun` of the first ``rows`` history rows (copies, so that the
    preallocated rows can be freed)."""
    first_impact = m * n_u + n_x + len(HISTORY_SCALARS)
    return PDRun(
        used[:, : m * n_u].reshape(rows, m, n_u).copy(),
        used[:, m * n_u : m * n_u + n_x].copy(),
        *(used[:, m * n_u + n_x + i].copy() for i in range(len(HISTORY_SCALARS))),
        fall is not None,
        fall,
        message,
        diverged,
        {name: used[:, first_impact + i].copy() for i, name in enumerate(impacts)},
    )


def learning_converges(
    model: WalkerModel,
    reference: WalkerReference,
    kp,
    kd,
    fraction: float,
    steps: int = 600,
    tol: float = 1e-8,
    params: dict | None = None,
) -> bool:
    """Does learning from ``(1 - fraction) u*`` (feedforward only, flat ground, from ``x*(1)``)
    reach an RMS state error below ``tol`` within ``steps``, without a fall or divergence?

    ``kp``, ``kd``: shape (n_u, n_x), as in :func:`pd_ilc`.
    """
    run = pd_ilc(model, reference, steps, kp, kd, params, u_init=(1.0 - fraction) * reference.u)
    return bool(not run.fell and not run.message and run.rms_state_error[-1] < tol)


def torque_basin(
    model: WalkerModel,
    reference: WalkerReference,
    kp,
    kd,
    steps: int = 600,
    resolution: float = 1 / 64,
    params: dict | None = None,
) -> float:
    """The largest initial torque error (fraction of ``u*``) from which learning converges.

    By bisection on ``[0, 1]`` to ``resolution``, each point judged by
    :func:`learning_converges` (``kp``, ``kd``: shape (n_u, n_x)).

    Returns
    -------
    float
        A fraction in ``[0, 1]`` (1 if learning converges even from zero torque).
    """
    lo, hi = 0.0, 1.0
    if learning_converges(model, reference, kp, kd, hi, steps, params=params):
        return hi
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if learning_converges(model, reference, kp, kd, mid, steps, params=params):
            lo = mid
        else:
            hi = mid
    return lo
