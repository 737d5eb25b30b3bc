"""Initial guesses for the gait NLP: a simulated step, or an interpolation of configurations.

A guess is one dict per phase in cycle order (:func:`ilc.gait.collocation.cycle_order`) with
the knot states ``X`` (``n_x x (N + 1)``), midpoints ``Xm`` (``n_x x N``), torques ``U``
(``n_u x N``) and the phase duration ``T``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError
from ilc.gait.collocation import cycle_order
from ilc.sim.hybrid import SimulationOptions, simulate_step

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


def _resample(t: np.ndarray, x: np.ndarray, times: np.ndarray) -> np.ndarray:
    return np.array([np.interp(times, t, x[:, i]) for i in range(x.shape[1])])


def from_step(model: WalkerModel, step, intervals: int) -> list[dict[str, np.ndarray]]:
    """The guess of a recorded step (``Step.t``, ``Step.x`` and its ``events``)."""
    if step.t is None:
        raise InputError("the guess step needs a recorded trajectory (record_trajectory=True)")
    order = cycle_order(model)
    if [e.name for e in step.events] != [ph["events"][0]["name"] for ph in order]:
        raise InputError("the guess step does not visit the phases of the model's cycle")
    out, start = [], 0.0
    t, x = np.asarray(step.t), np.asarray(step.x)
    for event in step.events:
        end = event.time
        # The record holds each intermediate event twice (before, after): keep this phase's side.
        inside = (t >= start) & (t <= end)
        ti, xi = t[inside], x[inside]
        if start > 0:  # drop the pre-event state recorded at the phase's start time
            keep = np.ones(len(ti), bool)
            keep[np.flatnonzero(ti == start)[:-1]] = False
            ti, xi = ti[keep], xi[keep]
        if ti[-1] == end and len(ti) > 1 and end != step.t_impact:
            first = np.flatnonzero(ti == end)[0]  # the pre-event state, not the post
            ti, xi = ti[: first + 1], xi[: first + 1]
        knots = np.linspace(start, end, intervals + 1)
        mids = (knots[:-1] + knots[1:]) / 2
        u = np.zeros((model.n_u, intervals))
        if len(step.inputs) == 1:
            u[:] = np.asarray(step.inputs[0])[:, None]
        out.append(
            {
                "X": _resample(ti, xi, knots),
                "Xm": _resample(ti, xi, mids),
                "U": u,
                "T": end - start,
            }
        )
        start = end
    return out


def passive_guess(model: WalkerModel, params, intervals: int, state) -> list[dict[str, np.ndarray]]:
    """Simulate one passive step from ``state`` and resample it (see :func:`from_step`)."""
    step = simulate_step(
        model, state, params=params, options=SimulationOptions(record_trajectory=True)
    )
    return from_step(model, step, intervals)


def interpolated_guess(
    model: WalkerModel, q_start: np.ndarray, period: float, intervals: int
) -> list[dict[str, np.ndarray]]:
    """Configurations interpolated linearly over the step, from ``q_start`` (just after the
    heel strike) to the same configuration in the old labels (just before the next one).

    The heel strike relabels ``q+ = R q-``; the end configuration is ``R^-1 q_start``. The
    velocity is the constant rate between them; phases share the period equally.
    """
    order = cycle_order(model)
    relabel = np.asarray(_heel_relabel(model))
    q_end = np.linalg.solve(relabel, q_start)
    n_phase = len(order)
    out = []
    for j in range(n_phase):
        s_knots = (j + np.linspace(0.0, 1.0, intervals + 1)) / n_phase
        s_mids = (s_knots[:-1] + s_knots[1:]) / 2
        rate = (q_end - q_start) / period

        def states(s, rate=rate):
            q = q_start[:, None] + np.outer(q_end - q_start, s)
            return np.vstack([q, np.repeat(rate[:, None], len(s), axis=1)])

        out.append(
            {
                "X": states(s_knots),
                "Xm": states(s_mids),
                "U": np.zeros((model.n_u, intervals)),
                "T": period / n_phase,
            }
        )
    return out


def _heel_relabel(model: WalkerModel) -> np.ndarray:
    """``R`` of the heel strike, read from ``impact`` on a state at rest: ``q+ = R q-``."""
    n = model.n_q
    cols = [model.impact(np.concatenate([e, np.zeros(n)]))[:n] for e in np.eye(n)]
    return np.array(cols).T


def standing_start(model: WalkerModel, params, step_length: float) -> np.ndarray:
    """A post-impact configuration with the feet ``step_length`` apart on the ground: the
    least-squares-smallest change of the upright equilibrium that puts the swing foot there
    (damped Gauss-Newton on the generated ``swing_foot``; coordinates locked at the heel
    strike stay at their values), then relabelled by the heel strike."""
    n = model.n_q
    heel = next(ph for ph in model.cycle if any(e["name"] == "heel_strike" for e in ph["events"]))
    free = [i for i, c in enumerate(model.coordinates) if c not in heel["locks"]]
    q = np.zeros(n)
    q[0] = -params.get("slope", 0.0)
    target = np.array([step_length, 0.0])
    q[0] -= 0.2  # the hip ahead of the stance foot: a step, not a standstill
    for _ in range(200):
        foot = model.swing_foot(q, **params)
        res = foot - target
        if np.max(np.abs(res)) < 1e-12:
            break
        jac = np.empty((2, n))
        for i in range(n):
            e = np.zeros(n)
            e[i] = 1e-7
            jac[:, i] = (model.swing_foot(q + e, **params) - foot) / 1e-7
        j = jac[:, free]  # damped least squares: legs together is a singular configuration
        q[free] -= j.T @ np.linalg.solve(j @ j.T + 1e-3 * np.eye(2), res)
    else:
        raise InputError(f"no configuration with the feet {step_length} m apart")
    relabel = _heel_relabel(model)
    return relabel @ q
