"""Whole-step learning (walk-learn pd) on every walker: laws, references, feedback, ground.

Each walker's preparation (gait optimisation, periodic LQR, law design: a few seconds) runs
once per module; the runs share it through ``prepared=``.
"""

import numpy as np
import pytest
from conftest import model, rel_err

from ilc.errors import InputError
from ilc.walker.run import WalkLearnSpec, prepare, run_spec
from ilc.walker.run.record import reference_energy

cg, kw, fl, cgt = (
    model(n) for n in ("compass_gait", "kneed_walker", "five_link", "compass_gait_torso")
)


def optimised(period, step_length, **more) -> WalkLearnSpec:
    """A non-compass walker's default choices (norm-optimal under a kept periodic LQR)."""
    return WalkLearnSpec(
        law="norm-optimal",
        reference="optimised",
        period=period,
        step_length=step_length,
        feedback="lqr",
        **more,
    )


FIVE_LINK = optimised(0.6, 0.45)
KNEED = optimised(0.56, 0.47)
KNEED_FADED = optimised(0.56, 0.47, fade=(300, 700))
TORSO = optimised(0.7, 0.5)
COMPASS_NO = WalkLearnSpec(law="norm-optimal")


def spectral(multipliers) -> float:
    return float(np.max(np.abs(np.asarray(multipliers))))


def pairs_radius(pairs) -> float:
    return float(max(np.hypot(re, im) for re, im in pairs))


@pytest.fixture(scope="module")
def five_link_setup():
    return prepare(fl, FIVE_LINK)


@pytest.fixture(scope="module")
def kneed_setup():
    return prepare(kw, KNEED)


@pytest.fixture(scope="module")
def kneed_faded_setup():
    return prepare(kw, KNEED_FADED)


@pytest.fixture(scope="module")
def compass_setup():
    return prepare(cg, WalkLearnSpec())


@pytest.fixture(scope="module")
def compass_no_setup():
    return prepare(cg, COMPASS_NO)


@pytest.fixture(scope="module")
def torso_setup():
    return prepare(cgt, TORSO)


# --- RABBIT (five_link): learning under a kept LQR ----------------------------------------


@pytest.fixture(scope="module")
def five_link_run(five_link_setup):
    return run_spec(fl, FIVE_LINK.replace(steps=1000), prepared=five_link_setup)


def test_rabbits_optimised_gait_is_unstable_open_loop(five_link_setup):
    # The evidence that RABBIT cannot walk this gait on feedforward alone.
    assert spectral(five_link_setup.reference.multipliers) > 1
    # The kept LQR acts in every step, and the predicted learning rate is a contraction.
    assert five_link_setup.feedback(0) == five_link_setup.feedback(999) == 1.0
    assert five_link_setup.rates["worst"] < 1


def test_five_link_learns_its_optimised_gait_under_lqr(five_link_run):
    r = five_link_run
    assert not r.fell and not r.diverged and r.message is None
    assert r.steps_completed == 1000 and r.falls == 0
    rms = r.rms_state_error
    assert rms[0] / rms[-1] >= 1e3
    assert r.feedback == {"kind": "lqr", "fade": None}
    assert r.law == "norm-optimal" and r.reference_source == "optimised" and r.model == "five_link"
    # Learning takes over: at least 99.9 % of the feedback effort is gone.
    assert r.initial_feedback_share > 0.1  # the LQR did real work at first
    assert r.feedback_share <= 1e-3 * r.initial_feedback_share
    # The learned gait, with the LQR it keeps, is a stable fixed point.
    assert r.fixed_point_stable and pairs_radius(r.fixed_point_multipliers) < 1


# --- The kneed walker: from zero feedforward, LQR faded to nothing -------------------------


@pytest.fixture(scope="module")
def kneed_faded_run(kneed_faded_setup):
    return run_spec(kw, KNEED_FADED.replace(steps=2000), prepared=kneed_faded_setup)


def test_kneed_walker_learns_to_walk_without_feedback(kneed_faded_setup, kneed_faded_run):
    s, r = kneed_faded_setup, kneed_faded_run
    assert s.feedback(0) == s.feedback(299) == 1.0 and s.feedback(1000) == 0.0
    assert not r.fell and not r.diverged and r.steps_completed == 2000
    rms = r.rms_state_error
    assert rms[0] / rms[-1] >= 1e3
    assert r.feedback == {"kind": "lqr", "fade": [300, 700]}
    assert r.initial_feedback_share > 0.1 and r.feedback_share < 1e-3
    # The gait learned is the reference: as cheap (cost of transport within 1 %) ...
    assert r.final_cost_of_transport == pytest.approx(r.reference_cost_of_transport, rel=0.01)
    assert r.gait_cost_of_transport == pytest.approx(r.reference_cost_of_transport, rel=0.01)
    # ... and, with no feedback left, as unstable open loop as the optimised gait itself:
    # learning from step to step is all that keeps the walker up.
    assert spectral(s.reference.multipliers) > 1
    assert not r.fixed_point_stable
    assert pairs_radius(r.fixed_point_multipliers) == pytest.approx(
        spectral(s.reference.multipliers), rel=1e-3
    )


# --- Checkpoints: bit for bit on every walker ----------------------------------------------


CHECKPOINT_CASES = {
    "compass_gait": (cg, WalkLearnSpec(), "compass_setup"),
    "compass_gait_rough": (
        cg,
        WalkLearnSpec(law="norm-optimal", roughness=0.005, seed=1),
        "compass_no_setup",
    ),
    "kneed_walker": (kw, KNEED, "kneed_setup"),
    "five_link": (fl, FIVE_LINK, "five_link_setup"),
    "compass_gait_torso": (cgt, TORSO, "torso_setup"),
    # Error-controlled trials (--rtol): the step size is chosen afresh in every trial.
    "five_link_rtol": (fl, optimised(0.6, 0.45, rtol=1e-9), "five_link_setup"),
    "kneed_walker_rtol": (kw, optimised(0.56, 0.47, rtol=1e-8), "kneed_setup"),
}


def test_compass_gait_torso_needs_an_optimised_reference():
    # It cannot take chapter 6's PD reference (compass gait only); the refusal is one line.
    with pytest.raises(InputError) as info:
        prepare(cgt, WalkLearnSpec())
    message = str(info.value)
    assert "--reference pd" in message and "compass_gait_torso" in message
    assert "\n" not in message


@pytest.mark.parametrize("case", sorted(CHECKPOINT_CASES))
def test_checkpoint_and_resume_are_bit_exact(case, request, tmp_path):
    walker, choices, fixture = CHECKPOINT_CASES[case]
    setup = request.getfixturevalue(fixture)
    spec = choices.replace(steps=60)
    whole = run_spec(walker, spec, prepared=setup)
    assert not whole.fell and whole.steps_completed == 60
    path = tmp_path / "run.json"
    first = run_spec(walker, spec.replace(steps=30), checkpoint=path, prepared=setup)
    assert path.exists() and first.steps_completed == 30
    heard = []
    resumed = run_spec(walker, spec, checkpoint=path, log=heard.append, prepared=setup)
    assert heard and "resuming" in heard[0] and "step 30 of 60" in heard[0]
    assert resumed.steps_completed == 60
    assert first.rms_state_error == whole.rms_state_error[:30]
    assert resumed.rms_state_error == whole.rms_state_error
    assert resumed.cost_of_transport == whole.cost_of_transport
    assert resumed.rms_input_error == whole.rms_input_error
    assert resumed.feedback_share == whole.feedback_share
    assert resumed.initial_feedback_share == whole.initial_feedback_share
    assert resumed.terrain == whole.terrain


def test_checkpoint_resumes_a_fading_feedback_bit_exactly(kneed_faded_setup, tmp_path):
    # The checkpoint is taken, and the run resumed, inside the fade (steps 300..999).
    spec, setup = KNEED_FADED.replace(steps=320), kneed_faded_setup
    whole = run_spec(kw, spec, prepared=setup)
    path = tmp_path / "fade.json"
    run_spec(kw, spec.replace(steps=305), checkpoint=path, prepared=setup)
    resumed = run_spec(kw, spec, checkpoint=path, prepared=setup)
    assert 0 < kneed_faded_setup.feedback(310) < 1
    assert resumed.rms_state_error == whole.rms_state_error
    assert resumed.cost_of_transport == whole.cost_of_transport
    assert resumed.feedback_share == whole.feedback_share
    assert resumed.initial_feedback_share == whole.initial_feedback_share


# --- Mass mismatch: the simulated robot's masses and inertias off by +-15 % ----------------

# Every mass and inertia times c: the same motion needs c times the torques, and the cost of
# transport (work over m g L) is unchanged. So a learner that converges learns (1 + e) u*
# and walks the reference gait at the nominal reference's cost of transport.
WALKERS_MASS = {
    "kneed_walker": (kw, KNEED, "kneed_setup"),
    "five_link": (fl, FIVE_LINK, "five_link_setup"),
}

MASS_CASES = [(name, error) for name in WALKERS_MASS for error in (0.15, -0.15)]


@pytest.mark.parametrize("name, error", MASS_CASES)
def test_learning_absorbs_a_15_percent_mass_error(name, error, request):
    walker, choices, fixture = WALKERS_MASS[name]
    setup = request.getfixturevalue(fixture)  # designed on the nominal model
    spec = choices.replace(steps=300, mass_error=error)
    r = run_spec(walker, spec, prepared=setup, keep_run=True)
    assert r.mass_error == error
    assert not r.fell and not r.diverged and r.message is None and r.steps_completed == 300
    rms = r.rms_state_error
    assert rms[0] / rms[-1] >= 1e2
    u_star = np.asarray(setup.reference.u)
    assert rel_err(r.run.u[-1], (1 + error) * u_star) < 1e-2  # u* itself is 15 % off
    nominal = reference_energy(walker, setup, {})["cost_of_transport"]
    assert r.final_cost_of_transport == pytest.approx(nominal, rel=0.01)
    # The reference's cost is the model's (nominal masses), not the simulated robot's.
    assert r.reference_cost_of_transport == pytest.approx(nominal, rel=1e-9)


def test_a_fading_feedback_on_rabbit_is_prepared_or_refused_in_one_line(five_link_setup, tmp_path):
    # The design simulates the -15 % robot with the feedback faded out: that step falls. The
    # design then goes on without it (and says so), or refuses in one line.
    path = tmp_path / "rabbit.json"
    five_link_setup.gait.save(path)
    choices = WalkLearnSpec(
        law="norm-optimal", reference=str(path), feedback="lqr", fade=(100, 100)
    )
    try:
        setup = prepare(fl, choices)
    except InputError as exc:
        assert "\n" not in str(exc)
    else:
        assert setup.rates["initial"] < 1
        assert {"feedback_scale": 0.0, "mass_factor": 0.85} in setup.rates["masses_that_fall"]


def test_a_faded_feedback_is_not_robust_to_a_lighter_robot(kneed_faded_setup):
    # The design says so: with the feedback gone no law is robust to +-15 % ...
    assert kneed_faded_setup.rates["worst_over_masses"] > 1
    # ... and a 15 % lighter robot falls, once the feedback has started to fade.
    spec = KNEED_FADED.replace(steps=1300, mass_error=-0.15)
    r = run_spec(kw, spec, prepared=kneed_faded_setup)
    assert r.fell and r.falls == 1 and r.steps_completed >= 300
    assert r.fall_reason and r.message and "fell" in r.message


# --- The compass gait: the norm-optimal law, flat and rough ground -------------------------


@pytest.fixture(scope="module")
def compass_no_run(compass_no_setup):
    return run_spec(cg, COMPASS_NO.replace(steps=3000), prepared=compass_no_setup)


def test_compass_gait_norm_optimal_converges(compass_no_run):
    r = compass_no_run
    assert "from -3 deg" in r.strategy  # chapter 6's start: the slope continuation
    assert not r.fell and r.steps_completed == 3000
    assert r.rms_state_error[-1] < 1e-8 and r.converged
    assert r.learning_spectral_radius < 1
    assert r.law == "norm-optimal" and r.terrain is None


def test_compass_gait_walks_rough_ground(compass_no_setup, compass_no_run):
    spec = WalkLearnSpec(law="norm-optimal", roughness=0.005, seed=1, steps=2000)
    r = run_spec(cg, spec, prepared=compass_no_setup)
    assert not r.fell and r.falls == 0 and r.steps_completed == 2000
    assert r.terrain == {"roughness": 0.005, "seed": 1}
    # The ground really is rough: the step lengths keep varying, as they do not on flat ground.
    assert np.ptp(r.step_lengths[-200:]) > 1e-3
    assert np.ptp(compass_no_run.step_lengths[-200:]) < 1e-6
