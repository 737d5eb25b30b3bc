"""Physical invariants of every derived model: skew-symmetry, energy, impact momentum."""

import numpy as np
import pytest
import sympy as sp
from conftest import (
    MODELS,
    WALKERS,
    derivation,
    guard_state,
    model,
    pvec,
    random_params,
    random_state,
    reference,
)


@pytest.mark.parametrize("name", MODELS)
def test_mdot_minus_2c_is_skew_symmetric_exactly(name):
    d = derivation(name)
    mdot = sum(
        (d.mass_matrix.diff(qi) * dqi for qi, dqi in zip(d.q, d.dq, strict=True)),
        sp.zeros(d.n, d.n),
    )
    n_mat = mdot - 2 * d.coriolis_matrix
    assert (n_mat + n_mat.T).applyfunc(lambda e: sp.simplify(sp.expand(e))) == sp.zeros(d.n, d.n)


@pytest.mark.parametrize("name", MODELS)
def test_mdot_minus_2c_is_skew_symmetric_in_generated_code(name, rng):
    gen = model(name)
    n = gen.n_q
    for _ in range(5):
        params = random_params(name, rng)
        x = random_state(name, rng)
        q, dq = x[:n], x[n:]
        eps = 1e-6
        mdot = (
            gen.mass_matrix(q + eps * dq, **params) - gen.mass_matrix(q - eps * dq, **params)
        ) / (2 * eps)
        skew = mdot - 2 * gen.coriolis(q, dq, **params)
        assert np.abs(skew + skew.T).max() < 1e-7 * max(1.0, np.abs(skew).max())
        if n > 1:  # non-trivial: the test would catch a wrong C (a 1-DOF skew matrix is 0)
            assert np.abs(skew).max() > 1e-3


@pytest.mark.parametrize("name", MODELS)
def test_equilibrium_is_an_equilibrium(name, rng):
    gen = model(name)
    params = random_params(name, rng)
    q_star = np.array(
        [
            float(e.subs({s.symbol: params[s.name] for s in reference(name).mech.parameters}))
            for e in reference(name).mech.equilibrium
        ]
    )
    x_star = np.concatenate([q_star, np.zeros(gen.n_q)])
    assert np.abs(gen.dynamics(x_star, np.zeros(gen.n_u), **params)).max() < 1e-12


@pytest.mark.parametrize("name", MODELS)
def test_passive_swing_conserves_energy(name, rng):
    gen = model(name)
    params = random_params(name, rng)
    if "b" in params and name == "pendulum":
        params["b"] = 0.0  # undamped for conservation
    x0 = random_state(name, rng, scale=0.5)
    traj = gen.rollout(x0, np.zeros(gen.n_u), 1e-4, 5000, **params)  # 0.5 s
    ke, pe = gen.energy(traj, **params)
    e = ke + pe
    assert np.abs(e - e[0]).max() < 1e-9 * max(1.0, abs(e[0]))
    assert np.ptp(ke) > 1e-2  # energy really moves between kinetic and potential


@pytest.mark.parametrize("name", MODELS)
def test_power_balance_when_actuated(name, rng):
    """dE/dt = dq . (B u - D dq), with dE/dt from finite differences of the generated energy."""
    gen = model(name)
    n = gen.n_q
    for _ in range(5):
        params = random_params(name, rng)
        x, u = random_state(name, rng), rng.normal(size=gen.n_u) * 3
        f = gen.dynamics(x, u, **params)
        eps = 1e-6
        grad = np.array(
            [
                (sum(gen.energy(x + eps * e, **params)) - sum(gen.energy(x - eps * e, **params)))
                / (2 * eps)
                for e in np.eye(gen.n_x)
            ]
        )
        power = x[n:] @ (
            gen.input_matrix(x[:n], **params) @ u
            - reference(name).damping(pvec(name, params)) @ x[n:]
        )
        assert abs(grad @ f - power) < 1e-6 * max(1.0, abs(power))


@pytest.mark.parametrize("name", WALKERS)
def test_impact_conserves_angular_momentum_about_the_impact_point(name, rng):
    ref, gen = reference(name), model(name)
    n = gen.n_q
    for _ in range(8):
        params = random_params(name, rng)
        p = pvec(name, params)
        xm = guard_state(name, rng)
        xp = gen.impact(xm, **params)
        before = ref.angular_momentum(xm, p, about=ref.foot(xm[:n], p))
        after = ref.angular_momentum(xp, p, about=np.zeros(2))  # new stance foot = impact point
        tol = 1e-11 if name == "five_link" else 1e-12  # its impact solve: test_generated_vs_sympy
        assert abs(after - before) < tol * max(1.0, abs(before))
        # The trailing leg (old stance leg, new swing leg) keeps its momentum about the hip:
        # the bodies named stance_* before the impact, swing_* after it.
        hip_m, hip_p = gen.hip_position(xm[:n], **params), gen.hip_position(xp[:n], **params)
        stance = [b for b in ref.bodies if b.startswith("stance_")]
        swing = ["swing_" + b[len("stance_") :] for b in stance]
        lead = ref.angular_momentum(xm, p, about=hip_m, bodies=stance)
        trail = ref.angular_momentum(xp, p, about=hip_p, bodies=swing)
        assert abs(trail - lead) < tol * max(1.0, abs(lead))


@pytest.mark.parametrize("name", WALKERS)
def test_impact_dissipates_and_relabels(name, rng):
    gen = model(name)
    for _ in range(8):
        params = random_params(name, rng)
        params["slope"] = 0.0
        xm = guard_state(name, rng)
        xp = gen.impact(xm, **params)
        ke_m, pe_m = gen.energy(xm, **params)
        ke_p, pe_p = gen.energy(xp, **params)
        assert ke_p <= ke_m + 1e-12
        assert abs(pe_p - pe_m) < 1e-12 * pe_m  # same configuration, both feet on flat ground
        np.testing.assert_allclose(
            xp[:2], -xm[:2], atol=1e-15
        )  # q+ = -q- on the guard (thesis eq. 3.20)
        assert abs(gen.guard(xp, **params)) < 1e-12  # the old stance foot is on the ground too
