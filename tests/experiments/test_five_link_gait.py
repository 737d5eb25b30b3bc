"""RABBIT's controlled gait: the controller's constraints and Jacobian, the study's records."""

from types import SimpleNamespace

import numpy as np
import pytest

from generated import five_link
from ilc.experiments.walkers.captions import CAPTIONS
from ilc.experiments.walkers.five_link import PARAMS, five_link_gait_study, ground_reaction
from ilc.experiments.walkers.virtual_constraints import VirtualConstraintPD

FIGURES = (
    "fig_walkers_4_rabbit_stick",
    "fig_walkers_5_rabbit_joints",
    "fig_walkers_6_rabbit_torques",
    "anim_walkers_rabbit",
)


def _on_constraints(ctrl, s):
    q1 = ctrl.q1_start + s / ctrl.ds_dq1
    return np.r_[q1, ctrl.desired(q1)[0]]


@pytest.mark.parametrize("s", [0.1, 0.4, 0.8, 1.05])  # 1.05: past the bump's end
def test_the_controller_jacobian_matches_central_differences(s):
    ctrl = VirtualConstraintPD()
    rng = np.random.default_rng(7)
    q = _on_constraints(ctrl, s) + 0.02 * rng.standard_normal(5)
    x = np.r_[q, rng.uniform(-1.5, 1.5, 5)]
    eps = 1e-6
    fd = np.array(
        [(ctrl.law(0, 0, x + e) - ctrl.law(0, 0, x - e)) / (2 * eps) for e in eps * np.eye(10)]
    ).T
    jac = ctrl.jacobian(0, 0, x)
    assert jac.shape == (4, 10)
    assert np.max(np.abs(jac - fd)) < 1e-6 * max(1.0, np.max(np.abs(jac)))
    assert ctrl.jacobian_error(x) == pytest.approx(np.max(np.abs(jac - fd)), abs=1e-9)


def test_the_law_is_zero_on_the_constraints_and_maps_joint_torques_through_b():
    ctrl = VirtualConstraintPD()
    q1 = ctrl.q1_start + 0.3 / ctrl.ds_dq1
    h, dh, _ = ctrl.desired(q1)
    dq1 = -0.8
    x = np.r_[q1, h, dq1, dh * dq1]
    assert np.allclose(ctrl.law(0, 0, x), 0.0, atol=1e-12)
    x[6] += 0.01  # stance knee rate off by 0.01: only the stance knee's row pushes back
    b = np.asarray(five_link.input_matrix(x[:5])).reshape(5, 4)
    assert np.allclose(b @ ctrl.law(0, 0, x), [0, -ctrl.kd[0] * 0.01, 0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("s", np.linspace(0.0, 1.0, 7))
def test_the_constraints_mirror_the_virtual_legs(s):
    ctrl = VirtualConstraintPD()
    q = _on_constraints(ctrl, s)
    foot, _, hip, head, _, _, swing_foot = five_link.skeleton(q, **PARAMS)
    stance, swing = foot - hip, swing_foot - hip

    def angle(v):  # from the downward vertical
        return np.arctan2(v[0], -v[1])

    assert angle(stance) == pytest.approx(-angle(swing), abs=1e-12)
    assert np.linalg.norm(swing) <= np.linalg.norm(stance) + 1e-12  # the bump shortens it
    up = head - hip
    assert np.arctan2(-up[0], up[1]) == pytest.approx(ctrl.torso, abs=1e-12)
    if s in (0.0, 1.0):  # both feet on the ground, the swing foot behind, then ahead
        assert swing_foot[1] == pytest.approx(0.0, abs=1e-12)
        reach = 2 * np.linalg.norm(stance) * np.sin(ctrl.alpha)
        assert swing_foot[0] == pytest.approx(reach if s else -reach, abs=1e-12)
    else:
        assert swing_foot[1] > 0


def test_the_controller_refuses_a_configuration_dependent_input_matrix():
    model = SimpleNamespace(n_q=5, n_u=4, input_matrix=lambda q: np.eye(5, 4) * (1 + q[0]))
    with pytest.raises(ValueError, match="configuration-independent"):
        VirtualConstraintPD(model)


def test_the_ground_reaction_of_a_body_at_rest_is_its_weight():
    q = np.array([0.1, 0.2, -0.3, -0.5, -0.2])
    t = np.r_[0.001 * np.arange(10), 0.0093]  # the last interval is shorter: skipped
    step = SimpleNamespace(t=t, x=np.tile(np.r_[q, np.zeros(5)], (len(t), 1)))
    times, force = ground_reaction(five_link, step, {"slope": 0.1})
    weight = five_link.total_mass() * five_link.params()["g"]
    assert np.allclose(times, t[1:9])
    assert np.allclose(force, [weight * np.sin(0.1), weight * np.cos(0.1)], rtol=1e-9)


def test_a_quick_study_checks_out_and_draws_its_figures(tmp_path):
    records = five_link_gait_study(tmp_path, quick=True)
    assert len(records) >= 7
    failed = [r for r in records if not r.ok]
    assert not failed, failed
    for r in records:
        assert r.status == "observed" and r.thesis is None
        assert r.check is not None and r.note.strip(), r.quantity
    for stem in FIGURES:
        suffix = ".gif" if stem.startswith("anim_") else ".png"
        assert (tmp_path / f"{stem}{suffix}").stat().st_size > 0
        assert CAPTIONS[stem]
    written = {p.stem for p in tmp_path.iterdir()}
    assert written == set(FIGURES)
