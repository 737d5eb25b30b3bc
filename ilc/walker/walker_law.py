"""Any lifted update law on a walker: its per-length matrices, its update and its operator.

A walking trial ``k`` starts where the last one ended, ``x0(k)``, and after it the next start
``x0(k+1)`` is already measured. The lifted laws of :mod:`ilc.learn.laws` update the torque
samples from the trial's errors, ``U' = R U + G e``; on a walker they run unchanged (``d``,
``pd``, ``pdm`` = eq. 6.4, ``pi``, ``q-filter`` ...). The norm-optimal law needs a lifted
plant, and on a cyclic walker two are meaningful:

* ``plant="trial"``: the trial's own response ``H = dX/dU`` from its start state, with the
  known next start state compensated: ``U' = U + G (e - S_x (x0(k+1) - x0(k)))`` is the
  minimiser of ``|e(k+1)|_Q^2 + |U' - U|_R^2`` for the predicted error of the next trial;
* ``plant="cyclic"``: the response to a change of ``U`` kept for every later step,
  ``H = S_u + S_x (I - P_x)^-1 P_u`` (the start state settles to its new fixed point), for a
  walker whose feedback makes the step map contract but whose trial-to-trial coupling is
  strong (RABBIT).

:func:`design_norm_optimal` picks the plant and the weight ``R`` that minimise the worst
predicted rate over the mass variants.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ilc.core.spectra import spectral_radius
from ilc.errors import InputError
from ilc.learn.laws import LiftedLaw, NormOptimal, UpdateLaw
from ilc.walker.lifted_step import LiftedStep

PLANTS = ("trial", "cyclic")
DEAD_INPUT_RTOL = 1e-6  # a torque sample acting less than this (relative) acts nowhere


class _CyclicPlant:
    """The plant of ``plant="cyclic"``: ``lifted_h`` from the settled response."""

    def __init__(self, step: LiftedStep):
        n = step.n
        px, pu = step.post[:, :n], step.post[:, n:]
        self.n, self.p, self.q = step.n, step.p, step.q
        self._h = step.s_u + step.s_x @ np.linalg.solve(np.eye(n) - px, pu)

    def lifted_h(self, m: int) -> np.ndarray:
        return self._h[self.n : (m + 1) * self.n, : m * self.p]


@dataclass
class WalkerLaw:
    """A lifted law applied to walking trials of any length ``L <= M``.

    Attributes
    ----------
    law : ilc.learn.laws.UpdateLaw
        The law.
    step : LiftedStep
        The reference step's responses (with the feedback the run starts with); a gain law
        that is only applied (not analysed) needs only its dimensions ``n``, ``p``, ``q``.
    plant : {"trial", "cyclic"}
        The norm-optimal law's lifted plant (see the module docstring); others ignore it.
    """

    law: UpdateLaw
    step: LiftedStep
    plant: str = "trial"
    _cache: dict[int, LiftedLaw] = field(default_factory=dict, repr=False)

    def __post_init__(self):
        if self.plant not in PLANTS:
            raise InputError(f"unknown plant {self.plant!r}; choose one of {', '.join(PLANTS)}")

    @property
    def compensates_start(self) -> bool:
        """Whether the update subtracts the next start state's predicted effect."""
        return getattr(self.law, "needs_plant_response", False) and self.plant == "trial"

    def at(self, scale: float) -> WalkerLaw:
        """The law acting under the feedback scale ``scale``: itself (see
        :class:`ScheduledLaw`)."""
        return self

    def lifted(self, length: int) -> LiftedLaw:
        """The law's matrices for a trial of ``length`` samples (at least 2)."""
        length = max(int(length), 2)
        if length not in self._cache:
            plant = self.step if self.plant == "trial" else _CyclicPlant(self.step)
            self._cache[length] = self.law.lifted(plant, length)
        return self._cache[length]

    def update(self, u: np.ndarray, e: np.ndarray, start_change: np.ndarray) -> np.ndarray:
        """The next feedforward of a trial of ``L`` samples.

        Parameters
        ----------
        u : ndarray, shape (L, n_u)
        e : ndarray, shape (L + 1, n_x)
            ``x* - x`` at the samples ``0..L``.
        start_change : ndarray, shape (n_x,)
            ``x0(k+1) - x0(k)``.

        Returns
        -------
        ndarray, shape (L, n_u)
        """
        length = u.shape[0]
        e = e.ravel()
        if self.compensates_start:
            e = e - self.step.s_x[: e.size] @ start_change
        return self.lifted(length).update(u.ravel(), e).reshape(u.shape)

    def rate(self, step: LiftedStep = None) -> float:
        """The predicted per-step rate: :func:`learning_rate` of :meth:`operator`."""
        step = step or self.step
        return learning_rate(self.operator(step), step, self.lifted(step.samples).retain)

    def operator(self, step: LiftedStep = None) -> np.ndarray:
        """The learning operator on ``[x0; U]`` about the reference (``step``: another
        model's responses, for robustness; default the law's own)."""
        step = step or self.step
        n = step.n
        lifted = self.lifted(step.samples)  # built on the nominal step, whatever ``step``
        g, r = lifted.gain, lifted.retain
        px, pu = step.post[:, :n], step.post[:, n:]
        if self.compensates_start:
            # U' = U + G (X* - X(x0, U) - S0 (x0' - x0)), S0 the law's own (nominal) S_x
            s0 = self.step.s_x
            bottom = np.hstack([-g @ (step.s_x - s0 + s0 @ px), r - g @ (step.s_u + s0 @ pu)])
        else:
            bottom = np.hstack([-g @ step.s_x, r - g @ step.s_u])
        return np.vstack([step.post, bottom])


def live_inputs(step: LiftedStep, rtol: float = DEAD_INPUT_RTOL) -> np.ndarray:
    """Which of the ``M n_u`` torque samples act at all: their response (post-impact and
    sample states) is above ``rtol`` of the largest, shape (M n_u,) of bool."""
    response = np.linalg.norm(np.vstack([step.post[:, step.n :], step.s_u]), axis=0)
    return response > rtol * response.max()


def learning_rate(op: np.ndarray, step: LiftedStep, retain: np.ndarray = None) -> float:
    """The operator's spectral radius over the torque samples that act.

    A torque sample that acts nowhere (a knee torque while the knee is locked: its column of
    the lifted step is zero, or a few 1e-8 of the largest) neither learns nor grows, so its
    eigenvalue 1 (``R = I``) is not a learning rate: the operator is restricted to the start
    state and the live samples (:func:`live_inputs`). Where the law's ``retain`` matrix
    couples dead samples into live ones (a Q-filter's ``R = Q``) the restriction would be
    wrong, and the whole operator's radius is returned.
    """
    live = live_inputs(step)
    keep = np.concatenate([np.ones(step.n, dtype=bool), live])
    if keep.all():
        return spectral_radius(op)
    # Exact only when the law's R does not carry dead samples into live ones (R = I): a
    # Q-filter's R = Q couples them, and then the whole operator's radius is the rate.
    if retain is not None and np.any(retain[np.ix_(live, ~live)] != 0):
        return spectral_radius(op)
    return spectral_radius(op[np.ix_(keep, keep)])


def design_norm_optimal(
    steps: Sequence[LiftedStep],
    q_weight: float = 1.0,
    r_weights: Sequence[float] = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1),
    bases: Sequence[LiftedStep] = (),
    law_class: type = NormOptimal,
):
    """The norm-optimal plant, ``R`` and base step with the smallest worst rate over ``steps``.

    ``steps[0]`` is the nominal model's lifted step; the others are the variants the law must
    also tolerate (masses, feedback scales). The law's lifted plant is built on ``steps[0]``
    or on one of ``bases`` (say, the nominal model under the last feedback scale of a fading
    schedule), whichever predicts the smallest worst rate. ``law_class`` is the law, built
    by its ``from_options`` from the weights ``q_weight`` and ``r_weight`` (a
    ``"lifted-plant"`` law of :mod:`ilc.learn.law_registry`).

    Returns
    -------
    law : WalkerLaw
    worst : float
        The largest :func:`learning_rate` over the variants.
    nominal : float
        The nominal model's rate.
    """
    best = None
    for base in [steps[0], *bases]:
        for plant in PLANTS:
            for r in r_weights:
                weights = {"q_weight": q_weight, "r_weight": r}
                law = WalkerLaw(law_class.from_options(weights), base, plant)
                rates = [law.rate(s) for s in steps]
                if best is None or max(rates) < best[1]:
                    best = (law, max(rates), rates[0])
    return best


@dataclass
class ScheduledLaw:
    """Laws designed at several feedback scales; the one designed nearest the current scale
    acts (gain scheduling along a fading feedback, whose plant changes with the scale).

    Attributes
    ----------
    scales : tuple of float
        The scales the laws were designed at.
    laws : tuple of WalkerLaw
        One per scale.
    """

    scales: tuple
    laws: tuple

    def at(self, scale: float) -> WalkerLaw:
        """The law designed nearest ``scale``."""
        return self.laws[int(np.argmin(np.abs(np.asarray(self.scales) - scale)))]

    @property
    def step(self) -> LiftedStep:
        """The first law's reference step."""
        return self.laws[0].step

    def operator(self, step: LiftedStep = None) -> np.ndarray:
        """The first law's operator (the run's start)."""
        return self.laws[0].operator(step)

    def rate(self, step: LiftedStep = None) -> float:
        """The first law's predicted per-step rate (the run's start)."""
        return self.laws[0].rate(step)
