"""What every RK4-simulated step shares, one-phase or multi-phase: its input samples, the
impulse at its start, the RK4 grid of a segment and the recorded trajectory.

A step is integrated sample by sample: the input of sample ``k`` is asked for at the
sample's start (:func:`input_sample`), held, and integrated on an even RK4 grid that fits the
sample (:func:`segment_grid`). The trajectory, when recorded, is gathered in pieces and joined
once at the end (:class:`TrajectoryRecorder`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.validation import finite_vector

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.sim.inputs import StepInput
    from ilc.sim.sensitivity import SampleChain


def input_sample(
    model: WalkerModel,
    step_input: StepInput,
    k: int,
    t: float,
    x: np.ndarray,
    jacobian: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Sample ``k`` of ``step_input``, from the state ``x`` at its start ``t``, checked.

    Parameters
    ----------
    model : WalkerModel
    step_input : StepInput
    k : int
        The sample's index in the step.
    t : float
        Its start (s since the start of the step).
    x : ndarray, shape (n_x,)
        The state there.
    jacobian : bool
        Also ``d u / d x`` (sensitivities of a feedback input).

    Returns
    -------
    u : ndarray, shape (n_u,)
    du_dx : ndarray, shape (n_u, n_x), or None
        ``None`` without ``jacobian`` or for an input that does not depend on ``x``.
    """
    u = finite_vector(step_input.sample(k, t, x), model.input_names, f"input sample {k}")
    return u, step_input.sample_jacobian(k, t, x) if jacobian else None


def sample_key(step_input: StepInput, sample_time: float | None, k: int) -> int:
    """The key of sample ``k``'s input sensitivity: ``k`` for sampled inputs (a sample time
    or breakpoints), 0 for one input held over the whole step."""
    if sample_time is not None or getattr(step_input, "breakpoints", None) is not None:
        return k
    return 0


def apply_impulse(
    model: WalkerModel,
    x: np.ndarray,
    step_input: StepInput,
    params: dict,
    chain: SampleChain | None,
) -> np.ndarray:
    """The state after the step input's impulse at the start of the step (``x`` without one).

    Parameters
    ----------
    model : WalkerModel
    x : ndarray, shape (n_x,)
        The state at the start of the step.
    step_input : StepInput
    params : dict
        Model parameters.
    chain : SampleChain or None
        With sensitivities: starts from the impulse's Jacobians (the impulse is sample -1).

    Returns
    -------
    ndarray, shape (n_x,)
    """
    tau = step_input.impulse()
    if tau is None:
        return x
    tau = finite_vector(tau, model.input_names, "impulse")
    x, jx, ju = model.velocity_impulse(x, tau, **params)
    if chain is not None:
        chain.phi = jx
        chain.gam[-1] = ju  # the impulse is sample -1
    return x


def segment_grid(span: float, h: float) -> tuple[int, float]:
    """``(n, span / n)``: the fewest even RK4 steps of at most ``h`` (to 1e-9) over ``span``."""
    n = max(1, int(math.ceil(span / h - 1e-9)))
    return n, span / n


class TrajectoryRecorder:
    """The times and states of a step (``SimulationOptions.record_trajectory``), in pieces.

    Parameters
    ----------
    on : bool
        Record; when false every method does nothing and :meth:`result` is ``(None, None)``.
    x : ndarray, shape (n_x,)
        The state at ``t = 0``.
    """

    def __init__(self, on: bool, x: np.ndarray):
        self.on = on
        self._t: list[np.ndarray] = [np.array([0.0])]
        self._x: list[np.ndarray] = [x[None, :]]

    def segment(self, t: float, hh: float, traj: np.ndarray, n: int) -> None:
        """The first ``n`` RK4 steps of ``traj`` (shape ``(>= n + 1, n_x)``, spaced ``hh``
        from ``t``), without its first state (recorded already)."""
        if self.on:
            self._t.append(t + hh * np.arange(1, n + 1))
            self._x.append(traj[1 : n + 1])

    def point(self, t: float, x: np.ndarray) -> None:
        """One state ``x`` (shape ``(n_x,)``) at ``t``: either side of an event."""
        if self.on:
            self._t.append(np.array([t]))
            self._x.append(x[None, :])

    def result(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """``(t, x)`` of shapes ``(N,)`` and ``(N, n_x)``, or ``(None, None)`` when off."""
        if not self.on:
            return None, None
        return np.concatenate(self._t), np.vstack(self._x)
