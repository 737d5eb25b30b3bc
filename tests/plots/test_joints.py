"""Phase portraits per joint (ilc.plots.joints.joint_phase_portraits)."""

import pytest
from walks_to_draw import compass_walk, five_link_walk, kneed_walk

import generated
import ilc.plots.joints as joints
from ilc.errors import InputError
from ilc.plots import joint_phase_portraits
from ilc.sim import THESIS_X0
from ilc.sim.hybrid import SimulationOptions, walk

RECORD = SimulationOptions(record_trajectory=True)


def _capture(monkeypatch):
    """Make ``joint_phase_portraits`` keep its figure before saving."""
    captured = []
    real_save = joints.save

    def keep(fig, path):
        captured.append(fig)
        return real_save(fig, path)

    monkeypatch.setattr(joints, "save", keep)
    return captured


@pytest.mark.parametrize("which", [compass_walk, kneed_walk, five_link_walk])
def test_one_panel_per_coordinate(monkeypatch, tmp_path, which):
    m, gait, _ = which()
    captured = _capture(monkeypatch)
    path = joint_phase_portraits(m, gait, tmp_path / f"{m.name}.png", m.name)
    assert path == tmp_path / f"{m.name}.png" and path.stat().st_size > 5000
    (fig,) = captured
    assert len(fig.axes) == m.n_q
    for ax, name in zip(fig.axes, m.coordinates, strict=True):
        assert ax.get_xlabel() == f"{name} (rad)"
        assert ax.get_ylabel() == f"d{name} (rad/s)"
        assert ax.get_title() == name


def test_every_step_and_event_is_drawn(monkeypatch, tmp_path):
    m, gait, _ = kneed_walk()
    captured = _capture(monkeypatch)
    joint_phase_portraits(m, gait, tmp_path / "kneed.png", "kneed walker")
    (fig,) = captured
    knee_ax = fig.axes[2]
    curves = [ln for ln in knee_ax.lines if len(ln.get_xdata()) > 10]
    assert len(curves) == len(gait.steps)
    # the knee strike's pre- and post-impact states are marked in the knee's panel
    pre = [ln for ln in knee_ax.lines if ln.get_marker() == "^" and ln.get_markerfacecolor() != "w"]
    post = [
        ln for ln in knee_ax.lines if ln.get_marker() == "^" and ln.get_markerfacecolor() == "w"
    ]
    assert len(pre) == len(post) == 1
    strikes = [ev for s in gait.steps for ev in s.events if ev.name == "knee_strike"]
    assert list(pre[0].get_ydata()) == pytest.approx([ev.x_pre[5] for ev in strikes])
    assert list(post[0].get_ydata()) == pytest.approx([0.0] * len(strikes))  # knee locked
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "knee strike: before" in labels and "heel strike: after" in labels


def test_many_steps_get_a_colour_bar(monkeypatch, tmp_path):
    m = generated.compass_gait
    gait = walk(m, THESIS_X0, 12, params={"slope": -0.0524}, options=RECORD)
    captured = _capture(monkeypatch)
    joint_phase_portraits(m, gait, tmp_path / "cg.png", "12 steps")
    (fig,) = captured
    assert len(fig.axes) == m.n_q + 1  # and the colour bar
    assert fig.axes[-1].get_ylabel() == "step"


def test_needs_recorded_steps(tmp_path):
    m = generated.compass_gait
    with pytest.raises(InputError, match="record_trajectory"):
        joint_phase_portraits(m, walk(m, THESIS_X0, 1), tmp_path / "x.png", "")
    empty = walk(m, THESIS_X0, 1, options=RECORD)
    empty.steps.clear()
    with pytest.raises(InputError, match="at least one step"):
        joint_phase_portraits(m, empty, tmp_path / "x.png", "")
    assert not (tmp_path / "x.png").exists()
