"""Rough ground: heel strikes on footholds above or below the stance foot's ground line."""

import math

import numpy as np
import pytest
from conftest import model
from scipy.integrate import solve_ivp

from ilc.errors import InputError
from ilc.sim.hybrid import simulate_step, walk
from ilc.sim.terrain import RoughGround

cg, kw = model("compass_gait"), model("kneed_walker")
CG = (cg, np.array([0.2710, -0.5421, -1.0924, 0.7150]), {"slope": math.radians(-3.0)})
KW = (kw, np.array(kw.default_state), {"slope": -0.0504})


def fd_jacobian(f, x, eps=1e-6):
    return np.array([(f(x + e) - f(x - e)) / (2 * eps) for e in eps * np.eye(x.size)]).T


@pytest.mark.parametrize("walker,x0,params", [CG, KW], ids=["compass_gait", "kneed_walker"])
@pytest.mark.parametrize("height", [-0.01, 0.01])
def test_the_heel_strikes_the_foothold(walker, x0, params, height):
    flat = simulate_step(walker, x0, params=params)
    step = simulate_step(walker, x0, params=params, ground_height=height)
    foot = walker.swing_foot(step.x_pre[: walker.n_q], **params)
    assert foot[1] == pytest.approx(height, abs=1e-12) and step.ground_height == height
    # A lower foothold: the foot falls further, later, and faster.
    assert (step.t_impact > flat.t_impact) == (height < 0)
    assert (step.kinetic_pre > flat.kinetic_pre) == (height < 0)
    same = simulate_step(walker, x0, params=params, ground_height=0.0)
    np.testing.assert_array_equal(same.x_post, flat.x_post)


def test_compass_step_onto_a_foothold_against_solve_ivp():
    walker, x0, params = CG
    height = -0.02
    u = np.zeros(2)

    def strike(t, x):
        foot = walker.swing_foot(x[:2], **params)
        return foot[1] - height if foot[0] > 1e-3 else 1.0

    strike.terminal, strike.direction = True, -1
    sol = solve_ivp(
        lambda t, x: walker.dynamics(x, u, **params),
        (0, 3),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        events=strike,
    )
    x_post = walker.impact(sol.y_events[0][0], **params)
    step = simulate_step(walker, x0, params=params, ground_height=height)
    assert step.t_impact == pytest.approx(sol.t_events[0][0], abs=1e-9)
    assert np.abs(step.x_post - x_post).max() < 1e-8


@pytest.mark.parametrize("walker,x0,params", [CG, KW], ids=["compass_gait", "kneed_walker"])
def test_sensitivities_on_a_foothold_match_finite_differences(walker, x0, params):
    step = simulate_step(walker, x0, params=params, sensitivities=True, ground_height=0.008)
    fd = fd_jacobian(
        lambda z: simulate_step(walker, z, params=params, ground_height=0.008).x_post, x0
    )
    assert np.abs(step.sensitivity.post_x0 - fd).max() < 1e-6


def test_rough_ground_is_reproducible_and_bounded():
    a, b = RoughGround(0.005, seed=7), RoughGround(0.005, seed=7)
    late_first = [b(9), b(2)]  # any order of access gives the same sequence
    heights = a.heights(10)
    assert late_first == [heights[9], heights[2]]
    assert np.all(np.abs(heights) <= 0.005) and np.ptp(heights) > 0.002
    assert not np.allclose(RoughGround(0.005, seed=8).heights(10), heights)
    assert np.all(RoughGround(0.0, seed=1).heights(5) == 0.0)
    for bad in (-1e-3, math.nan, "5mm"):
        with pytest.raises(InputError):
            RoughGround(bad)
    with pytest.raises(InputError):
        RoughGround(0.01, seed=-1)


def test_a_walk_on_rough_ground_records_its_footholds():
    walker, x0, params = CG
    terrain = RoughGround(0.002, seed=3)
    result = walk(walker, x0, 20, params=params, terrain=terrain)
    assert result.steps, result.fall
    assert [s.ground_height for s in result.steps] == list(terrain.heights(len(result.steps)))
    flat = walk(walker, x0, 20, params=params)
    assert not np.allclose(result.steps[-1].x_post, flat.steps[-1].x_post)


def test_walk_cli_on_rough_ground_is_reproducible(capsys):
    import json

    from ilc.cli.main import main

    argv = ["walk", "--steps", "4", "--terrain-roughness", "0.005", "--seed", "11", "--json"]
    runs = []
    for _ in range(2):
        assert main(argv) == 0
        runs.append(json.loads(capsys.readouterr().out))
    heights = [s["ground_height"] for s in runs[0]["steps"]]
    assert heights == list(RoughGround(0.005, 11).heights(4))
    assert runs[0] == runs[1]
    with pytest.raises(SystemExit) as info:
        main(["walk", "--steps", "4", "--terrain-roughness", "-0.1"])
    assert info.value.code == 2
