"""Actuator work over a step: the integral of ``sum_j max(0, u_j w_j)`` with ``w = B(q)^T dq``
(the rates of the inputs' joints), by the trapezoidal rule on the simulator's RK4 states.

The simulator adds each segment as it integrates (``SimulationOptions(measure_work=True)``),
so nothing is recorded: one batched ``input_matrix`` call per segment, or one matrix product
when ``B`` does not depend on ``q`` (every walker declared so far). The error is that of
the trapezoidal rule on the RK4 grid (``h = 1e-3`` s by default): O(h^2) where the power is
smooth, larger where a joint's power changes sign inside an RK4 step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


class PositiveWork:
    """Accumulates the positive and the net work of the inputs over one step (J).

    Parameters
    ----------
    model : WalkerModel
    params : dict
        Model parameters.
    """

    def __init__(self, model: WalkerModel, params: dict):
        self.model, self.params = model, params
        self.positive = 0.0
        self.net = 0.0
        self._b = None  # B itself when it does not depend on q: one matrix product per segment
        if model.input_matrix_constant:
            q = np.zeros(model.n_q)
            self._b = np.asarray(model.input_matrix(q, **params), dtype=float).reshape(
                model.n_q, -1
            )

    def add(self, states: np.ndarray, u: np.ndarray, h: float) -> None:
        """States ``(k, n_x)`` spaced ``h`` apart, under the constant input ``u``."""
        if len(states) < 2:
            return
        nq = self.model.n_q
        if self._b is not None:
            rates = states[:, nq:] @ self._b
        else:
            b = self.model.input_matrix(states[:, :nq], **self.params)
            rates = np.einsum("kij,ki->kj", b.reshape(len(states), nq, -1), states[:, nq:])
        power = rates * u
        self.positive += _trapezoid(np.maximum(power, 0.0).sum(axis=1), h)
        self.net += _trapezoid(power.sum(axis=1), h)

    def add_interval(self, x_a: np.ndarray, x_b: np.ndarray, u: np.ndarray, h: float) -> None:
        """One interval of length ``h`` (the partial RK4 step up to an event)."""
        self.add(np.vstack([x_a, x_b]), u, h)


def _trapezoid(y: np.ndarray, h: float) -> float:
    """The trapezoidal rule on equally spaced ``y`` (``np.trapezoid`` costs 4 us a call)."""
    return float(h * (y.sum() - 0.5 * (y[0] + y[-1])))


def cost_of_transport(
    model: WalkerModel, params: dict, positive_work: float, step_length: float
) -> float:
    """Positive work over ``m g`` times the distance (``nan`` for a step of no length).

    Parameters
    ----------
    model : WalkerModel
    params : dict
        Model parameters (``g``, the masses).
    positive_work : float
        The step's positive work (J).
    step_length : float
        Its length (m).

    Returns
    -------
    float
    """
    if step_length <= 0:
        return float("nan")
    mass = float(np.asarray(model.total_mass(**params)).ravel()[0])
    return positive_work / (mass * model.params(**params)["g"] * step_length)
