"""Walks to draw, cached and shared by the figure tests: a kneed walker that walks, a compass
gait, and a five-link step (RABBIT has no passive gait, so its "step" is a short passive
rollout)."""

import functools
import math

import numpy as np

import generated
from ilc.sim import THESIS_X0
from ilc.sim.hybrid import SimulationOptions, walk
from ilc.sim.steps import EventRecord, Step, WalkResult

KNEED = {"slope": -0.0504}
COMPASS = {"slope": math.radians(-3.0)}
FIVE_LINK = {"slope": 0.0}
FIVE_LINK_X0 = [0.3, 0.05, -0.2, -0.6, 0.3, -1.2, 0.5, 0.3, 1.0, -0.5]
RECORD = SimulationOptions(record_trajectory=True)


@functools.cache
def kneed_walk():
    m = generated.get("kneed_walker")
    gait = walk(m, m.default_state, 2, params=KNEED, options=RECORD)
    assert gait.fall is None and len(gait.steps) == 2
    return m, gait, KNEED


@functools.cache
def compass_walk():
    m = generated.get("compass_gait")
    return m, walk(m, THESIS_X0, 3, params=COMPASS, options=RECORD), COMPASS


@functools.cache
def five_link_walk():
    """One hand-built step: 0.25 s of passive motion from ``FIVE_LINK_X0`` (before the fall),
    closed by the heel-strike map."""
    m = generated.get("five_link")
    h, n = 1e-3, 250
    x = m.rollout(np.array(FIVE_LINK_X0), np.zeros(m.n_u), h, n, **FIVE_LINK)
    t = h * np.arange(n + 1)
    pre, post = x[-1], m.impact(x[-1], **FIVE_LINK)
    event = EventRecord.of(m, "heel_strike", t[-1], pre, post, FIVE_LINK)
    step = Step(
        index=0,
        x_start=x[0],
        x_pre=pre,
        x_post=post,
        t_impact=float(t[-1]),
        step_length=float(m.swing_foot(pre[: m.n_q], **FIVE_LINK)[0]),
        kinetic_pre=event.kinetic_pre,
        kinetic_post=event.kinetic_post,
        potential=event.potential,
        inputs=np.zeros(m.n_u),
        t=t,
        x=x,
        events=(event,),
    )
    return m, WalkResult(steps=[step], steps_completed=1), FIVE_LINK
