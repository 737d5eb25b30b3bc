"""The hybrid walking simulator and Poincare analysis (thesis chapter 3)."""

import math

import numpy as np
import pytest
from conftest import model

from benchmarks import baselines
from ilc.sim.hybrid import SimulationOptions, WalkerFell, simulate_step, walk
from ilc.sim.inputs import Impulse, SampledFeedback, ZeroOrderHold
from ilc.sim.linearised import simulate_linear, zero_order_hold
from ilc.sim.poincare import NoGaitError, fixed_point, step_map

cg = model("compass_gait")
X0 = np.array([0.2, -0.4, -0.8, 2.1])  # thesis section 3.3.1
SLOPE = math.radians(-3.0)  # thesis section 3.4.2
SCUFF_X0 = np.array(
    [0.28716236, -0.57432472, -1.46988653, 1.11598348]
)  # legs pass with q1 < 0 at t = 0.288 s


def reference_walk(x0, n, slope):
    """Independent reference: thesis equations (numpy), DOP853 at rtol 1e-12, eq. A.19 at impact."""
    x, out = np.array(x0, dtype=float), []
    for _ in range(n):
        x, t = baselines.solve_ivp_step(x, slope, "DOP853", rtol=1e-12, atol=1e-12)
        out.append((x, t))
    return out


@pytest.mark.parametrize("slope", [0.0, SLOPE])
def test_twenty_steps_agree_with_solve_ivp_reference(slope):
    ref = reference_walk(X0, 20, slope)
    ours = walk(cg, X0, 20, params={"slope": slope})
    assert not ours.fell and len(ours.steps) == 20
    for step, (x_ref, t_ref) in zip(ours.steps, ref, strict=True):
        np.testing.assert_allclose(step.x_post, x_ref, rtol=0, atol=1e-8)
        assert abs(step.t_impact - t_ref) < 1e-9


def test_heel_strike_is_located_on_the_guard():
    for step in walk(cg, X0, 10, params={"slope": SLOPE}).steps:
        assert abs(cg.guard(step.x_pre, slope=SLOPE)) < 1e-12  # |dg/dt| ~ 1 m/s: ~1e-12 s
        np.testing.assert_allclose(step.x_post[:2], -step.x_pre[:2], atol=1e-15)


def test_flat_ground_loses_energy_and_step_length():
    steps = walk(cg, X0, 10, params={"slope": 0.0}).steps
    assert len(steps) == 10
    for a, b in zip(steps, steps[1:], strict=False):
        assert b.step_length < a.step_length
    for s in steps:
        assert s.energy_post < s.energy_pre  # impacts dissipate
        assert s.kinetic_post < s.kinetic_pre
    # No slope, no gravity work: the energy at the next step's start equals this step's
    # post-impact energy.
    for a, b in zip(steps, steps[1:], strict=False):
        e_next = sum(cg.energy(b.x_start))
        assert abs(e_next - a.energy_post) < 1e-9


def test_slope_gait_converges_to_the_fixed_point():
    fp = fixed_point(cg, X0, params={"slope": SLOPE})
    assert fp.residual <= 1e-10 and fp.stable
    last = walk(cg, X0, 60, params={"slope": SLOPE}).steps[-1]
    np.testing.assert_allclose(last.x_post, fp.state, atol=1e-10)
    assert 0.6 < fp.period < 0.9  # "about 0.73 s of motion"
    np.testing.assert_allclose(fp.state[1], -2 * fp.state[0], atol=1e-12)  # on the impact surface


def fd_jacobian(f, x, eps=1e-6):
    return np.stack(
        [(f(x + eps * e) - f(x - eps * e)) / (2 * eps) for e in np.eye(x.size)], axis=-1
    )


def test_multipliers_agree_with_finite_differences_of_the_step_map():
    fp = fixed_point(cg, X0, params={"slope": SLOPE})
    fd = fd_jacobian(lambda x: step_map(cg, x, params={"slope": SLOPE}), fp.state)
    assert np.abs(fd - fp.jacobian).max() < 1e-6
    fd_mult = np.linalg.eigvals(fd)
    for m in fp.multipliers:
        assert np.min(np.abs(fd_mult - m)) < 1e-6
    assert np.min(np.abs(fp.multipliers)) < 1e-10  # the trivial multiplier of the impact surface


def test_sensitivities_with_impulse_and_sampled_inputs():
    x = np.array([0.26, -0.52, -1.1, 0.7])
    imp = np.array([0.3, -0.2])
    step = simulate_step(cg, x, Impulse(imp), sensitivities=True)
    fd_x = fd_jacobian(lambda z: simulate_step(cg, z, Impulse(imp)).x_post, x)
    fd_u = fd_jacobian(lambda v: simulate_step(cg, x, Impulse(v)).x_post, imp)
    assert np.abs(step.sensitivity.post_x0 - fd_x).max() < 1e-6
    assert np.abs(step.sensitivity.post_u[0] - fd_u).max() < 1e-6  # key -1: the impulse

    samples = np.array(
        [
            [1.0, -0.5],
            [0.5, 0.2],
            [-0.3, 0.1],
            [0.0, 0.4],
            [0.2, 0.0],
            [0.1, 0.1],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.1, 0.0],
            [0.0, 0.1],
            [0.0, 0.0],
            [0.0, 0.0],
        ]
    )
    step = simulate_step(cg, x, ZeroOrderHold(samples, 0.1), sensitivities=True)
    used = len(step.inputs)
    assert (
        used == len(step.sensitivity.post_u)
        and 0.1 * (used - 1) < step.t_impact <= 0.1 * used < 1.2
    )
    for j in range(used):

        def post(v, j=j):
            s = samples.copy()
            s[j] = v
            return simulate_step(cg, x, ZeroOrderHold(s, 0.1)).x_post

        assert np.abs(step.sensitivity.post_u[j] - fd_jacobian(post, samples[j])).max() < 1e-6
        t_fd = fd_jacobian(
            lambda v, j=j: np.array(
                [
                    simulate_step(
                        cg,
                        x,
                        ZeroOrderHold(
                            np.where(np.arange(len(samples))[:, None] == j, v, samples), 0.1
                        ),
                    ).t_impact
                ]
            ),
            samples[j],
        )
        assert np.abs(step.sensitivity.time_u[j] - t_fd[0]).max() < 1e-6


def test_sensitivities_through_a_feedback_law():
    x = np.array([0.26, -0.52, -1.1, 0.7])
    gain = np.array([[0.0, 2.0, 0.0, 0.3], [1.0, -1.0, 0.2, 0.0]])
    law = SampledFeedback(lambda k, t, s: -gain @ (s - x), 0.1, jacobian=lambda k, t, s: -gain)
    step = simulate_step(cg, x, law, sensitivities=True)

    def law_fixed_ref(z):
        return simulate_step(cg, z, SampledFeedback(lambda k, t, s: -gain @ (s - x), 0.1)).x_post

    assert np.abs(step.sensitivity.post_x0 - fd_jacobian(law_fixed_ref, x)).max() < 1e-6


def test_guard_ignores_the_start_of_a_step_and_scuffing():
    step = simulate_step(cg, X0)  # X0 is on the guard (q2 = -2 q1), both feet down
    assert step.t_impact > 0.3 and step.step_length > 0.3
    opts = SimulationOptions(record_trajectory=True)
    step = simulate_step(cg, SCUFF_X0, options=opts)
    g = cg.guard(step.x)
    foot = cg.swing_foot(step.x[:, :2])[:, 0]
    crossed = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0]
    assert any(abs(foot[i + 1]) < 5e-3 for i in crossed[:-1])  # the scuff happened ...
    assert step.t_impact > 0.5 and step.step_length > 0.5  # ... and was not taken for a heel strike


@pytest.mark.parametrize(
    "x0, inputs, options, reason",
    [
        (np.array([0.2, -0.4, 3.0, 0.0]), None, SimulationOptions(), "hip_too_low"),
        (
            np.array([0.2, -0.4, 3.0, 0.0]),
            None,
            SimulationOptions(min_hip_height=0.0),
            "stance_leg_horizontal",
        ),
        (np.zeros(4), None, SimulationOptions(max_step_time=1.0), "no_heel_strike"),
        (X0, ZeroOrderHold([[1e300, 1e300]], 0.1), SimulationOptions(), "non_finite_state"),
    ],
)
def test_every_fall_reason_is_detected(x0, inputs, options, reason):
    result = walk(cg, x0, 3, inputs=inputs, options=options)
    assert result.fell and result.fall_reason == reason
    limit = options.max_step_time or 10 * math.sqrt(1.0 / 9.81)  # the default: 10 sqrt(l / g)
    assert result.fall.step_index == 0 and 0 < result.fall.time <= limit + 1e-9
    with pytest.raises(WalkerFell, match=reason):
        simulate_step(cg, x0, inputs, options=options)


def test_default_limits_follow_the_model_scale_the_simplest_walker():
    """Garcia et al. 1998: m / m_h -> 0, masses at the feet, g = l = 1, slope -0.009. Its
    step takes 3.88 time units, beyond a fixed 3 s limit; with limits scaled by sqrt(l / g)
    the published fixed point (theta* = 0.20031, theta_dot* = -0.19983) is found."""
    theta, theta_dot = 0.2, -0.2
    guess = [theta, -2 * theta, theta_dot, -theta_dot * (1 - math.cos(2 * theta))]
    garcia = dict(m=1e-6, m_h=1.0, a=1e-9, b=1.0, g=1.0, slope=-0.009)
    fp = fixed_point(cg, guess, params=garcia)
    assert abs(fp.state[0] - 0.20031) < 2e-5 and abs(fp.state[2] + 0.19983) < 2e-5
    assert 3.8 < fp.period < 3.95 and fp.stable


def test_falls_mid_walk_report_the_step_index():
    result = walk(cg, X0, 30, params={"slope": math.radians(-12)})
    assert result.fell and result.fall.step_index == len(result.steps) >= 1


@pytest.mark.parametrize("slope", [math.radians(-5), math.radians(-1), math.radians(2)])
def test_walker_works_on_any_slope(slope):
    result = walk(cg, X0, 3, params={"slope": slope})
    assert len(result.steps) == 3 or result.fall.reason in ("hip_too_low", "no_heel_strike")
    if slope < 0:
        assert (
            len(result.steps) == 3 and not result.fell
        )  # downhill from the thesis state: it walks
    for s in result.steps:
        assert abs(cg.guard(s.x_pre, slope=slope)) < 1e-12


def test_bad_simulator_input():
    with pytest.raises(ValueError, match="initial state must have 4 entries"):
        walk(cg, [0.1, 0.2, 0.3], 3)
    with pytest.raises(ValueError, match="initial state is not finite"):
        walk(cg, [0.1, np.nan, 0.3, 0.1], 3)
    with pytest.raises(ValueError, match="positive integer"):
        walk(cg, X0, 0)
    with pytest.raises(ValueError, match="unknown parameter"):
        walk(cg, X0, 2, params={"gamma": 0.1})
    with pytest.raises(ValueError, match="input sample 0 must have 2 entries"):
        walk(cg, X0, 2, inputs=ZeroOrderHold([[1.0, 2.0, 3.0]], 0.1))
    with pytest.raises(NoGaitError, match="no periodic gait"):
        fixed_point(cg, X0, params={"slope": 0.0}, max_iter=10)


def test_linearised_model_beside_nonlinear():
    a, b = cg.linearize()
    ad, bd = zero_order_hold(a, b, 0.01)
    lin = simulate_linear(cg, X0, 0.01, 5)
    np.testing.assert_allclose(lin[5], np.linalg.matrix_power(ad, 5) @ X0, atol=1e-13)
    # Small motions: linear and nonlinear agree to second order in the amplitude.
    for eps in (1e-2, 1e-3):
        x0 = eps * np.array([0.3, -0.6, -1.0, 2.0])
        nonlin = cg.rollout(x0, [0, 0], 1e-3, 300)[::10]
        lin = simulate_linear(cg, x0, 1e-2, 30)
        assert np.abs(nonlin - lin).max() < 50 * eps**2


# -- command line -------------------------------------------------------------------------------


def test_newton_may_converge_on_its_last_iteration():
    fp = fixed_point(cg, X0, params={"slope": SLOPE})
    again = fixed_point(cg, X0, params={"slope": SLOPE}, max_iter=fp.iterations)
    assert again.residual <= 1e-10 and again.iterations == fp.iterations
    with pytest.raises(NoGaitError, match="did not converge"):
        fixed_point(cg, X0, params={"slope": SLOPE}, max_iter=fp.iterations - 1)
