"""Every value a sweep varies reaches its point's computation (the audit's varied slope never
did), and flags that contradict a varied parameter are refused in one line naming both."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

from ilc.cli.main import build_parser, main
from ilc.cli.sweep_plans import sweep_plan
from ilc.sweep import linear, uncertainty, walking


def plan(tmp_path, *argv):
    args = build_parser().parse_args(["sweep", *argv, "--out", str(tmp_path / "s.parquet")])
    return sweep_plan(args)


class Spy:
    """Stands in for a computation, recording its calls and giving a fixed answer."""

    def __init__(self, answer):
        self.calls, self.answer = [], answer

    def __call__(self, *args, **kwargs):
        self.calls.append((args, kwargs))
        return self.answer(*args, **kwargs)


def _gait(*args, **kwargs):
    return types.SimpleNamespace(stable=True, spectral_radius=0.5, period=0.7)


def _learned(*args, **kwargs):
    rms = np.array([1.0, 0.5])
    return types.SimpleNamespace(
        rms_state_error=rms, rms_input_error=rms, fell=False, diverged=False, fall=None,
        steps_completed=2,
    )  # fmt: skip


@pytest.mark.parametrize("name", ["m", "m_h", "a", "b", "g", "slope"])
def test_each_varied_parameter_reaches_the_passive_gait(tmp_path, monkeypatch, name):
    kind, settings, points, fn = plan(
        tmp_path, "uncertainty", "--vary", f"{name}=-5%:+5%", "--grid", "2", "--steps", "0"
    )
    spy = Spy(_gait)
    monkeypatch.setattr(uncertainty, "fixed_point", spy)
    for point in points:
        fn(settings, point)
    used = [kwargs["params"][name] for _, kwargs in spy.calls]
    assert used == [point[name] for point in points] and used[0] != used[1]


def test_the_varied_slope_changes_the_gait(tmp_path):
    # The audit's case: every row carried the -3 degree gait (spectral radius 0.579952).
    kind, settings, points, fn = plan(
        tmp_path, "uncertainty", "--vary", "slope=-0.0785:-0.0750", "--grid", "2", "--steps", "0"
    )
    import generated
    from ilc.sim.poincare import fixed_point

    robot = generated.get("compass_gait")
    for point in points:
        row = fn(settings, point)
        start = np.array(settings["nominal_gait"])
        alone = fixed_point(robot, start, params={"slope": point["slope"]})
        assert row["gait_spectral_radius"] == pytest.approx(alone.spectral_radius, rel=1e-9)
    assert fn(settings, points[0])["gait_period"] != fn(settings, points[1])["gait_period"]


def test_the_study_slope_and_params_reach_the_passive_gait(tmp_path, monkeypatch):
    vary = ["uncertainty", "--vary", "m=4:6", "--grid", "2", "--steps", "0"]
    _, settings, points, fn = plan(tmp_path, *vary, "--param", "m_h=11", "--slope-deg", "-2.5")
    _, by_param, _, _ = plan(tmp_path, *vary, "--param", "slope=-0.05")
    spy = Spy(_gait)
    monkeypatch.setattr(uncertainty, "fixed_point", spy)
    fn(settings, points[1])
    params = spy.calls[0][1]["params"]
    assert params["m_h"] == 11.0 and params["m"] == 6.0
    assert params["slope"] == pytest.approx(math.radians(-2.5))
    fn(by_param, points[0])
    assert spy.calls[-1][1]["params"]["slope"] == pytest.approx(-0.05)


def test_varied_parameters_and_roughness_reach_the_learning(tmp_path, monkeypatch):
    kind, settings, points, fn = plan(
        tmp_path, "uncertainty", "--vary", "m_h=9:11", "--grid", "2", "--steps", "4",
        "--terrain-roughness", "0,0.002", "--param", "a=0.52",
    )  # fmt: skip
    monkeypatch.setattr(uncertainty, "fixed_point", Spy(_gait))
    spy = Spy(_learned)
    monkeypatch.setattr(uncertainty, "pd_ilc", spy)
    for point in points:
        fn(settings, point)
    for point, (args, kwargs) in zip(points, spy.calls, strict=True):
        params, terrain = args[5], kwargs["terrain"]
        assert params["m_h"] == point["m_h"] and params["a"] == 0.52
        assert (terrain is None) == (point["roughness"] == 0)
        if terrain is not None:
            assert terrain.roughness == point["roughness"]


def test_the_gain_scales_reach_the_walking_run(tmp_path, monkeypatch):
    kind, settings, points, fn = plan(
        tmp_path, "walk-gains", "--kp-scale", "0.5,2", "--kd-scale", "0.25,3", "--steps", "2",
        "--param", "m_h=10.2",
    )  # fmt: skip
    spy = Spy(_learned)
    monkeypatch.setattr(walking, "pd_ilc", spy)
    for point in points:
        fn(settings, point)
    kp0, kd0 = np.asarray(settings["kp"]), np.asarray(settings["kd"])
    for point, (args, _) in zip(points, spy.calls, strict=True):
        np.testing.assert_allclose(args[3], point["kp_scale"] * kp0, rtol=1e-15)
        np.testing.assert_allclose(args[4], point["kd_scale"] * kd0, rtol=1e-15)
        assert args[5]["m_h"] == 10.2  # --param reaches every point's run


def test_the_gains_reach_the_linear_law(tmp_path, monkeypatch):
    kind, settings, points, fn = plan(
        tmp_path, "gains", "--plant", "pendulum", "--kp", "0.1,0.7", "--kd", "0.2,0.9",
        "--samples", "5", "--max-power", "5",
    )  # fmt: skip
    spy = Spy(linear.laws.make_law)
    monkeypatch.setattr(linear.laws, "make_law", spy)
    for point in points:
        fn(settings, point)
    for point, (_, kwargs) in zip(points, spy.calls, strict=True):
        assert set(kwargs["kp"]) == {point["kp"]} and set(kwargs["kd"]) == {point["kd"]}


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--vary", "slope=-0.08:-0.07", "--slope-deg", "-3"], ["--vary slope", "--slope-deg"]),
        (["--vary", "slope=-0.08:-0.07", "--param", "slope=-0.05"], ["--vary", "--param slope"]),
        (["--vary", "m=4:6", "--param", "m=5"], ["--vary m=4:6", "--param m=5"]),
        (["--vary", "m=1:2", "--vary", "m=3:4"], ["--vary m", "twice"]),
        (["--param", "slope=-0.05", "--slope-deg", "-3"], ["--slope-deg", "--param slope"]),
    ],
)
@pytest.mark.parametrize("count", [["--grid", "2"], ["--points", "2"]])
def test_flags_contradicting_a_varied_parameter_are_refused(capsys, tmp_path, argv, words, count):
    out = tmp_path / "s.parquet"
    status = main(["sweep", "uncertainty", *argv, *count, "--steps", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert all(w in err for w in words), err
    assert not out.exists()


def test_a_varied_slope_with_learning_is_refused(capsys, tmp_path):
    # Learning follows the walker's slope continuation: a varied slope would not reach it.
    out = tmp_path / "s.parquet"
    argv = ["sweep", "uncertainty", "--vary", "slope=-0.08:-0.07", "--grid", "2"]
    assert main([*argv, "--steps", "4", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--vary slope" in err and "continuation" in err and not out.exists()
