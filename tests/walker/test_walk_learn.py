"""Cyclic ILC teaches the compass gait to walk (thesis chapter 6)."""

import json

import numpy as np
import pytest
from conftest import model

from benchmarks import baselines
from ilc.learn.laws import PDModified
from ilc.sim.hybrid import simulate_step
from ilc.walker import checkpoint as ckpt
from ilc.walker.impulse import impulse_dilc
from ilc.walker.learning_operator import design_gains, learning_operator
from ilc.walker.pd_ilc import pd_ilc
from ilc.walker.reference import make_reference, reference_controller
from ilc.walker.run import WalkLearnSpec, run_spec
from ilc.walker.trials import dims, run_trial

cg = model("compass_gait")


def spec(**fields) -> WalkLearnSpec:
    """The compass gait's declared run (pd unless ``method`` is given), with ``fields``."""
    return WalkLearnSpec.defaults_for(cg, **fields)


@pytest.fixture(scope="module")
def prepared():
    reference = make_reference(cg)
    kp, kd, worst, nominal = design_gains(cg, reference)
    return reference, kp, kd, nominal


def test_impulse_dilc_converges_on_flat_ground_within_500_steps():
    res = impulse_dilc(cg, 500)  # eqs. 6.1-6.3 from x0 = [0.2, -0.4, -0.8, 2.1]
    assert not res.fell and len(res.torques) == 500
    assert np.abs(res.torques[-1] - res.torques[-2]).max() < 1e-9  # the learned torque is constant
    assert np.ptp(res.torques[-5:], axis=0).max() < 1e-9
    out = run_spec(cg, spec(method="d-impulse", steps=500))
    assert out.converged and out.fixed_point_stable
    assert max(np.hypot(*m) for m in out.fixed_point_multipliers) < 1


def test_reference_gait_is_exactly_periodic(prepared):
    reference = prepared[0]
    controller, _ = reference_controller(cg)
    step = simulate_step(cg, reference.x0, controller, {"slope": 0.0})
    assert np.abs(step.x_post - reference.x0).max() < 1e-10
    np.testing.assert_allclose(step.inputs, reference.u, atol=1e-12)
    # Independently (thesis equations, solve_ivp per sample, eq. A.19): the same samples, the same
    # post-impact state, so the reference is periodic for the plain dynamics too.
    x_post, samples = baselines.solve_ivp_zoh_step(
        reference.x0, reference.u, reference.sample_time, 1e-12, 1e-12
    )
    assert len(samples) == reference.samples
    np.testing.assert_allclose(samples, reference.x[: reference.samples], atol=1e-8)
    np.testing.assert_allclose(x_post, reference.x0, atol=1e-8)
    assert (
        reference.samples * reference.sample_time > reference.period
    )  # the impact is inside the last sample


def test_non_uniform_trial_length(prepared):
    reference, kp, kd, _ = prepared
    trial = run_trial(cg, reference.x0, reference.u, reference, {"slope": 0.0})
    assert (
        trial.samples_before_impact == trial.length == reference.samples
    )  # one computed sample, at M Ts
    # An early impact: a stronger hip torque strikes inside sample 7.
    u = reference.u + np.array([0.0, -2.5])
    early = run_trial(cg, reference.x0, u, reference, {"slope": 0.0})
    assert early.samples_before_impact == early.length == 7 and len(early.x_samples) == 8
    # The missing sample comes from the swing dynamics: check it with solve_ivp on the
    # thesis equations.
    from scipy.integrate import solve_ivp

    sol = solve_ivp(
        lambda t, x: baselines.dynamics(x, u[6], **baselines.THESIS_PARAMS),
        (0, 0.1),
        early.x_samples[6],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    np.testing.assert_allclose(early.x_samples[7], sol.y[:, -1], atol=1e-9)
    # The update uses the shorter step and leaves the torque samples after the impact alone.
    after = {}
    pd_ilc(
        cg, reference, 1, kp, kd, u_init=u, on_step=lambda k, st: after.update(u=np.array(st["u"]))
    )
    np.testing.assert_array_equal(after["u"][7:], u[7:])
    assert np.abs(after["u"][:7] - u[:7]).max() > 1e-3


def test_learning_operator_matches_finite_differences(prepared):
    reference, kp, kd, _ = prepared
    law = PDModified(kp, kd).lifted(dims(), reference.samples)

    def learning_map(z):
        x0, u = z[:4], z[4:].reshape(-1, 2)
        trial = run_trial(cg, x0, u, reference, {"slope": 0.0})
        u_next = law.update(u.ravel(), (reference.x - trial.x_samples).ravel())
        return np.concatenate([trial.x_post, u_next])

    z0 = np.concatenate([reference.x0, reference.u.ravel()])
    eps = 1e-6
    fd = np.stack(
        [
            (learning_map(z0 + eps * e) - learning_map(z0 - eps * e)) / (2 * eps)
            for e in np.eye(z0.size)
        ],
        1,
    )
    op = learning_operator(cg, reference, kp, kd)
    assert np.abs(fd - op).max() < 1e-5 * max(1.0, np.abs(op).max())


def test_linearised_operator_predicts_the_observed_rate(prepared):
    reference, kp, kd, nominal = prepared
    run = pd_ilc(cg, reference, 130, kp, kd, u_init=0.99 * reference.u)
    rms = run.rms_state_error
    observed = (rms[120] / rms[60]) ** (1 / 60)
    assert nominal < 1 and abs(observed - nominal) < 0.005


def test_pd_ilc_from_zero_torque_cuts_the_error_by_1e4(prepared):
    reference, kp, kd, _ = prepared
    out = run_spec(cg, spec(steps=1000, continuation_steps=300), prepared=(reference, kp, kd))
    rms = out.rms_state_error
    assert not out.fell and out.steps_completed == 1000
    assert rms[0] / rms[-1] >= 1e4 and out.converged
    assert max(np.hypot(*m) for m in out.fixed_point_multipliers) < 1  # feedforward alone: stable


def test_model_free_learning_with_wrong_masses(prepared):
    reference, kp, kd, _ = prepared
    wrong = spec(steps=1000, continuation_steps=300, mass_error=0.15)
    out = run_spec(cg, wrong, prepared=(reference, kp, kd))
    assert not out.fell and out.state_error_reduction >= 1e4


def test_checkpoint_and_resume_give_identical_results(prepared, tmp_path):
    reference, kp, kd, _ = prepared
    prepared = (reference, kp, kd)
    run = spec(steps=400, continuation_steps=100)
    whole = run_spec(cg, run, prepared=prepared)
    path = tmp_path / "run.json"
    first = run_spec(cg, run.replace(steps=200), checkpoint=str(path), prepared=prepared)
    assert path.exists() and first.steps_completed == 200  # "killed" after 200 steps
    resumed = run_spec(cg, run, checkpoint=str(path), prepared=prepared)
    assert resumed.rms_state_error == whole.rms_state_error  # bit for bit
    assert resumed.final_rms_input_error == whole.final_rms_input_error
    assert resumed.fixed_point == whole.fixed_point


def test_corrupted_checkpoint_is_refused(prepared, tmp_path):
    reference, kp, kd, _ = prepared
    path, other = tmp_path / "run.json", str(tmp_path / "x.json")
    prepared = (reference, kp, kd)
    run_spec(cg, spec(steps=50, continuation_steps=20), checkpoint=str(path), prepared=prepared)
    longer = spec(steps=60, continuation_steps=20)
    text = path.read_text()
    path.write_text(text.replace("0.", "1.", 1))
    with pytest.raises(ckpt.CheckpointError, match="corrupt"):
        run_spec(cg, longer, checkpoint=str(path), prepared=prepared)
    path.write_text(text[: len(text) // 2])
    with pytest.raises(ckpt.CheckpointError, match="unreadable"):
        run_spec(cg, longer, checkpoint=str(path), prepared=prepared)
    with pytest.raises(ckpt.CheckpointError, match="other settings"):
        run_spec(cg, longer, checkpoint=other, prepared=prepared)  # no file yet: fine ...
        # ... but a run with other settings may not resume it
        run_spec(cg, longer.replace(continuation_steps=30), checkpoint=other, prepared=prepared)


def test_diverging_gains_are_refused(prepared):
    reference, kp, kd, _ = prepared
    with pytest.raises(ValueError, match="make learning diverge"):
        run_spec(cg, spec(steps=10), prepared=(reference, kp, 20 * kd))


def test_a_killed_run_resumes_to_the_same_result(tmp_path):
    """A real SIGKILL right after the first checkpoint (step 200), then a resume from it."""
    import subprocess
    import sys

    from conftest import ROOT

    path = tmp_path / "ck.json"
    argv = ["walk-learn", "--method", "pd", "--steps", "600", "--json", "--checkpoint", str(path)]
    killer = (
        "import os, signal, sys\n"
        "from ilc.walker import checkpoint\n"
        "save = checkpoint.save\n"
        "def save_and_die(*a, **k):\n"
        "    save(*a, **k)\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
        "checkpoint.save = save_and_die\n"
        "from ilc.cli.main import main\n"
        f"sys.exit(main({argv!r}))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", killer], cwd=ROOT, capture_output=True, timeout=300
    )
    assert proc.returncode == -9 and path.exists()
    assert json.loads(json.loads(path.read_text())["payload"])["state"]["k"] == 200
    cmd = [sys.executable, "-m", "ilc", *argv]
    resumed = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    whole = subprocess.run(cmd[:-2], cwd=ROOT, capture_output=True, text=True, timeout=300)
    a, b = json.loads(resumed.stdout), json.loads(whole.stdout)
    assert len(a["rms_state_error"]) == 600
    assert (
        a["rms_state_error"] == b["rms_state_error"]
        and a["final_rms_input_error"] == b["final_rms_input_error"]
    )
