"""Poincare analysis of walking: the step-to-step map, its fixed points and their multipliers.

The section is the post-impact state. The map's Jacobian comes from sensitivities chained
through the compiled rollout, with the event-time (saltation) correction and the Jacobian of
the impact map (:class:`ilc.sim.hybrid.StepSensitivity`); tests check it against central finite
differences of the map. Because every post-impact state lies on the impact surface, one
multiplier is always (numerically) zero.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.sim.hybrid import SimulationOptions, Step, WalkerFell, check_state, simulate_step
from ilc.sim.inputs import StepInput
from ilc.sim.steps import DEFAULT_OPTIONS

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


class NoGaitError(RuntimeError):
    """Newton found no periodic gait (the walker fell, or the iteration did not converge)."""


class NonFiniteStepMap(NoGaitError):
    """The step map or its Jacobian is not finite at these parameters: the input cannot
    work (not a gait that happens not to exist)."""


def step_map(
    model: WalkerModel,
    x,
    step_input: StepInput | None = None,
    params: dict | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
    jacobian: bool = False,
):
    """``P(x)``: the next post-impact state; with ``jacobian=True`` also ``dP/dx``.

    Parameters
    ----------
    model : WalkerModel
        With ``n_x`` states.
    x : array_like, shape (n_x,)
        A post-impact state.
    step_input, params, options
        As for :func:`ilc.sim.hybrid.simulate_step`.
    jacobian : bool, optional
        Also return the event-corrected Jacobian.

    Returns
    -------
    x_next : ndarray, shape (n_x,)
        The post-impact state after one step.
    jacobian : ndarray, shape (n_x, n_x)
        ``dP/dx`` at ``x`` (only with ``jacobian=True``).

    Raises
    ------
    WalkerFell
        If the walker falls during the step.
    InputError
        On bad input.
    """
    step = simulate_step(model, x, step_input, params, options, sensitivities=jacobian)
    return (step.x_post, step.sensitivity.post_x0) if jacobian else step.x_post


@dataclass
class FixedPoint:
    """A periodic gait: a fixed point ``x = P(x)`` of the step map, with its multipliers.

    Attributes
    ----------
    state : ndarray, shape (n_x,)
        The post-impact state of the gait.
    period : float
        The step's duration (time to heel strike) in seconds.
    step_length : float
        The step length at heel strike (m), as :attr:`Step.step_length`.
    residual : float
        ``||P(x) - x||_inf`` at ``state``.
    jacobian : ndarray, shape (n_x, n_x)
        ``dP/dx`` at ``state``.
    multipliers : ndarray, shape (n_x,)
        The Jacobian's eigenvalues (complex) by decreasing modulus; one is always about zero.
    iterations : int
        Newton iterations taken.
    step : Step
        The periodic step itself, with its sensitivities.
    """

    state: np.ndarray
    period: float
    step_length: float
    residual: float
    jacobian: np.ndarray
    multipliers: np.ndarray
    iterations: int
    step: Step

    @property
    def stable(self) -> bool:
        """Whether every multiplier lies inside the unit circle."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def spectral_radius(self) -> float:
        """The largest multiplier's modulus."""
        return float(np.max(np.abs(self.multipliers)))


def multipliers_of(jacobian: np.ndarray) -> np.ndarray:
    """Eigenvalues sorted by decreasing modulus."""
    eig = np.linalg.eigvals(jacobian)
    return eig[np.argsort(-np.abs(eig), kind="stable")]


def _check_finite(state: np.ndarray, jacobian: np.ndarray, where: str) -> None:
    """Refuse a step map or Jacobian that is not finite (parameters such as ``m=1e-300``
    overflow the dynamics): :class:`NoGaitError` naming the parameters, not a ``LinAlgError``
    later."""
    if not (np.all(np.isfinite(state)) and np.all(np.isfinite(jacobian))):
        raise NonFiniteStepMap(
            f"the step map is not finite at these parameters ({where}): no gait can be computed"
        )


def fixed_point(
    model: WalkerModel,
    guess,
    step_input: StepInput | None = None,
    params: dict | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
    tol: float = 1e-10,
    max_iter: int = 60,
    max_newton_step: float = 0.05,
) -> FixedPoint:
    """Newton's method on ``P(x) - x``, globalised for far guesses.

    Newton steps are capped at ``max_newton_step`` (max-norm) and accepted at the largest
    fraction ``1, 1/2, ..., 1/16`` that lowers the residual
    without a fall; when none does, one step of the map itself is taken instead (this
    contracts towards a stable gait, and is how a far guess reaches Newton's basin).
    Converged when ``||P(x) - x||_inf <= tol``; otherwise raises :class:`NoGaitError`.

    Parameters
    ----------
    model : WalkerModel
        With ``n_x`` states.
    guess : array_like, shape (n_x,)
        The initial post-impact state.
    step_input, params, options
        As for :func:`ilc.sim.hybrid.simulate_step` (the same input every step).
    tol : float, optional
        The residual at which Newton stops.
    max_iter : int, optional
        The most Newton iterations.
    max_newton_step : float, optional
        The largest Newton step (max-norm).

    Returns
    -------
    FixedPoint

    Raises
    ------
    NoGaitError
        If the walker falls from the guess, Newton does not converge in ``max_iter``, or the
        step map or its Jacobian is not finite at these parameters.
    InputError
        On bad input.
    """
    x = check_state(model, guess, "guess")
    params = dict(params or {})
    where = ", ".join(f"{k}={v:g}" for k, v in params.items()) or "default parameters"

    def evaluate(state):
        p, j = step_map(model, state, step_input, params, options, jacobian=True)
        _check_finite(p, j, where)
        return p, j, float(np.max(np.abs(p - state)))

    try:
        px, jac, err = evaluate(x)
    except WalkerFell as exc:
        raise NoGaitError(
            f"no periodic gait near the guess ({where}): the walker {exc.fall}"
        ) from None
    it = 0
    while err > tol:
        if it == max_iter:
            raise NoGaitError(
                f"no periodic gait found near the guess ({where}): "
                f"Newton's method did not converge "
                f"in {max_iter} iterations (residual {err:.2e})"
            )
        it += 1
        try:
            dx = np.linalg.solve(jac - np.eye(model.n_x), x - px)
            dx *= min(1.0, max_newton_step / np.max(np.abs(dx)))  # trust region
        except np.linalg.LinAlgError:
            dx = None
        accepted = False
        for lam in (1.0, 0.5, 0.25, 0.125, 0.0625) if dx is not None else ():
            try:
                trial = evaluate(x + lam * dx)
            except (WalkerFell, NoGaitError):
                continue
            if trial[2] < err:
                x, (px, jac, err), accepted = x + lam * dx, trial, True
                break
        if not accepted:
            try:
                x, (px, jac, err) = px, evaluate(px)
            except WalkerFell as exc:
                raise NoGaitError(
                    f"no periodic gait near the guess ({where}): the walker {exc.fall}"
                ) from None
    step = simulate_step(model, x, step_input, params, options, sensitivities=True)
    _check_finite(step.x_post, step.sensitivity.post_x0, where)
    return FixedPoint(
        x,
        step.t_impact,
        step.step_length,
        float(np.max(np.abs(step.x_post - x))),
        step.sensitivity.post_x0,
        multipliers_of(step.sensitivity.post_x0),
        it,
        step,
    )
