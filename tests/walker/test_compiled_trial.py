"""The compiled, error-controlled learning trial (``--rtol``: generated/_walk_trial.c) against
independent computations: the RK4 simulator at a fine step, ``solve_ivp`` DOP853 with its own
event location, and the error control's own promise (tighter ``rtol``, smaller error)."""

import dataclasses

import numpy as np
import pytest
from conftest import model

from benchmarks.walkers import solve_ivp_trial
from ilc.errors import InputError, WalkerFell
from ilc.sim.compiled_step import compiled_step
from ilc.sim.steps import SimulationOptions
from ilc.walker.feedback import joint_pd
from ilc.walker.run import WalkLearnSpec, prepare, run_spec
from ilc.walker.trials import run_trial

cg, kw, fl = (model(n) for n in ("compass_gait", "kneed_walker", "five_link"))
FLAT = {"slope": 0.0}
FIVE_LINK = WalkLearnSpec(
    law="norm-optimal", reference="optimised", period=0.6, step_length=0.45, feedback="lqr"
)
KNEED = dataclasses.replace(FIVE_LINK, period=0.56, step_length=0.47)
FINE_RK4 = SimulationOptions(h=2.5e-4, measure_work=True)


@pytest.fixture(scope="module")
def setups():
    return {
        "compass_gait": prepare(cg, WalkLearnSpec()),
        "kneed_walker": prepare(kw, KNEED),
        "five_link": prepare(fl, FIVE_LINK),
    }


def case(name, setups):
    """A trial that exercises the feedback and every event: 10 % less feedforward than the
    reference, the feedback about it (a joint PD for the compass gait, the LQR elsewhere)."""
    s = setups[name]
    walker = model(name)
    params = {} if name == "compass_gait" else FLAT
    gain = s.k_fb if s.k_fb is not None else joint_pd(walker, 20.0, 2.0, s.reference)
    return walker, s.reference, params, gain


@pytest.mark.parametrize("name", ["compass_gait", "kneed_walker", "five_link"])
@pytest.mark.parametrize("ground", [0.0, 0.002])
def test_agrees_with_the_rk4_simulator(name, ground, setups):
    walker, ref, params, gain = case(name, setups)
    u = 0.9 * ref.u
    rk4 = run_trial(walker, ref.x0, u, ref, params, 1.0, gain, FINE_RK4, ground_height=ground)
    options = SimulationOptions(rtol=1e-11, measure_work=True)
    dp = run_trial(walker, ref.x0, u, ref, params, 1.0, gain, options, ground_height=ground)
    assert [e.name for e in dp.step.events] == [e.name for e in rk4.step.events]
    if name == "kneed_walker":
        assert [e.name for e in dp.step.events] == ["knee_strike", "heel_strike"]
    assert dp.samples_before_impact == rk4.samples_before_impact
    assert dp.x_samples.shape == rk4.x_samples.shape  # the missing sample included
    np.testing.assert_allclose(dp.x_samples, rk4.x_samples, atol=1e-8)
    np.testing.assert_allclose(dp.x_post, rk4.x_post, atol=1e-8)
    np.testing.assert_allclose(dp.u_applied, rk4.u_applied, atol=1e-6)
    assert dp.t_impact == pytest.approx(rk4.t_impact, abs=1e-9)
    for a, b in zip(dp.step.events, rk4.step.events, strict=True):
        assert a.time == pytest.approx(b.time, abs=1e-9)
        assert a.energy_lost == pytest.approx(b.energy_lost, rel=1e-6, abs=1e-10)
    assert dp.step.step_length == pytest.approx(rk4.step.step_length, abs=1e-8)
    # Work: Simpson on the dense output against the trapezoid on a 0.25 ms grid.
    assert dp.step.positive_work == pytest.approx(rk4.step.positive_work, rel=1e-5)
    assert dp.feedback_square == pytest.approx(rk4.feedback_square, rel=1e-5, abs=1e-12)
    assert dp.feedback_square > 0


def test_agrees_with_solve_ivp_and_tightens_with_rtol(setups):
    # DOP853 at 1e-13 with scipy's own event location: independent of our C.
    walker, ref, params, gain = case("five_link", setups)
    exact = solve_ivp_trial(walker, ref.x0, ref.u, setups["five_link"], "DOP853", 1e-13)[0]
    errors = []
    for rtol in (1e-6, 1e-8, 1e-10):
        options = SimulationOptions(rtol=rtol)
        trial = run_trial(walker, ref.x0, ref.u, ref, params, 1.0, gain, options)
        errors.append(float(np.max(np.abs(trial.x_post - exact))))
    assert errors[0] > 10 * errors[1] > 100 * errors[2]
    assert errors[0] < 1e-5 and errors[2] < 1e-9


def test_a_trial_depends_on_its_inputs_alone(setups):
    # The first step size is chosen afresh per trial: no state carried between calls.
    walker, ref, params, gain = case("kneed_walker", setups)
    options = SimulationOptions(rtol=1e-8)
    first = run_trial(walker, ref.x0, ref.u, ref, params, 1.0, gain, options)
    run_trial(walker, ref.x0, 0.5 * ref.u, ref, params, 1.0, gain, options)
    again = run_trial(walker, ref.x0, ref.u, ref, params, 1.0, gain, options)
    assert np.array_equal(first.x_post, again.x_post)
    assert np.array_equal(first.x_samples, again.x_samples)


def test_falls_are_reported_with_their_reason(setups):
    walker, ref, params, gain = case("five_link", setups)
    options = SimulationOptions(rtol=1e-8)
    with pytest.raises(WalkerFell) as info:  # RABBIT without torque collapses
        run_trial(walker, ref.x0, 0 * ref.u, ref, params, 0.0, None, options, step_index=7)
    fall = info.value.fall
    assert fall.step_index == 7 and fall.reason in ("hip_too_low", "stance_leg_horizontal")
    assert 0 < fall.time < 2 and fall.state.shape == (walker.n_x,)
    with pytest.raises(WalkerFell) as info:  # the RK4 simulator sees the same fall
        run_trial(walker, ref.x0, 0 * ref.u, ref, params, 0.0, None, FINE_RK4)
    assert info.value.fall.reason == fall.reason
    assert info.value.fall.time == pytest.approx(fall.time, abs=1e-3)
    short = SimulationOptions(rtol=1e-8, max_step_time=0.2)
    with pytest.raises(WalkerFell) as info:
        run_trial(walker, ref.x0, ref.u, ref, params, 1.0, gain, short)
    assert info.value.fall.reason == "no_heel_strike"


def test_bad_tolerances_are_refused():
    for bad in (0.0, -1e-9, float("nan"), 1e-16, 0.5):
        with pytest.raises(InputError):
            SimulationOptions(rtol=bad)
    with pytest.raises(InputError, match="needs rtol"):
        SimulationOptions(atol=1e-9)


def test_needs_the_compiled_back_end(setups, monkeypatch):
    walker, ref, params, gain = case("compass_gait", setups)
    monkeypatch.setattr(type(walker), "load", lambda self: "casadi")
    with pytest.raises(InputError, match="C back end"):
        compiled_step(
            walker,
            ref.x0,
            ref.u,
            ref.sample_time,
            ref.x,
            gain,
            1.0,
            {"slope": 0.0123},
            SimulationOptions(rtol=3e-7),
        )


def test_learning_with_error_control_follows_the_rk4_run(setups):
    # Chapter 6's compass-gait run: the same learning, to the integrators' difference.
    rk4 = run_spec(cg, WalkLearnSpec.defaults_for(cg, steps=40), prepared=setups["compass_gait"])
    dp = run_spec(cg, WalkLearnSpec(rtol=1e-10, steps=40), prepared=setups["compass_gait"])
    assert dp.integrator == {"method": "dop853", "rtol": 1e-10, "atol": 1e-10}
    assert rk4.integrator["method"] == "rk4"
    assert not dp.fell and dp.steps_completed == 40
    np.testing.assert_allclose(dp.rms_state_error, rk4.rms_state_error, rtol=1e-4, atol=1e-8)
    np.testing.assert_allclose(dp.cost_of_transport, rk4.cost_of_transport, rtol=1e-4)


def test_rabbit_learns_with_error_control(setups):
    # The bench's run, shortened: feedback share and state error fall as with the RK4.
    spec = FIVE_LINK.replace(rtol=1e-9, steps=300)
    res = run_spec(fl, spec, prepared=setups["five_link"])
    assert not res.fell and res.steps_completed == 300
    assert res.rms_state_error[-1] < 1e-3 * res.rms_state_error[0]
    assert res.feedback_share < 1e-3 * res.initial_feedback_share


def test_a_plain_step_after_a_trial_on_the_same_loop_is_unchanged(setups):
    # The plain step's fast path reuses its buffers only while they still hold its input.
    from ilc.sim.compiled_step import trial_loop

    walker, ref, params, gain = case("compass_gait", setups)
    loop = trial_loop(walker, params, SimulationOptions(rtol=1e-9))
    zeros = np.zeros((1, walker.n_u))
    zeros.setflags(write=False)
    ts = loop.max_time
    first = loop.step(ref.x0, zeros, ts)
    pushed = np.full((1, walker.n_u), 0.5)
    loop.run(ref.x0, pushed, ts, np.zeros((2, walker.n_x)), gain[None] * 0 + 1.0, 1.0)
    again = loop.step(ref.x0, zeros, ts)
    assert first[0] == again[0] == 0
    assert np.array_equal(first[1][-1][3], again[1][-1][3])  # the same post-impact state
