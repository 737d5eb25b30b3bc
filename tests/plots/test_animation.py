"""Animated GIFs of a walk (ilc.plots.animation.animate_walk)."""

import math

import pytest
from PIL import Image
from walks_to_draw import five_link_walk, kneed_walk

from generated import compass_gait
from ilc.errors import InputError
from ilc.plots.animation import animate_walk
from ilc.sim import THESIS_X0
from ilc.sim.hybrid import SimulationOptions, walk

SLOPE = {"slope": math.radians(-3.0)}
_REC = SimulationOptions(record_trajectory=True)


def test_animate_walk_writes_a_gif_with_frames_of_every_step(tmp_path):
    gait = walk(
        compass_gait, THESIS_X0, 2, params=SLOPE, options=SimulationOptions(record_trajectory=True)
    )
    path = animate_walk(compass_gait, gait, SLOPE, tmp_path / "walk.gif", "test", frames_per_step=4)
    assert path == tmp_path / "walk.gif"
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 2 * 4 + 1  # frames of both steps and the final heel strike
    assert path.stat().st_size < 1_500_000


def test_animate_walk_needs_recorded_trajectories(tmp_path):
    gait = walk(compass_gait, THESIS_X0, 2, params=SLOPE)
    with pytest.raises(InputError, match="record_trajectory"):
        animate_walk(compass_gait, gait, SLOPE, tmp_path / "walk.gif")
    assert not (tmp_path / "walk.gif").exists()


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_animate_walk_refuses_bad_frame_counts(tmp_path, bad):
    gait = walk(
        compass_gait, THESIS_X0, 1, params=SLOPE, options=SimulationOptions(record_trajectory=True)
    )
    with pytest.raises(InputError):
        animate_walk(compass_gait, gait, SLOPE, tmp_path / "walk.gif", frames_per_step=bad)


def test_animate_walk_draws_the_kneed_walkers_skeleton(tmp_path):
    m, gait, params = kneed_walk()
    path = animate_walk(m, gait, params, tmp_path / "kneed.gif", "kneed", frames_per_step=3)
    with Image.open(path) as im:
        assert im.n_frames == 2 * 3 + 1


def test_animation_frames_are_the_stick_figures():
    from ilc.plots.animation import _frames

    m, gait, params = kneed_walk()
    frames = _frames(m, gait, params, 4)
    assert all(len(f.stance) == 3 and len(f.swing) == 3 and len(f.knees) == 2 for f, _ in frames)
    m, gait, params = five_link_walk()
    assert all(len(f.torso) == 2 for f, _ in _frames(m, gait, params, 4))
    cg = _frames(
        compass_gait, walk(compass_gait, THESIS_X0, 1, params=SLOPE, options=_REC), SLOPE, 2
    )
    assert all(len(f.stance) == 2 and len(f.swing) == 2 and not len(f.knees) for f, _ in cg)
