"""The walker's lifted step: how one learning trial's sample states and post-impact state
respond to its start state and torque samples, for any walker, from compiled sensitivities.

One reference step (``M`` ZOH samples of ``Ts``, any number of phases) is simulated once with
sensitivities (:func:`ilc.sim.hybrid.simulate_step`): the sample states ``x(1..M-1)`` come
from the chain at each sample boundary (through every intermediate event, with its saltation
matrix), the missing sample ``x(M)`` from one more sample of the last phase's dynamics, and the
post-impact state through the heel strike. With a feedback ``u = u_ff + a K (x* - x)`` the
responses are the closed loop's: the lifted plant the learned feedforward ``u_ff`` sees.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.sim.hybrid import SimulationOptions, simulate_step
from ilc.walker.reference import WalkerReference
from ilc.walker.trials import continue_sample, gain_at, trial_input

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

DEFAULT_OPTIONS = SimulationOptions()  # frozen: one shared default


@dataclass
class LiftedStep:
    """The responses of one reference step (``n`` states, ``p`` inputs, ``M`` samples).

    Attributes
    ----------
    post : ndarray, shape (n, n + M p)
        ``[P_x, P_u]``: the post-impact state's derivatives by ``x0`` and ``u_ff(1..M)``.
    s_x : ndarray, shape ((M + 1) n, n)
        The sample states' ``x(0..M)`` derivatives by ``x0``.
    s_u : ndarray, shape ((M + 1) n, M p)
        Their derivatives by ``u_ff(1..M)`` (causal: block ``(i, j)`` is zero for ``j >= i``).
    local_a, local_b : ndarray, shapes (K, n, n) and (K, n, p)
        Each of the ``K`` samples started before the heel strike (``K = M`` for the reference
        model): its own map ``x(k+1) = A_k x(k) + B_k u(k)`` (closed loop when the step had
        feedback); the last one's ``x(K)`` is the post-impact state starting the next step.
    """

    post: np.ndarray
    s_x: np.ndarray
    s_u: np.ndarray
    local_a: np.ndarray = None
    local_b: np.ndarray = None

    @property
    def n(self) -> int:
        """The number of states ``n_x``."""
        return self.s_x.shape[1]

    @property
    def p(self) -> int:
        """The number of inputs ``n_u``."""
        return self.s_u.shape[1] // (self.s_x.shape[0] // self.n - 1)

    @property
    def q(self) -> int:
        """Outputs: the whole state is measured."""
        return self.n

    @property
    def samples(self) -> int:
        """``M``, the torque samples per step."""
        return self.s_x.shape[0] // self.n - 1

    def lifted_h(self, m: int) -> np.ndarray:
        """``H`` of eq. 2.8 for the first ``m`` samples: ``x(1..m)`` by ``u(1..m)``, shape
        ``(m n, m p)`` (what :class:`ilc.learn.laws.NormOptimal` inverts)."""
        n, p = self.n, self.p
        return self.s_u[n : (m + 1) * n, : m * p]

    def markov(self) -> np.ndarray:
        """The mean one-sample response ``d x(i+1) / d u(i)`` over the step, shape (n, p)."""
        n, p, m = self.n, self.p, self.samples
        return np.mean(
            [self.s_u[(i + 1) * n : (i + 2) * n, i * p : (i + 1) * p] for i in range(m)], axis=0
        )


def lifted_step(
    model: WalkerModel,
    reference: WalkerReference,
    params: dict | None = None,
    feedback_gain: float = 0.0,
    k_fb: np.ndarray | None = None,
    options: SimulationOptions = DEFAULT_OPTIONS,
) -> LiftedStep:
    """The responses of the reference step, from one compiled simulation with sensitivities.

    Sampled inputs only (no impulse): the torque samples are indexed by their position.

    Parameters
    ----------
    model
        A walker with inputs.
    reference : WalkerReference
        ``M`` samples; its step has exactly ``M`` samples before the heel strike.
    params : dict, optional
        Model parameters (the slope is set to 0 unless given).
    feedback_gain : float
        The feedback's scale ``a`` (0: feedforward only).
    k_fb : ndarray, shape (p, n) or (M, p, n), optional
        The feedback gain ``K`` (or one per sample).
    options : SimulationOptions
        Integration options (as the learning trials use them).

    Returns
    -------
    LiftedStep

    Raises
    ------
    WalkerFell
        If the reference step falls under these parameters.
    """
    params = dict({"slope": 0.0}, **(params or {}))
    m, ts = reference.samples, reference.sample_time
    n, p = model.n_x, model.n_u
    u_ff = np.asarray(reference.u, dtype=float)
    seen = []  # the sample states of this step (another model's differ from the reference's)
    step = simulate_step(
        model,
        reference.x0,
        trial_input(u_ff, reference, feedback_gain, k_fb, seen),
        params,
        options,
        sensitivities=True,
    )
    sens = step.sensitivity
    p_u = np.zeros((n, m * p))
    for j, block in enumerate(sens.post_u):
        j = min(j, m - 1)  # a sample past M Ts holds the last torque: the same input
        p_u[:, j * p : (j + 1) * p] += block
    s_x = np.zeros(((m + 1) * n, n))
    s_u = np.zeros(((m + 1) * n, m * p))
    s_x[:n] = np.eye(n)
    k_seen = len(step.inputs)
    rows = min(len(sens.sample_x0), m)
    for k in range(rows):
        s_x[(k + 1) * n : (k + 2) * n] = sens.sample_x0[k]
        for j, block in enumerate(sens.sample_u[k]):
            j = min(j, m - 1)
            s_u[(k + 1) * n : (k + 2) * n, j * p : (j + 1) * p] += block
    if rows < m:  # the missing sample x(M): one more sample of the last phase's dynamics
        k = k_seen - 1
        x_k, u_k = seen[k], step.inputs[k]
        _, a, b = continue_sample(model, step, k, x_k, u_k, ts, options.h, params, sens=True)
        dx = s_x[k * n : (k + 1) * n]
        du = s_u[k * n : (k + 1) * n]
        a_cl = a - feedback_gain * b @ gain_at(np.asarray(k_fb, float), k) if feedback_gain else a
        s_x[(k + 1) * n : (k + 2) * n] = a_cl @ dx
        s_u[(k + 1) * n : (k + 2) * n] = a_cl @ du
        s_u[(k + 1) * n : (k + 2) * n, k * p : (k + 1) * p] += b
    return LiftedStep(
        np.hstack([sens.post_x0, p_u]), s_x, s_u, np.array(sens.local_x), np.array(sens.local_u)
    )
