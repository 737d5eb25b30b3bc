"""The RABBIT five-link walker, checked by hand: geometry, potential, input map, relabelling."""

import numpy as np
import pytest
import sympy as sp
from conftest import model

from symbolic.models import five_link as fl

GEN = model("five_link")
P = {p.name: p.default for p in GEN.parameters}
SUBS = {p.symbol: p.default for p in fl.PARAMETERS}
Q = sp.Matrix(fl.MODEL.coordinates)
POINTS = ("stance_knee", "hip", "head", "swing_knee", "swing_foot")


def _points(q):
    """Joint positions from the model module's expressions, evaluated with SymPy."""
    subs = {**SUBS, **dict(zip(fl.MODEL.coordinates, map(float, q), strict=True))}
    return {
        name: np.array([float(c.subs(subs)) for c in getattr(fl, name)], dtype=float)
        for name in POINTS
    }


def test_q_zero_is_standing_straight():
    q = np.zeros(5)
    pts = _points(q)
    height = P["l_t"] + P["l_f"]
    np.testing.assert_allclose(pts["stance_knee"], [0, P["l_t"]], atol=1e-15)
    np.testing.assert_allclose(pts["hip"], [0, height], atol=1e-15)
    np.testing.assert_allclose(pts["head"], [0, height + P["l_T"]], atol=1e-15)
    np.testing.assert_allclose(pts["swing_knee"], [0, P["l_t"]], atol=1e-15)
    np.testing.assert_allclose(pts["swing_foot"], [0, 0], atol=1e-15)
    np.testing.assert_allclose(GEN.hip_position(q, **P), [0, height], atol=1e-15)
    np.testing.assert_allclose(GEN.swing_foot(q, **P), [0, 0], atol=1e-15)
    assert abs(GEN.guard(np.zeros(10), **P)) < 1e-15


def test_signs_of_the_coordinates():
    th = 0.3
    # Stance tibia leaning anticlockwise: the knee moves to -x.
    k = _points([th, 0, 0, 0, 0])["stance_knee"]
    np.testing.assert_allclose(k, P["l_t"] * np.array([-np.sin(th), np.cos(th)]), atol=1e-15)
    # Torso upright at q3 = 0 whatever the stance femur; q3 > 0 leans it anticlockwise.
    pts = _points([0.2, -0.5, 0, 0.1, 0.4])
    up = (pts["head"] - pts["hip"]) / P["l_T"]
    femur = (pts["hip"] - pts["stance_knee"]) / P["l_f"]
    np.testing.assert_allclose(up, femur, atol=1e-15)
    pts = _points([0, 0, th, 0, 0])
    np.testing.assert_allclose(
        pts["head"] - pts["hip"], P["l_T"] * np.array([-np.sin(th), np.cos(th)]), atol=1e-15
    )
    # Swing femur forward (q4 < 0 swings the knee to +x, as the compass gait's q2).
    pts = _points([0, 0, 0, -th, 0])
    hip = pts["hip"]
    np.testing.assert_allclose(
        pts["swing_knee"], hip + P["l_f"] * np.array([np.sin(-th), -np.cos(-th)]), atol=1e-15
    )
    np.testing.assert_allclose(
        pts["swing_foot"],
        hip + (P["l_f"] + P["l_t"]) * np.array([np.sin(-th), -np.cos(-th)]),
        atol=1e-15,
    )


def test_potential_energy_at_rest_by_hand():
    m_T, m_f, m_t = P["m_T"], P["m_f"], P["m_t"]
    l_t, l_f = P["l_t"], P["l_f"]
    heights = [
        (m_t, l_t - P["c_t"]),  # stance tibia: c_t below the knee
        (m_f, l_t + l_f - P["c_f"]),  # stance femur: c_f below the hip
        (m_T, l_t + l_f + P["c_T"]),  # torso: c_T above the hip
        (m_f, l_t + l_f - P["c_f"]),
        (m_t, l_t - P["c_t"]),
    ]
    expected = P["g"] * sum(m * y for m, y in heights)
    ke, pe = GEN.energy(np.zeros(10), **P)
    assert ke == 0.0
    assert abs(pe - expected) < 1e-12 * expected


def test_input_map_is_equal_and_opposite_joint_torques():
    """In absolute link angles each motor torque is +u on one body and -u on its neighbour."""
    # th = T q: stance tibia, stance femur, torso, swing femur, swing tibia.
    t = np.array(
        [[1, 0, 0, 0, 0], [1, 1, 0, 0, 0], [1, 1, 1, 0, 0], [1, 1, 0, 1, 0], [1, 1, 0, 1, 1]],
        dtype=float,
    )
    angles = [
        fl.th_stance_tibia,
        fl.th_stance_femur,
        fl.th_torso,
        fl.th_swing_femur,
        fl.th_swing_tibia,
    ]
    np.testing.assert_array_equal(np.array(sp.Matrix(angles).jacobian(Q), dtype=float), t)
    rng = np.random.default_rng(3)
    b = GEN.input_matrix(rng.uniform(-1, 1, 5), **P).reshape(5, 4)
    b_abs = np.linalg.solve(t.T, b)  # generalised forces on the absolute angles
    expected = np.array(
        [
            # knee_stance, hip_stance, hip_swing, knee_swing
            [-1, 0, 0, 0],  # stance tibia
            [1, -1, 0, 0],  # stance femur
            [0, 1, -1, 0],  # torso
            [0, 0, 1, -1],  # swing femur
            [0, 0, 0, 1],  # swing tibia
        ],
        dtype=float,
    )
    np.testing.assert_allclose(b_abs, expected, atol=1e-15)
    assert np.abs(b[0]).max() == 0.0  # internal torques: nothing on the unactuated ankle
    assert GEN.input_names == ("u_knee_stance", "u_hip_stance", "u_hip_swing", "u_knee_swing")


def test_relabelling_is_an_involution():
    r = np.array(fl.RELABEL, dtype=float)
    np.testing.assert_array_equal(r @ r, np.eye(5))


def test_relabelling_swaps_the_feet_in_the_same_configuration():
    rng = np.random.default_rng(7)
    r = np.array(fl.RELABEL, dtype=float)
    for _ in range(5):
        q = rng.uniform(-0.6, 0.6, 5)
        old, new = _points(q), _points(r @ q)
        foot = old["swing_foot"]  # the new stance foot, the new origin
        np.testing.assert_allclose(new["hip"], old["hip"] - foot, atol=1e-14)
        np.testing.assert_allclose(new["head"], old["head"] - foot, atol=1e-14)
        np.testing.assert_allclose(new["stance_knee"], old["swing_knee"] - foot, atol=1e-14)
        np.testing.assert_allclose(new["swing_knee"], old["stance_knee"] - foot, atol=1e-14)
        np.testing.assert_allclose(new["swing_foot"], -foot, atol=1e-14)


def test_heel_strike_of_a_symmetric_stance():
    """Mirror-image legs: the swing foot is on the ground ahead, and the impact swaps q."""
    q1, knee, torso = -0.25, 0.15, 0.1
    q = np.array([q1, knee, torso, -2 * (q1 + knee), knee])
    foot = GEN.swing_foot(q, **P)
    assert abs(foot[1]) < 1e-15 and foot[0] > 0.2
    xm = np.concatenate([q, [1.0, -0.5, 0.2, 0.5, -0.3]])
    xp = GEN.impact(xm, **P)
    np.testing.assert_allclose(xp[:5], [-q1, -knee, torso - q[3], -q[3], -knee], atol=1e-15)
    assert abs(GEN.guard(xp, **P)) < 1e-15
    ke_m, _ = GEN.energy(xm, **P)
    ke_p, _ = GEN.energy(xp, **P)
    assert ke_p < ke_m


@pytest.mark.parametrize("slope", [0.0])
def test_passive_rollout_conserves_energy(slope):
    x0 = np.array([0.02, -0.01, 0.01, 0.03, -0.02, 0.1, -0.1, 0.05, 0.2, -0.1])
    params = dict(P, slope=slope)
    traj = GEN.rollout(x0, np.zeros(4), 1e-4, 3000, **params)  # 0.3 s
    ke, pe = GEN.energy(traj, **params)
    e = ke + pe
    assert np.abs(e - e[0]).max() < 1e-9 * abs(e[0])
    assert np.ptp(ke) > 1e-3  # it moves
    hip_y = np.array([GEN.hip_position(x[:5], **params)[1] for x in traj[::100]])
    assert hip_y.min() > 0.7  # still standing (near upright)
