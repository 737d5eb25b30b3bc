"""The numpy-facing loader: parameters as keywords, shapes, batching and clear errors."""

import numpy as np
import pytest
from conftest import MODELS, model, random_params

import generated

X0 = np.array([0.2, -0.4, -0.8, 2.1])
cg = model("compass_gait")


def sample_args(gen, fname, rng):
    sizes = {"x": gen.n_x, "u": gen.n_u, "q": gen.n_q, "dq": gen.n_q, "h": 1}
    f = getattr(gen, fname)
    return [rng.normal(size=sizes[a]) * 0.3 if sizes[a] > 1 else 0.01 for a in f.arg_names]


@pytest.mark.parametrize("name", MODELS)
def test_every_function_takes_every_parameter(name, rng):
    gen = model(name)
    params = random_params(name, rng)
    for fname in gen.function_names:
        args = sample_args(gen, fname, rng)
        out = getattr(gen, fname)(*args, **params)
        values = out if isinstance(out, tuple) else (out,)
        assert all(np.all(np.isfinite(v)) for v in values), fname


def test_parameters_change_results():
    q = X0[:2]
    assert not np.allclose(cg.gravity(q, slope=-0.05), cg.gravity(q))
    assert not np.allclose(cg.mass_matrix(q, **dict(cg.defaults, m=7.0)), cg.mass_matrix(q))


@pytest.mark.parametrize(
    "bad, message",
    [
        ({"mass": 1.0}, "unknown parameter 'mass'"),
        ({"m": -1.0}, "parameter m = -1 is out of range"),
        ({"m": 0.0}, "must be > 0"),
        ({"a": float("nan")}, "must be finite"),
        ({"slope": 1.0}, "parameter slope"),
        ({"g": "heavy"}, "must be a real number"),
    ],
)
def test_bad_parameters_raise_value_error(bad, message):
    with pytest.raises(ValueError, match=message):
        cg.dynamics(X0, [0, 0], **bad)


def test_hip_mass_may_be_zero_but_not_negative():
    cg.mass_matrix(X0[:2], m_h=0.0)
    with pytest.raises(ValueError, match="m_h"):
        cg.mass_matrix(X0[:2], m_h=-0.1)


@pytest.mark.parametrize(
    "args, message",
    [
        (([0.1, 0.2, 0.3], [0, 0]), r"argument 'x' must have shape \(4,\) or \(N, 4\), got \(3,\)"),
        ((X0, [0, 0, 0]), r"argument 'u' must have shape \(2,\)"),
        ((X0,), "takes 2 array argument"),
        ((np.zeros((3, 4)), np.zeros((2, 2))), "batched arguments disagree"),
        ((np.zeros((2, 2, 4)), [0, 0]), "argument 'x'"),
    ],
)
def test_wrong_shapes_raise_value_error(args, message):
    with pytest.raises(ValueError, match=message):
        cg.dynamics(*args)


def test_non_walker_has_no_impact():
    with pytest.raises(AttributeError, match="declares no contacts"):
        _ = model("pendulum").impact
    with pytest.raises(AttributeError, match="has no function 'nonsense'"):
        _ = cg.nonsense


def test_unknown_model():
    with pytest.raises(ValueError, match="unknown model 'biped9'"):
        generated.get("biped9")


def test_batched_evaluation_equals_single_calls(rng):
    n = 64
    xs = rng.normal(size=(n, 4)) * 0.5
    us = rng.normal(size=(n, 2))
    params = {"slope": -0.03, "m": 4.0}
    dx = cg.dynamics(xs, us, **params)
    dx_bcast = cg.dynamics(xs, us[0], **params)  # unbatched u broadcasts
    mm = cg.mass_matrix(xs[:, :2], **params)
    ke, pe = cg.energy(xs, **params)
    hgt = cg.guard(xs, **params)
    jx = cg.dynamics_jac_x(xs, us, **params)
    assert (
        dx.shape == (n, 4) and mm.shape == (n, 2, 2) and ke.shape == (n,) and jx.shape == (n, 4, 4)
    )
    for i in range(n):
        np.testing.assert_array_equal(dx[i], cg.dynamics(xs[i], us[i], **params))
        np.testing.assert_array_equal(dx_bcast[i], cg.dynamics(xs[i], us[0], **params))
        np.testing.assert_array_equal(mm[i], cg.mass_matrix(xs[i, :2], **params))
        np.testing.assert_array_equal(jx[i], cg.dynamics_jac_x(xs[i], us[i], **params))
        assert (ke[i], pe[i]) == cg.energy(xs[i], **params)
        assert hgt[i] == cg.guard(xs[i], **params)
    steps = cg.rk4_step(xs, us, np.full(n, 0.01))
    np.testing.assert_array_equal(steps[3], cg.rk4_step(xs[3], us[3], 0.01))


def test_outputs_are_fresh_arrays():
    a = cg.dynamics(X0, [0, 0])
    a[:] = 0
    assert np.any(cg.dynamics(X0, [0, 0]) != 0)


def test_rollout_rejects_bad_input():
    with pytest.raises(ValueError, match="n_steps must be a positive integer"):
        cg.rollout(X0, [0, 0], 0.01, 0)
    with pytest.raises(ValueError, match="n_steps must be a positive integer"):
        cg.rollout(X0, [0, 0], 0.01, 2.5)
    with pytest.raises(ValueError, match="step h must be positive"):
        cg.rollout(X0, [0, 0], -0.01, 5)
    with pytest.raises(ValueError, match=r"u must have shape \(2,\) or \(5, 2\)"):
        cg.rollout(X0, np.zeros((4, 2)), 0.01, 5)
    with pytest.raises(ValueError, match="x0 must have shape"):
        cg.rollout(X0[:3], [0, 0], 0.01, 5)
    with pytest.raises(ValueError, match="unknown parameter"):
        cg.rollout(X0, [0, 0], 0.01, 5, gravity=3)


def test_params_helper():
    assert cg.params(slope=-0.05)["slope"] == -0.05
    assert cg.params()["m"] == 5.0 and cg.defaults["m_h"] == 10.0
