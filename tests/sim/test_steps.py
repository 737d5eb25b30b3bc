"""The step record and the pieces every RK4 step shares (ilc.sim.steps, ilc.sim.sampling)."""

import numpy as np
import pytest

from ilc.sim.inputs import PiecewiseConstant, ZeroOrderHold
from ilc.sim.sampling import TrajectoryRecorder, sample_key, segment_grid
from ilc.sim.steps import EventRecord, Step, StepSensitivity


def test_a_step_takes_its_heel_strike_from_its_last_event():
    knee = EventRecord("knee_strike", 0.1, np.ones(2), np.zeros(2), 3.0, 2.0, 1.0)
    sens = StepSensitivity(np.eye(2), [], np.eye(2), [], np.zeros(2), [])
    heel = EventRecord("heel_strike", 0.5, np.full(2, 2.0), np.full(2, 3.0), 5.0, 4.0, -1.0, sens)
    u = np.zeros((3, 1))
    step = Step.from_heel(7, np.zeros(2), [knee, heel], 0.4, u, 0.2, ground_height=np.float64(1))
    assert step.events == (knee, heel) and step.index == 7 and step.inputs is u
    assert step.x_pre is heel.x_pre and step.x_post is heel.x_post and step.t_impact == 0.5
    assert (step.kinetic_pre, step.kinetic_post, step.potential) == (5.0, 4.0, -1.0)
    assert step.sensitivity is sens and step.sample_time == 0.2 and step.step_length == 0.4
    assert type(step.ground_height) is float and step.ground_height == 1.0
    assert step.positive_work is None and step.net_work is None and step.t is None
    measured = Step.from_heel(0, np.zeros(2), (heel,), 0.4, u, positive_work=2.0, net_work=1.0)
    assert (measured.positive_work, measured.net_work, measured.sample_time) == (2.0, 1.0, None)


def test_a_segment_is_the_fewest_even_rk4_steps():
    assert segment_grid(0.1, 1e-3) == (100, 0.1 / 100)
    assert segment_grid(0.1 + 1e-12, 1e-3)[0] == 100  # within 1e-9 of a whole number
    assert segment_grid(0.1005, 1e-3)[0] == 101
    assert segment_grid(1e-6, 1e-3) == (1, 1e-6)


def test_sampled_inputs_key_their_sensitivities_by_sample():
    zoh, pc = ZeroOrderHold([[1.0]], 0.1), PiecewiseConstant([0.0, 0.2], [[1.0]])
    assert sample_key(zoh, zoh.sample_time, 3) == 3
    assert sample_key(pc, None, 3) == 3
    assert sample_key(object(), None, 3) == 0


@pytest.mark.parametrize("on", [True, False])
def test_the_recorded_trajectory_is_joined_once(on):
    rec = TrajectoryRecorder(on, np.zeros(2))
    traj = np.arange(8.0).reshape(4, 2)
    rec.segment(1.0, 0.5, traj, 3)
    rec.point(2.75, np.full(2, 9.0))
    t, x = rec.result()
    if not on:
        assert t is None and x is None
        return
    np.testing.assert_array_equal(t, [0.0, 1.5, 2.0, 2.5, 2.75])
    np.testing.assert_array_equal(x, np.vstack([np.zeros(2), traj[1:], np.full(2, 9.0)]))
