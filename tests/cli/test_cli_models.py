"""Any walker on the command line: `--model`, `--param`, and the events of a gait."""

from __future__ import annotations

import json

import pytest

import generated
from ilc.cli.main import main


def _json(capsys, argv):
    status = main(argv)
    cap = capsys.readouterr()
    assert status == 0, cap.err
    return json.loads(cap.out)


def test_fixed_point_reports_its_events(capsys):
    data = _json(capsys, ["fixed-point", "--json"])
    assert data["model"] == "compass_gait" and data["stable"]
    assert set(data["event_times"]) == {"heel_strike"} == set(data["energy_lost"])
    assert abs(data["event_times"]["heel_strike"] - data["period"]) < 1e-9
    # Down a slope the impact takes exactly what gravity gave over the step (a periodic gait).
    from generated import compass_gait as cg

    p = cg.params(slope=-0.05235987755982989)
    work = (2 * p["m"] + p["m_h"]) * p["g"] * abs(__import__("math").sin(p["slope"]))
    assert abs(data["energy_lost"]["heel_strike"] - work * data["step_length"]) < 1e-8


def test_param_sets_any_parameter_and_is_checked(capsys):
    base = _json(capsys, ["walk", "--steps", "2", "--json"])
    heavy = _json(capsys, ["walk", "--steps", "2", "--param", "m_h=12", "--json"])
    assert heavy["params"]["m_h"] == 12.0 and base["params"]["m_h"] == 10.0
    assert heavy["steps"][0]["t_impact"] != base["steps"][0]["t_impact"]
    assert main(["walk", "--steps", "2", "--param", "mass=3"]) == 2
    assert "unknown parameter 'mass'" in capsys.readouterr().err
    # The slope in radians as a parameter, or in degrees, but not both.
    assert main(["walk", "--steps", "2", "--param", "slope=0.1", "--slope-deg", "-3"]) == 2
    assert "give the slope once" in capsys.readouterr().err
    by_param = _json(capsys, ["walk", "--steps", "1", "--param", "slope=-0.05", "--json"])
    by_deg = _json(capsys, ["walk", "--steps", "1", "--slope-deg", "-2.8647889756541165", "--json"])
    assert by_param["params"]["slope"] == pytest.approx(-0.05, abs=1e-15)
    assert by_param["steps"][0]["t_impact"] == pytest.approx(by_deg["steps"][0]["t_impact"])
    assert main(["walk", "--steps", "1", "--param", "slope=2"]) == 2  # outside |slope| < pi/4
    capsys.readouterr()


def test_other_walkers_need_an_initial_state(capsys):
    assert main(["walk", "--model", "compass_gait_torso", "--steps", "2"]) == 2
    err = capsys.readouterr().err
    assert "no default initial state" in err and "6 numbers: q1, q2, q3" in err
    x0 = "0.2,-0.4,0.0,-0.8,2.1,0.0"
    data = _json(
        capsys, ["walk", "--model", "compass_gait_torso", "--steps", "1", "--x0", x0, "--json"]
    )
    assert data["model"] == "compass_gait_torso" and data["steps_completed"] + data["fell"] >= 1
    assert main(["walk", "--model", "compass_gait_torso", "--steps", "1", "--x0", "1,2,3"]) == 2
    assert "must have 6 entries" in capsys.readouterr().err


def test_models_lists_every_function_including_the_loops(capsys):
    models = {m["name"]: m for m in _json(capsys, ["models", "--json"])["models"]}
    assert set(models) == set(generated.MODEL_NAMES)
    for name, m in models.items():
        assert {"rollout", "rollout_sens"} <= set(m["functions"])
        multi = len(m["phases"]) > 1
        assert ("walk_segment" in m["functions"]) == (m["walker"] and not multi)
        assert ("walk_phase" in m["functions"]) == multi
        for f in m["functions"]:
            assert hasattr(generated.get(name), f), (name, f)
