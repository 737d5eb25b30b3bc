"""Actuator work per step: the energy balance of a periodic actuated gait, and against the gait
optimiser's own quadrature."""

import numpy as np
import pytest
from conftest import model

from ilc.gait import GaitTargets, optimise_gait
from ilc.sim.energy import cost_of_transport
from ilc.sim.hybrid import SimulationOptions, simulate_step, walk
from ilc.sim.inputs import ZeroOrderHold
from ilc.sim.terrain import RoughGround

cg, kw = model("compass_gait"), model("kneed_walker")
MEASURE = SimulationOptions(measure_work=True)


@pytest.mark.parametrize(
    "walker,targets",
    [
        (cg, GaitTargets(period=0.7, step_length=0.5)),
        (kw, GaitTargets(period=0.6, step_length=0.4)),
    ],
    ids=["compass_gait", "kneed_walker"],
)
def test_on_flat_ground_the_inputs_pay_for_the_impacts(walker, targets):
    """Periodic and flat: the net work of the inputs equals the energy the impacts take."""
    gait = optimise_gait(walker, {"slope": 0.0}, targets)
    step = simulate_step(walker, gait.x0, gait.step_input(), gait.params, MEASURE)
    lost = sum(e.energy_lost for e in step.events)
    assert step.net_work == pytest.approx(lost, rel=1e-4)
    assert step.positive_work >= step.net_work > 0
    cot = cost_of_transport(walker, gait.params, step.positive_work, step.step_length)
    assert cot == pytest.approx(gait.cost_of_transport, rel=2e-3)  # two quadratures


def test_a_passive_step_does_no_work_and_measuring_changes_nothing():
    x0 = np.array([0.2, -0.4, -0.8, 2.1])
    plain = simulate_step(cg, x0)
    measured = simulate_step(cg, x0, options=MEASURE)
    assert measured.positive_work == 0.0 and measured.net_work == 0.0
    assert plain.positive_work is None
    np.testing.assert_array_equal(plain.x_post, measured.x_post)


def _same_walk(a, b):
    """Two walks whose states, times, events and step records agree bit for bit (the work
    aside)."""
    assert a.steps_completed == b.steps_completed and a.fall_reason == b.fall_reason
    for sa, sb in zip(a.steps, b.steps, strict=True):
        for name in ("x_start", "x_pre", "x_post", "inputs"):
            assert np.array_equal(getattr(sa, name), getattr(sb, name)), name
        assert (sa.index, sa.t_impact, sa.step_length, sa.ground_height) == (
            sb.index,
            sb.t_impact,
            sb.step_length,
            sb.ground_height,
        )
        assert (sa.kinetic_pre, sa.kinetic_post, sa.potential) == (
            sb.kinetic_pre,
            sb.kinetic_post,
            sb.potential,
        )
        for ea, eb in zip(sa.events, sb.events, strict=True):
            assert (ea.name, ea.time, ea.kinetic_pre, ea.kinetic_post) == (
                eb.name,
                eb.time,
                eb.kinetic_pre,
                eb.kinetic_post,
            )
            assert np.array_equal(ea.x_pre, eb.x_pre) and np.array_equal(ea.x_post, eb.x_post)


PUSHED = ZeroOrderHold(np.array([[0.3, -0.2], [0.1, 0.4], [0.0, 0.2]]), 0.1)


@pytest.mark.parametrize("rtol", [None, 1e-9, 1e-12], ids=["rk4", "dopri5", "dop853"])
@pytest.mark.parametrize("walker", [cg, kw], ids=["compass_gait", "kneed_walker"])
def test_measuring_the_work_leaves_every_state_time_and_event_as_it_was(walker, rtol):
    # The compiled step integrates the work only when asked (measure_work): nothing else
    # may depend on it, bit for bit, in a walk, a pushed step or a step on rough ground.
    x0 = np.array(walker.default_state) if walker is kw else np.array([0.2, -0.4, -0.8, 2.1])
    params = {"slope": -0.0504} if walker is kw else {"slope": np.radians(-3.0)}
    plain, measured = (SimulationOptions(rtol=rtol, measure_work=m) for m in (False, True))
    ground = RoughGround(0.001, 2)
    a, b = (walk(walker, x0, 4, None, params, o, terrain=ground) for o in (plain, measured))
    _same_walk(a, b)
    assert all(s.positive_work is None and s.net_work is None for s in a.steps)
    assert all(s.positive_work >= 0.0 and s.net_work == 0.0 for s in b.steps)
    if walker is cg:
        a, b = (walk(walker, x0, 2, PUSHED, params, o) for o in (plain, measured))
        _same_walk(a, b)
        assert b.steps[0].positive_work > 0.0
        assert a.steps[0].positive_work is None


def test_the_trial_loop_reports_unmeasured_work_as_nan():
    from ilc.sim.compiled_step import trial_loop

    x0, params = np.array([0.2, -0.4, -0.8, 2.1]), {"slope": np.radians(-3.0)}
    loop = trial_loop(cg, params, SimulationOptions(rtol=1e-9))
    u = np.array([[0.3, -0.2], [0.1, 0.4]])
    ts = 0.1
    on, off = (loop.walk(x0, 3, u, ts, work=w) for w in (True, False))
    assert np.array_equal(on.posts, off.posts) and np.array_equal(on.times, off.times)
    assert on.n_evals == off.n_evals  # the work costs no dynamics evaluations
    assert np.all(np.isnan(off.positive_work)) and np.all(np.isnan(off.net_work))
    assert np.all(np.isfinite(on.positive_work)) and np.array_equal(
        loop.walk(x0, 3, u, ts).positive_work, on.positive_work
    )  # asked for by default
    s_on, s_off = (loop.step(x0, u, ts, work=w) for w in (True, False))
    assert s_on[2] == s_off[2] and np.isnan(s_off[3]) and s_on[3] == on.positive_work[0]
    x_ref = np.zeros((len(u) + 1, cg.n_x))
    r_on, r_off = (loop.run(x0, u, ts, x_ref, work=w) for w in (True, False))
    assert np.array_equal(r_on.samples, r_off.samples) and r_on.t_end == r_off.t_end
    assert np.isnan(r_off.positive_work) and r_on.positive_work == s_on[3]
