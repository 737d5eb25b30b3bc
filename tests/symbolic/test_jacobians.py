"""CasADi AD Jacobians against SymPy's symbolic Jacobians and central finite differences."""

import functools

import numpy as np
import pytest
import sympy as sp
from conftest import MODELS, derivation, model, pvec, random_params, random_state, rel_err


@functools.cache
def symbolic_jacobians(name):
    d = derivation(name)
    ddq = d.mass_matrix.LUsolve(d.generalised_force)
    dx = sp.Matrix.vstack(d.dq, ddq)
    args = [list(d.x), list(d.u), list(d.params)]
    return (
        sp.lambdify(args, dx.jacobian(d.x), modules="numpy"),
        sp.lambdify(args, dx.jacobian(d.u), modules="numpy"),
    )


def central_difference(f, x, eps=1e-6):
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = eps
        cols.append((f(x + e) - f(x - e)) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("name", ["compass_gait", "pendulum"])
def test_ad_jacobians_match_symbolic(name, rng):
    gen = model(name)
    jx_sym, ju_sym = symbolic_jacobians(name)
    for _ in range(5):
        params = random_params(name, rng)
        p = pvec(name, params)
        x, u = random_state(name, rng), rng.normal(size=gen.n_u)
        assert (
            rel_err(gen.dynamics_jac_x(x, u, **params), np.array(jx_sym(x, u, p), dtype=float))
            < 1e-12
        )
        ju = gen.dynamics_jac_u(x, u, **params).reshape(gen.n_x, gen.n_u)
        assert rel_err(ju, np.array(ju_sym(x, u, p), dtype=float)) < 1e-12


@pytest.mark.parametrize("name", MODELS)
def test_ad_jacobians_match_finite_differences(name, rng):
    gen = model(name)
    for _ in range(5):
        params = random_params(name, rng)
        x, u = random_state(name, rng), rng.normal(size=gen.n_u)
        fd_x = central_difference(lambda z, u=u, params=params: gen.dynamics(z, u, **params), x)
        fd_u = central_difference(
            lambda z, x=x, params=params: gen.dynamics(x, z, **params), u
        ).reshape(gen.n_x, gen.n_u)
        assert rel_err(gen.dynamics_jac_x(x, u, **params), fd_x) < 1e-7
        assert rel_err(gen.dynamics_jac_u(x, u, **params).reshape(gen.n_x, gen.n_u), fd_u) < 1e-7
