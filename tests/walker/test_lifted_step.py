"""The walker's lifted step, its periodic LQR and any law on it, against independent checks.

* The compiled sensitivities (through the knee strike, the heel strike and the feedback)
  against central differences of whole simulated trials.
* The periodic LQR against its defining property: the closed-loop step map contracts.
* The learning operator's predicted rate against the rate a run observes.
"""

import numpy as np
import pytest
from conftest import model

from ilc.core.differences import central_differences
from ilc.core.spectra import spectral_radius
from ilc.gait import GaitTargets, optimise_gait
from ilc.learn.laws import NormOptimal
from ilc.walker.feedback import joint_pd, periodic_lqr
from ilc.walker.lifted_step import lifted_step
from ilc.walker.reference import make_reference, reference_from_gait
from ilc.walker.trials import run_trial
from ilc.walker.walker_law import WalkerLaw, learning_rate, live_inputs

cg, kw = model("compass_gait"), model("kneed_walker")
FLAT = {"slope": 0.0}


@pytest.fixture(scope="module")
def kneed_reference():
    gait = optimise_gait(kw, FLAT, GaitTargets(period=0.56, step_length=0.47))
    return reference_from_gait(kw, gait)


def _trial_map(robot, reference, alpha, k_fb, m, params=FLAT):
    """``[x0; U] -> [x_post; x(0..m)]`` of one simulated trial (``x(m)``: the missing
    sample, or a measured one when the step outlasts ``m Ts``: the same flow either way)."""
    n, p = robot.n_x, robot.n_u

    def f(z):
        u = z[n:].reshape(reference.samples, p)
        trial = run_trial(robot, z[:n], u, reference, params, alpha, k_fb)
        return np.concatenate([trial.x_post, trial.x_samples[: m + 1].ravel()])

    return f


HEAVY = {"slope": 0.0, "m": 5.75, "m_h": 11.5}  # the compass gait 15 % heavier


@pytest.mark.parametrize(
    "case",
    ["compass, PD feedback", "compass, 15 % heavier", "kneed, LQR feedback", "kneed, none"],
)
def test_lifted_step_matches_central_differences(case, kneed_reference):
    params = HEAVY if "heavier" in case else FLAT
    if case.startswith("compass"):
        robot, ref = cg, make_reference(cg)
        alpha, k_fb = (0.7, joint_pd(cg, 20.0, 4.0, ref)) if "PD" in case else (0.0, None)
    else:
        robot, ref = kw, kneed_reference
        alpha, k_fb = (1.0, periodic_lqr(kw, ref)) if "LQR" in case else (0.0, None)
    n, p, m = robot.n_x, robot.n_u, ref.samples
    step = lifted_step(robot, ref, params, alpha, k_fb)
    z0 = np.concatenate([ref.x0, ref.u.ravel()])
    fd = central_differences(_trial_map(robot, ref, alpha, k_fb, m, params), z0, 1e-6)
    analytic = np.vstack([step.post, np.hstack([step.s_x, step.s_u])])
    scale = 1.0 + np.abs(fd).max()
    assert np.abs(fd - analytic).max() < 1e-5 * scale
    # The last sample's own map ends at the post-impact state: the chain of local maps is P_x.
    chained = np.eye(n)
    for a in step.local_a:
        chained = a @ chained
    np.testing.assert_allclose(chained, step.post[:, :n], atol=1e-9 * scale)
    assert step.local_b.shape == (m, n, p)


def test_norm_optimal_operator_is_the_jacobian_of_the_learning_step_on_another_model():
    """The law is built on the nominal model; on a 15 % heavier robot its operator must still
    be the derivative of what one learning step does: run the trial, then ``update``."""
    ref = make_reference(cg)
    law = WalkerLaw(NormOptimal(1.0, 1e-5), lifted_step(cg, ref, FLAT))
    n, p, m = cg.n_x, cg.n_u, ref.samples

    def learning_step(z):
        x0, u = z[:n], z[n:].reshape(m, p)
        trial = run_trial(cg, x0, u, ref, HEAVY)
        e = ref.x[: m + 1] - trial.x_samples[: m + 1]
        return np.concatenate([trial.x_post, law.update(u, e, trial.x_post - x0).ravel()])

    z0 = np.concatenate([ref.x0, ref.u.ravel()])
    fd = central_differences(learning_step, z0, 1e-6)
    op = law.operator(lifted_step(cg, ref, HEAVY))
    assert np.abs(fd - op).max() < 1e-5 * (1 + np.abs(fd).max())


def test_periodic_lqr_stabilises_an_unstable_gait(kneed_reference):
    open_loop = lifted_step(kw, kneed_reference, FLAT)
    assert spectral_radius(open_loop.post[:, : kw.n_x]) > 1.5  # the optimised gait is unstable
    gains = periodic_lqr(kw, kneed_reference)
    closed = lifted_step(kw, kneed_reference, FLAT, 1.0, gains)
    assert gains.shape == (kneed_reference.samples, kw.n_u, kw.n_x)
    assert spectral_radius(closed.post[:, : kw.n_x]) < 0.5


def test_norm_optimal_predicted_rate_is_observed_on_the_compass_gait():
    """Norm-optimal ILC (start-compensated) on the chapter-6 reference: the run's per-step
    rate matches the learning operator's spectral radius, and beats eq. 6.4's."""
    from ilc.walker.pd_ilc import pd_ilc

    ref = make_reference(cg)
    law = WalkerLaw(NormOptimal(1.0, 1e-5), lifted_step(cg, ref, FLAT))
    predicted = law.rate()
    run = pd_ilc(cg, ref, 60, None, None, FLAT, u_init=0.99 * ref.u, law=law)
    rms = run.rms_state_error
    observed = (rms[40] / rms[10]) ** (1 / 30)
    assert not run.fell and predicted < 0.8
    assert abs(observed - predicted) < 0.03
    assert rms[-1] < 1e-3 * rms[0]


def test_an_input_that_acts_nowhere_is_left_out_of_the_rate(kneed_reference):
    """The knee torque while the knee is locked learns nothing and changes nothing: its
    eigenvalue 1 is not a learning rate."""
    step = lifted_step(kw, kneed_reference, FLAT, 1.0, periodic_lqr(kw, kneed_reference))
    law = WalkerLaw(NormOptimal(1.0, 1e-4), step)
    op = law.operator()
    assert spectral_radius(op) == pytest.approx(1.0, abs=1e-9)
    assert learning_rate(op, step) < 0.9 and law.rate() == learning_rate(op, step)
    assert 0 < (~live_inputs(step)).sum() < 20  # the knee's samples after the knee strike
