"""The generated C agrees with SymPy's lambdify of the same expressions (1e-12 relative)."""

import numpy as np
import pytest
from conftest import (
    MODELS,
    WALKERS,
    guard_state,
    model,
    pvec,
    random_params,
    random_state,
    reference,
    rel_err,
)

TOL = 1e-12
# The impact solves the pinned-foot inertia through CasADi's symbolic QR, against numpy's
# pivoted LU of the KKT system. For the five-link walker (condition number ~1e3) the generated
# solve is only good to ~1e-11: a known accuracy gap, kept visible by a wider bound for it alone.
IMPACT_TOL = {"five_link": 1e-10}
SAMPLES = 12


@pytest.mark.parametrize("name", MODELS)
def test_equations_of_motion_match_sympy(name, rng):
    ref, gen = reference(name), model(name)
    n = gen.n_q
    for _ in range(SAMPLES):
        params = random_params(name, rng)
        p = pvec(name, params)
        x = random_state(name, rng)
        u = rng.normal(size=gen.n_u)
        q, dq = x[:n], x[n:]
        assert rel_err(gen.mass_matrix(q, **params).reshape(n, n), ref.mass_matrix(q, p)) < TOL
        assert rel_err(gen.coriolis(q, dq, **params).reshape(n, n), ref.coriolis(q, dq, p)) < TOL
        assert rel_err(gen.gravity(q, **params), ref.gravity(q, p)) < TOL
        assert rel_err(gen.input_matrix(q, **params).reshape(n, -1), ref.input_matrix(q, p)) < TOL
        assert rel_err(gen.dynamics(x, u, **params), ref.dynamics(x, u, p)) < TOL
        assert rel_err(gen.energy(x, **params), ref.energy(x, p)) < TOL
        a, b = gen.linearize(**params)
        a_ref, b_ref = ref.linearize(p)
        assert rel_err(a, a_ref) < TOL and rel_err(b.reshape(b_ref.shape), b_ref) < TOL


@pytest.mark.parametrize("name", WALKERS)
def test_guard_and_impact_match_numpy_impulse_solve(name, rng):
    ref, gen = reference(name), model(name)
    n = gen.n_q
    for _ in range(SAMPLES):
        params = random_params(name, rng)
        p = pvec(name, params)
        x = random_state(name, rng)
        assert abs(gen.guard(x, **params) - ref.guard(x, p)) < TOL * max(1.0, abs(ref.guard(x, p)))
        xm = guard_state(name, rng)
        reset = gen.reset_matrix(xm[:n], **params)
        tol = IMPACT_TOL.get(name, TOL)
        assert rel_err(reset, ref.reset_matrix(xm[:n], p)) < tol
        assert rel_err(gen.impact(xm, **params), ref.impact(xm, p)) < tol


@pytest.mark.parametrize("name", MODELS)
def test_rk4_step_matches_numpy_rk4_of_reference(name, rng):
    ref, gen = reference(name), model(name)
    params = random_params(name, rng)
    p = pvec(name, params)
    x, u, h = random_state(name, rng), rng.normal(size=gen.n_u), 1e-2
    k1 = ref.dynamics(x, u, p)
    k2 = ref.dynamics(x + h / 2 * k1, u, p)
    k3 = ref.dynamics(x + h / 2 * k2, u, p)
    k4 = ref.dynamics(x + h * k3, u, p)
    expected = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert rel_err(gen.rk4_step(x, u, h, **params), expected) < TOL


@pytest.mark.parametrize("name", MODELS)
def test_rollout_is_the_chain_of_rk4_steps(name, rng):
    gen = model(name)
    params = random_params(name, rng)
    x0 = random_state(name, rng, scale=0.5)
    steps, h = 50, 2e-3
    us = rng.normal(size=(steps, gen.n_u))
    for u in (us[0], us):
        traj = gen.rollout(x0, u, h, steps, **params)
        assert traj.shape == (steps + 1, gen.n_x)
        x = x0.copy()
        for k in range(steps):
            x = gen.rk4_step(x, u if u.ndim == 1 else u[k], h, **params)
            np.testing.assert_array_equal(traj[k + 1], x)  # same compiled step, same bits
