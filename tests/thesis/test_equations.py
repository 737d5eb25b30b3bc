"""The generated models against the thesis equations docs/conventions.md marks as right.

Thesis transcriptions of eqs. 3.12, 3.14 and 3.28 live in :mod:`benchmarks.baselines` (they are
also the benchmark baseline); the others are written out here.
"""

import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from conftest import derivation, model, rel_err

from benchmarks import baselines

cg = model("compass_gait")


def cg_params(rng, unit_legs=False):
    p = {
        "m": rng.uniform(2, 8),
        "m_h": rng.uniform(5, 15),
        "g": rng.uniform(5, 12),
        "slope": rng.uniform(-0.1, 0.1),
    }
    p["a"], p["b"] = (0.5, 0.5) if unit_legs else (rng.uniform(0.3, 0.7), rng.uniform(0.3, 0.7))
    return p


def test_mass_matrix_eq_3_12(rng):
    for _ in range(10):
        p, q = cg_params(rng), rng.uniform(-0.6, 0.6, 2)
        assert rel_err(cg.mass_matrix(q, **p), baselines.mass_matrix(q, **p)) < 1e-13


def test_coriolis_eq_3_14_same_c_dq_but_thesis_c_is_not_christoffel(rng):
    """Eq. 3.14 factorises C dq validly, but is not the Christoffel C.

    docs/conventions.md, thesis note 2.
    """
    for _ in range(10):
        p, x = cg_params(rng), rng.uniform(-1, 1, 4)
        q, dq = x[:2], x[2:]
        ours, thesis = cg.coriolis(q, dq, **p), baselines.coriolis_matrix_thesis(q, dq, **p)
        assert rel_err(ours @ dq, thesis @ dq) < 1e-13
        eps = 1e-6
        mdot = (cg.mass_matrix(q + eps * dq, **p) - cg.mass_matrix(q - eps * dq, **p)) / (2 * eps)
        n_ours, n_thesis = mdot - 2 * ours, mdot - 2 * thesis
        assert np.abs(n_ours + n_ours.T).max() < 1e-8
        assert np.abs(n_thesis + n_thesis.T).max() > 1e-2 * np.abs(n_thesis).max()


def test_gravity_eq_3_15_and_3_28(rng):
    for _ in range(10):
        p, q = cg_params(rng), rng.uniform(-0.6, 0.6, 2)
        assert rel_err(cg.gravity(q, **p), baselines.gravity(q, **p)) < 1e-13
        flat = dict(p, slope=0.0)
        assert rel_err(cg.gravity(q, **flat), baselines.gravity(q, **flat)) < 1e-13  # eq. 3.15


def test_dynamics_eq_3_18(rng):
    for _ in range(10):
        p, x, u = cg_params(rng), rng.uniform(-1, 1, 4), rng.normal(size=2)
        assert rel_err(cg.dynamics(x, u, **p), baselines.dynamics(x, u, **p)) < 1e-12


def test_linearisation_eqs_3_48_3_49_exact():
    """M0 and G0 (eqs. 3.48-3.49) hold symbolically for a = b = 1/2.

    docs/conventions.md, thesis note 4.
    """
    d = derivation("compass_gait")
    m, m_h, g, a, b, slope = sp.symbols("m m_h g a b slope", real=True)
    unit = {a: sp.Rational(1, 2), b: sp.Rational(1, 2)}
    m0 = sp.Matrix([[m_h + m / 2, -m / 4], [-m / 4, m / 4]])
    g0 = sp.Matrix([[-(m_h + m) * g, m * g / 2], [m * g / 2, m * g / 2]])
    assert sp.simplify(d.linear_mass_matrix.subs(unit) - m0) == sp.zeros(2, 2)
    assert sp.simplify(d.linear_gravity_matrix.subs(unit) - g0) == sp.zeros(2, 2)


def test_linearize_eqs_3_54_3_55(rng):
    for _ in range(5):
        p = cg_params(rng, unit_legs=True)
        m, m_h, g = p["m"], p["m_h"], p["g"]
        m0 = np.array([[m_h + m / 2, -m / 4], [-m / 4, m / 4]])
        g0 = np.array([[-(m_h + m) * g, m * g / 2], [m * g / 2, m * g / 2]])
        m0_inv = np.linalg.inv(m0)
        a_th = np.block([[np.zeros((2, 2)), np.eye(2)], [-m0_inv @ g0, np.zeros((2, 2))]])
        b_th = np.vstack([np.zeros((2, 2)), m0_inv])
        a, b = cg.linearize(**p)  # about the upright equilibrium q1 = -slope, q2 = 0
        assert rel_err(a, a_th) < 1e-13 and rel_err(b, b_th) < 1e-13


def test_linearize_is_the_taylor_expansion_of_dynamics(rng):
    p = cg_params(rng)
    x_star = np.array([-p["slope"], 0, 0, 0])
    a, b = cg.linearize(**p)
    assert rel_err(cg.dynamics_jac_x(x_star, np.zeros(2), **p), a) < 1e-13
    assert rel_err(cg.dynamics_jac_u(x_star, np.zeros(2), **p), b) < 1e-13


@pytest.mark.parametrize("q2_minus", [0.2, 0.4, 0.6, 0.8, 1.0])
def test_reset_matrix_eq_A_19(q2_minus, rng):
    """Eq. A.19 at the pre-impact inter-leg angle, l = 1 (docs/conventions.md, thesis note 5)."""
    for m, m_h in [(5.0, 10.0), tuple(rng.uniform(1, 12, 2))]:
        q = np.array([-q2_minus / 2, q2_minus])  # on the guard
        r = cg.reset_matrix(q, m=m, m_h=m_h, a=0.5, b=0.5)
        np.testing.assert_allclose(
            r, baselines.reset_matrix_a19(q2_minus, m, m_h), rtol=0, atol=1e-14
        )


def test_impact_eq_3_25_on_the_guard():
    x = np.array([-0.25, 0.5, -1.1, 0.7])
    xp = cg.impact(x)
    np.testing.assert_allclose(xp[:2], -x[:2], atol=1e-16)
    np.testing.assert_allclose(
        xp[2:], baselines.reset_matrix_a19(0.5, 5.0, 10.0) @ x[2:], atol=1e-14
    )


# -- the damped pendulum, section 4.7 ----------------------------------------------------------

PRINTED_A = np.array([[0.9879, 0.0492], [-0.4824, 0.9633]])  # section 4.7, sample time 0.05 s
PRINTED_B = np.array([0.0012, 0.0492])


def zoh(a, b, ts):
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n] = a, b
    e = scipy.linalg.expm(block * ts)
    return e[:n, :n], e[:n, n]


def test_pendulum_linearisation_eq_4_62():
    pend = model("pendulum")
    p = dict(m=0.5, L=1.0, g=9.81, b=0.25)  # Table 4-1
    a, b = pend.linearize(**p)
    np.testing.assert_allclose(a, [[0, 1], [-9.81, -0.25 / 0.5]], atol=1e-15)
    np.testing.assert_allclose(
        b[:, 0], [0, 1 / 0.5], atol=1e-15
    )  # physical 1/(m L^2), as eq. 4.62 writes


def test_pendulum_printed_matrices_use_unit_input():
    """The printed A, B are the ZOH of A with input [0, 1]^T, not [0, 1/(m L^2)]^T.

    docs/conventions.md, thesis note 6.
    """
    pend = model("pendulum")
    a, b_phys = pend.linearize()
    ad, bd_unit = zoh(a, np.array([0.0, 1.0]), 0.05)
    _, bd_phys = zoh(a, b_phys[:, 0], 0.05)
    np.testing.assert_allclose(ad, PRINTED_A, atol=5e-5)
    np.testing.assert_allclose(bd_unit, PRINTED_B, atol=5e-5)
    assert np.abs(bd_phys - PRINTED_B).max() > 1e-2
