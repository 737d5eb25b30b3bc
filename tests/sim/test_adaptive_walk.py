"""Error-controlled walking (``SimulationOptions(rtol=...)``: the compiled Dormand-Prince
loops of generated/_walk_trial.c) against independent computations: ``solve_ivp`` DOP853 on
the thesis' own equations, the RK4 simulator at a fine step, and the promise of the error
control itself."""

import math

import numpy as np
import pytest
from conftest import model

from benchmarks import baselines
from ilc.errors import InputError
from ilc.sim.hybrid import simulate_step, walk
from ilc.sim.inputs import Impulse, SampledFeedback, ZeroOrderHold
from ilc.sim.poincare import fixed_point
from ilc.sim.steps import SimulationOptions
from ilc.sim.terrain import RoughGround

cg, kw = model("compass_gait"), model("kneed_walker")
SLOPE = math.radians(-3.0)
P = {"slope": SLOPE}
FINE = SimulationOptions(h=2.5e-4)


@pytest.fixture(scope="module")
def gait():
    return fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params=P)


@pytest.mark.parametrize("integrator", ["dopri5", "dop853"])
def test_error_falls_with_rtol_against_solve_ivp(gait, integrator):
    # scipy's DOP853 at its floor on the thesis' equations: independent of every line of ours.
    exact, t_exact = baselines.solve_ivp_step(gait.state, SLOPE, "DOP853", 2.3e-14, 2.3e-14)
    errors = []
    for rtol in (1e-5, 1e-8, 1e-11):
        options = SimulationOptions(rtol=rtol, integrator=integrator)
        step = simulate_step(cg, gait.state, params=P, options=options)
        errors.append(float(np.max(np.abs(step.x_post - exact))))
        assert step.t_impact == pytest.approx(t_exact, abs=100 * rtol)
        assert errors[-1] < 100 * rtol
    assert errors[0] > 10 * errors[1] > 100 * errors[2]


def test_a_step_matches_the_rk4_simulator(gait):
    rk4 = simulate_step(cg, gait.state, params=P, options=FINE)
    step = simulate_step(cg, gait.state, params=P, options=SimulationOptions(rtol=1e-11))
    np.testing.assert_allclose(step.x_pre, rk4.x_pre, atol=1e-9)
    np.testing.assert_allclose(step.x_post, rk4.x_post, atol=1e-9)
    assert step.step_length == pytest.approx(rk4.step_length, abs=1e-9)
    assert step.kinetic_pre == pytest.approx(rk4.kinetic_pre, rel=1e-9)
    assert step.kinetic_post == pytest.approx(rk4.kinetic_post, rel=1e-9)
    assert step.potential == pytest.approx(rk4.potential, abs=1e-9)
    # Passive: mechanical energy is conserved until the impact.
    start_ke, start_pe = cg.energy(gait.state, **P)
    assert step.energy_pre == pytest.approx(start_ke + start_pe, abs=1e-9)


@pytest.mark.parametrize(
    "step_input",
    [Impulse([0.0, 0.3]), ZeroOrderHold([[0.5, -0.2], [0.1, 0.3], [-0.2, 0.0]], 0.1)],
    ids=["impulse", "zoh"],
)
def test_inputs_match_the_rk4_simulator(gait, step_input):
    rk4 = simulate_step(cg, gait.state, step_input, P, FINE)
    step = simulate_step(cg, gait.state, step_input, P, SimulationOptions(rtol=1e-11))
    np.testing.assert_allclose(step.x_post, rk4.x_post, atol=1e-8)
    assert step.t_impact == pytest.approx(rk4.t_impact, abs=1e-9)


def test_kneed_walker_walks_like_the_rk4_simulator():
    start = fixed_point(kw, np.array(kw.default_state), params={"slope": -0.05}).state
    params = {"slope": -0.05}
    rk4 = walk(kw, start, 5, params=params, options=FINE)
    ours = walk(kw, start, 5, params=params, options=SimulationOptions(rtol=1e-11))
    assert ours.steps_completed == rk4.steps_completed == 5
    for a, b in zip(ours.steps, rk4.steps, strict=True):
        assert [e.name for e in a.events] == [e.name for e in b.events]
        assert [e.name for e in a.events] == ["knee_strike", "heel_strike"]
        np.testing.assert_allclose(a.x_post, b.x_post, atol=1e-8)
        for ea, eb in zip(a.events, b.events, strict=True):
            assert ea.time == pytest.approx(eb.time, abs=1e-9)
            assert ea.energy_lost == pytest.approx(eb.energy_lost, rel=1e-7)


def test_a_walk_is_its_steps_in_one_call(gait):
    options = SimulationOptions(rtol=1e-10)
    ground = RoughGround(0.002, 3)  # the passive gait walks 2.8 mm
    heard = []
    whole = walk(
        cg, gait.state, 30, params=P, options=options, terrain=ground, progress=heard.append
    )
    assert whole.steps_completed == 30 and heard == list(range(30))
    x = gait.state
    for k, step in enumerate(whole.steps):
        alone = simulate_step(
            cg, x, params=P, options=options, step_index=k, ground_height=ground(k)
        )
        assert np.array_equal(step.x_post, alone.x_post) and step.index == k
        assert step.ground_height == ground(k)
        x = alone.x_post
    kept = walk(cg, gait.state, 30, params=P, options=options, terrain=ground, keep=4)
    assert [s.index for s in kept.steps] == [26, 27, 28, 29]
    assert np.array_equal(kept.steps[-1].x_post, whole.steps[-1].x_post)


def test_falls_match_the_rk4_simulator(gait):
    push = Impulse([0.0, -3.0])  # the swing leg thrown back: the walker falls
    rk4 = walk(cg, gait.state, 3, push, P, FINE)
    ours = walk(cg, gait.state, 3, push, P, SimulationOptions(rtol=1e-10))
    assert rk4.fall is not None and ours.fall is not None
    assert ours.fall.reason == rk4.fall.reason
    assert ours.fall.step_index == rk4.fall.step_index == ours.steps_completed
    assert ours.fall.time == pytest.approx(rk4.fall.time, abs=1e-3)


def test_the_poincare_jacobian_works_under_both_integrators(gait):
    options = SimulationOptions(rtol=1e-12)
    adaptive = fixed_point(cg, np.array([0.2, -0.4, -0.8, 2.1]), params=P, options=options)
    np.testing.assert_allclose(adaptive.state, gait.state, atol=1e-9)
    np.testing.assert_allclose(
        np.sort(np.abs(adaptive.multipliers)), np.sort(np.abs(gait.multipliers)), atol=1e-5
    )
    step = simulate_step(cg, gait.state, params=P, options=options, sensitivities=True)
    rk4 = simulate_step(cg, gait.state, params=P, sensitivities=True)
    np.testing.assert_allclose(step.sensitivity.post_x0, rk4.sensitivity.post_x0, atol=1e-5)
    np.testing.assert_allclose(step.sensitivity.time_x0, rk4.sensitivity.time_x0, atol=1e-6)


def test_what_the_compiled_loop_cannot_do_is_refused(gait):
    options = SimulationOptions(rtol=1e-9)
    law = SampledFeedback(lambda k, t, x: np.zeros(2), 0.1)
    with pytest.raises(InputError, match="SampledFeedback needs the fixed-step RK4"):
        simulate_step(cg, gait.state, law, P, options)
    with pytest.raises(InputError, match="record_trajectory"):
        walk(
            cg,
            gait.state,
            2,
            params=P,
            options=SimulationOptions(rtol=1e-9, record_trajectory=True),
        )
    with pytest.raises(InputError, match="integrator"):
        SimulationOptions(rtol=1e-9, integrator="euler")
    with pytest.raises(InputError, match="needs rtol"):
        SimulationOptions(integrator="dop853")
