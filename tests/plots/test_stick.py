"""Stick diagrams (ilc.plots.stick) and the drawn geometry (ilc.plots._common.stick_figures):
the skeleton's knees and torso where a model declares one, the straight legs otherwise."""

import math

import numpy as np
import pytest
from walks_to_draw import compass_walk, five_link_walk, kneed_walk

import generated
import ilc.plots.stick as stick
from ilc.plots import stick_diagram
from ilc.plots._common import ground_to_world, stick_figures


def _up(d, angle):
    """Ground-frame point ``d`` up a link at ``angle`` from the ground normal (anticlockwise)."""
    return np.array([-d * math.sin(angle), d * math.cos(angle)])


def _off_line(p, a, b) -> float:
    """Distance of ``p`` from the straight line through ``a`` and ``b``."""
    d = b - a
    return abs(d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0])) / np.linalg.norm(d)


def _kneed_reference(q, params):
    """The kneed walker's points from its declaration's lengths (world frame)."""
    p = {**generated.get("kneed_walker").defaults, **params}
    shank, thigh = p["a1"] + p["b1"], p["a2"] + p["b2"]
    q1, q2, q3 = q
    knee = _up(shank, q1)
    hip = _up(shank + thigh, q1)
    swing_knee = hip - _up(thigh, q1 + q2)
    foot = swing_knee - _up(shank, q1 + q2 + q3)
    pts = np.array([np.zeros(2), knee, hip, swing_knee, foot])
    return ground_to_world(pts, p["slope"]), shank, thigh


@pytest.mark.parametrize("slope", [0.0, -0.0504])
def test_kneed_walker_figure_has_knees_where_the_declaration_puts_them(slope):
    m = generated.get("kneed_walker")
    q = np.array([0.15, -0.35, -0.6])  # swing knee flexed by 0.6 rad
    params = {"slope": slope}
    ref, shank, thigh = _kneed_reference(q, params)
    (fig,) = stick_figures(m, q, params)
    np.testing.assert_allclose(fig.stance, ref[:3], atol=1e-12)
    np.testing.assert_allclose(fig.swing, ref[2:], atol=1e-12)
    np.testing.assert_allclose(fig.hip, ref[2], atol=1e-12)
    np.testing.assert_allclose(fig.knees, ref[[1, 3]], atol=1e-12)
    assert fig.torso.shape == (0, 2)
    foot, knee, hip = fig.stance
    assert np.linalg.norm(knee - foot) == pytest.approx(shank)
    assert np.linalg.norm(hip - knee) == pytest.approx(thigh)
    assert np.linalg.norm(fig.swing[1] - hip) == pytest.approx(thigh)
    assert np.linalg.norm(fig.swing[2] - fig.swing[1]) == pytest.approx(shank)
    # the flexed swing knee is well off the straight hip-foot line; the locked stance knee on it
    assert _off_line(fig.swing[1], hip, fig.swing[2]) > 0.05
    assert _off_line(knee, foot, hip) < 1e-12
    # the swing foot is the model's own
    foot_world = ground_to_world(m.swing_foot(q, **params), slope)
    np.testing.assert_allclose(fig.swing[-1], foot_world, atol=1e-12)


def test_straight_knee_lies_on_the_leg_line():
    m = generated.get("kneed_walker")
    (fig,) = stick_figures(m, np.array([0.2, -0.4, 0.0]), {})
    assert _off_line(fig.swing[1], fig.swing[0], fig.swing[2]) < 1e-12


def test_five_link_figure_has_knees_and_a_torso():
    m = generated.get("five_link")
    p = m.defaults
    q = np.array([0.1, 0.3, -0.2, -0.5, -0.7])
    (fig,) = stick_figures(m, q, {}, origin=0.25)
    np.testing.assert_allclose(fig.stance[0], [0.25, 0.0], atol=1e-12)
    assert len(fig.stance) == 3 and len(fig.swing) == 3 and len(fig.torso) == 2
    assert np.linalg.norm(fig.stance[1] - fig.stance[0]) == pytest.approx(p["l_t"])
    assert np.linalg.norm(fig.stance[2] - fig.stance[1]) == pytest.approx(p["l_f"])
    np.testing.assert_allclose(fig.torso[0], fig.hip, atol=1e-12)
    assert np.linalg.norm(fig.torso[1] - fig.hip) == pytest.approx(p["l_T"])
    # torso angle q1 + q2 + q3 from the ground normal
    np.testing.assert_allclose(fig.torso[1] - fig.hip, _up(p["l_T"], q[:3].sum()), atol=1e-12)
    assert np.linalg.norm(fig.swing[1] - fig.hip) == pytest.approx(p["l_f"])
    assert np.linalg.norm(fig.swing[2] - fig.swing[1]) == pytest.approx(p["l_t"])
    assert len(fig.knees) == 2
    assert _off_line(fig.swing[1], fig.hip, fig.swing[2]) > 0.05


def test_compass_gait_figure_is_the_straight_legs():
    m = generated.get("compass_gait")
    q = np.array([[0.2, -0.4], [-0.1, 0.3]])
    params = {"slope": -0.05}
    figs = stick_figures(m, q, params)
    for fig, qi in zip(figs, q, strict=True):
        hip = ground_to_world(m.hip_position(qi, **params), -0.05)
        foot = ground_to_world(m.swing_foot(qi, **params), -0.05)
        np.testing.assert_allclose(fig.stance, [[0.0, 0.0], hip], atol=1e-12)
        np.testing.assert_allclose(fig.swing, [hip, foot], atol=1e-12)
        assert fig.knees.shape == (0, 2) and fig.torso.shape == (0, 2)


def _capture(monkeypatch):
    """Make ``stick_diagram`` keep its figure's axes' lines before saving."""
    captured = []
    real_save = stick.save

    def keep(fig, path):
        captured.append([list(ax.lines) for ax in fig.axes])
        return real_save(fig, path)

    monkeypatch.setattr(stick, "save", keep)
    return captured


def test_stick_diagram_draws_flexed_swing_knees(monkeypatch, tmp_path):
    m, gait, params = kneed_walk()
    captured = _capture(monkeypatch)
    path = stick_diagram(m, gait, params, tmp_path / "kneed.png", "kneed walker")
    assert path.stat().st_size > 5000
    (lines,) = captured
    swings = [ln.get_xydata() for ln in lines[0] if ln.get_linestyle() == ":"]
    stances = [
        ln.get_xydata()
        for ln in lines[0]
        if ln.get_linestyle() == "-" and len(ln.get_xydata()) == 3
    ]
    assert swings and all(len(s) == 3 for s in swings)  # hip, swing knee, swing foot
    assert len(stances) == len(swings)  # stance foot, stance knee, hip
    assert max(_off_line(s[1], s[0], s[2]) for s in swings) > 0.05  # a visibly bent knee
    knees = [ln for ln in lines[0] if ln.get_marker() == "o" and ln.get_markerfacecolor() == "w"]
    assert len(knees) == len(swings) and all(len(k.get_xydata()) == 2 for k in knees)


def test_stick_diagram_compass_gait_draws_two_point_legs(monkeypatch, tmp_path):
    m, gait, params = compass_walk()
    captured = _capture(monkeypatch)
    stick_diagram(m, gait, params, tmp_path / "cg.png", "compass gait")
    (lines,) = captured
    legs = [ln.get_xydata() for ln in lines[0] if ln.get_linestyle() in ("-", ":")]
    assert legs and all(len(leg) == 2 for leg in legs)  # (and the ground line)
    assert not [ln for ln in lines[0] if ln.get_markerfacecolor() == "w"]


def test_stick_diagram_five_link_draws_the_torso(monkeypatch, tmp_path):
    m, gait, params = five_link_walk()
    captured = _capture(monkeypatch)
    path = stick_diagram(m, gait, params, tmp_path / "five.png", "five link")
    assert path.stat().st_size > 5000
    (lines,) = captured
    torsos = [ln for ln in lines[0] if ln.get_color() == stick.TORSO_COLOUR]
    assert len(torsos) == 6  # one per snapshot
    assert all(len(t.get_xydata()) == 2 for t in torsos)


def test_stick_diagram_strip_for_many_kneed_steps(tmp_path):
    from ilc.sim.hybrid import SimulationOptions, walk

    m = generated.get("kneed_walker")
    gait = walk(
        m,
        m.default_state,
        6,
        params={"slope": -0.0504},
        options=SimulationOptions(record_trajectory=True),
    )
    path = stick_diagram(m, gait, {"slope": -0.0504}, tmp_path / "strip.png", "six steps")
    assert path.stat().st_size > 5000
