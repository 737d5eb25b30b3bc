"""Walkers with several phases (the kneed walker): events, invariants, sensitivities.

The independent reference is SciPy's ``solve_ivp`` (DOP853, event location) on the
lambdified SymPy equations of each phase, with each impact solved by numpy as a KKT system
(:class:`conftest.Reference`).
"""

import json
import math

import numpy as np
import pytest
from conftest import model, pvec, reference
from scipy.integrate import solve_ivp

from generated import _phase_loop
from generated._backends import CasadiFunction
from ilc.sim.hybrid import SimulationOptions, simulate_step, walk
from ilc.sim.inputs import SampledFeedback, ZeroOrderHold
from ilc.sim.poincare import fixed_point, step_map

NAME = "kneed_walker"
kw = model(NAME)
SLOPE = -0.0504  # Hsu Chen (2007)
PARAMS = {"slope": SLOPE}
X0 = np.array(kw.default_state)


def fd_jacobian(f, x, eps=1e-6):
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = eps
        cols.append((f(x + e) - f(x - e)) / (2 * eps))
    return np.array(cols).T


@pytest.fixture(scope="module")
def gait():
    return fixed_point(kw, X0, params=PARAMS)


def reference_step(x0, params):
    """One step with solve_ivp: knee free until the knee straightens, then straight legs."""
    ref, p = reference(NAME), pvec(NAME, params)
    u = np.zeros(kw.n_u)

    def knee(t, x):
        return -x[2] if t > 0.05 else 1.0  # armed once the knee has flexed (as declared)

    knee.terminal, knee.direction = True, -1
    first = solve_ivp(
        lambda t, x: ref.phase_dynamics("knee_free", x, u, p),
        (0, 3),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        events=knee,
    )
    t_knee, x_knee = first.t_events[0][0], first.y_events[0][0]
    x = ref.event_impact("knee_strike", x_knee, p)

    def heel(t, x):
        return ref.foot(x[:3], p)[1] if ref.foot(x[:3], p)[0] > 1e-3 else 1.0

    heel.terminal, heel.direction = True, -1
    second = solve_ivp(
        lambda t, x: ref.phase_dynamics("straight", x, u, p),
        (0, 3),
        x,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        events=heel,
    )
    x_heel = second.y_events[0][0]
    return t_knee, t_knee + second.t_events[0][0], ref.event_impact("heel_strike", x_heel, p)


def test_one_step_agrees_with_solve_ivp_on_the_sympy_equations():
    step = simulate_step(kw, X0, params=PARAMS)
    t_knee, t_heel, x_post = reference_step(X0, PARAMS)
    assert [e.name for e in step.events] == ["knee_strike", "heel_strike"]
    assert step.events[0].time == pytest.approx(t_knee, abs=1e-9)
    assert step.t_impact == pytest.approx(t_heel, abs=1e-9)
    assert np.abs(step.x_post - x_post).max() < 1e-8


def test_events_are_located_on_their_guards():
    step = simulate_step(kw, X0, params=PARAMS)
    knee, heel = step.events
    assert abs(knee.x_pre[2]) < 1e-12 and knee.x_pre[5] > 0  # straightening while extending
    assert knee.x_post[5] == 0.0  # locked
    assert abs(kw.guard(heel.x_pre, **PARAMS)) < 1e-12
    assert heel.x_post[2] == pytest.approx(0.0, abs=1e-12) and heel.x_post[5] == 0.0
    assert knee.time > 0.1  # the released knee did not strike at the start of the step


def test_energy_is_conserved_within_each_phase():
    step = simulate_step(kw, X0, params=PARAMS, options=SimulationOptions(record_trajectory=True))
    ke, pe = (np.asarray(v).ravel() for v in kw.energy(step.x, **PARAMS))
    total = ke + pe
    t_knee = step.events[0].time
    # The knee strike appears twice in the record (before and after its impact).
    cut = int(np.flatnonzero(step.t == t_knee)[-1])
    for part in (total[:cut], total[cut:]):
        assert np.ptp(part) < 1e-9 * abs(part).max()
    assert total[cut - 1] - total[cut] == pytest.approx(step.events[0].energy_lost, rel=1e-12)


def test_impact_losses_balance_the_descent_over_the_passive_gait(gait):
    """Per period the impacts take what gravity gives: m g sin|slope| times the step length."""
    step = gait.step
    params = kw.params(**PARAMS)
    m_total = params["m_h"] + 2 * (params["m_t"] + params["m_s"])
    gain = m_total * params["g"] * math.sin(abs(SLOPE)) * step.step_length
    lost = sum(e.energy_lost for e in step.events)
    assert all(e.energy_lost > 0 for e in step.events)
    assert lost == pytest.approx(gain, rel=1e-9)


def test_passive_gait_is_stable_with_multipliers_from_finite_differences(gait):
    assert gait.stable and gait.residual < 1e-10
    assert 0.4 < gait.step_length < 0.6 and 0.4 < gait.period < 0.8
    fd = fd_jacobian(lambda x: step_map(kw, x, params=PARAMS), gait.state)
    assert np.abs(fd - gait.jacobian).max() < 1e-6
    fd_mult = np.linalg.eigvals(fd)
    for m in gait.multipliers:
        assert np.min(np.abs(fd_mult - m)) < 1e-5


GAIN = 0.02 * np.arange(18.0).reshape(3, 6) / 18


def _inputs():
    rng = np.random.default_rng(3)
    law = SampledFeedback(
        lambda k, t, s: -GAIN @ (s - X0), 0.1, n_u=3, jacobian=lambda k, t, s: -GAIN
    )
    return [ZeroOrderHold(0.05 * rng.normal(size=(12, 3)), 0.07), law]


@pytest.mark.parametrize("step_input", _inputs(), ids=["sampled", "feedback"])
def test_input_sensitivities_through_the_knee_strike(step_input):
    """Samples switch at fixed times, so the knee strike's saltation must refer to them."""
    step = simulate_step(kw, X0, step_input, PARAMS, sensitivities=True)
    fd_x = fd_jacobian(lambda z: simulate_step(kw, z, step_input, PARAMS).x_post, X0)
    assert np.abs(step.sensitivity.post_x0 - fd_x).max() < 1e-6
    if isinstance(step_input, ZeroOrderHold):
        samples = step_input.samples
        for j in (0, 4, len(step.inputs) - 1):  # before, around and after the knee strike

            def post(v, j=j):
                s = samples.copy()
                s[j] = v
                return simulate_step(kw, X0, ZeroOrderHold(s, 0.07), PARAMS).x_post

            assert np.abs(step.sensitivity.post_u[j] - fd_jacobian(post, samples[j])).max() < 1e-6


def test_walk_settles_onto_the_gait(gait):
    result = walk(kw, X0, 30, params=PARAMS)
    assert not result.fell
    assert np.abs(result.steps[-1].x_post - gait.state).max() < 1e-5


def test_casadi_phase_loop_matches_the_compiled_one():
    params = kw.param_vector(**PARAMS)
    for phase in kw.cycle:
        x = (
            X0
            if phase["name"] == "knee_free"
            else simulate_step(kw, X0, params=PARAMS).events[0].x_post
        )
        n_ev = len(phase["events"])
        args = (x, np.zeros(3), 1e-3, params, 900, np.full(n_ev, 1e-3), np.zeros(n_ev, bool), 0.5)

        def backend(fname):
            spec = kw._entry["functions"][fname]
            sizes = [int(np.prod(i["shape"])) for i in spec["inputs"]]
            outs = [int(np.prod(o["shape"])) for o in spec["outputs"]]
            return CasadiFunction(kw.casadi_function(fname), sizes, outs)

        for offset in (0.0, -0.01):  # flat, and a heel strike 1 cm below the ground line
            offsets = np.full(n_ev, offset)
            got = _phase_loop.walk_phase_casadi(
                backend(phase["rk4_step"]), backend(phase["monitor"]), *args, offsets
            )
            want = kw.walk_phase(
                phase["name"],
                *args[:2],
                1e-3,
                900,
                args[5],
                args[6],
                0.5,
                offsets=offsets,
                **PARAMS,
            )
            assert got[2] == want[2] and got[3] == want[3]
            assert len(got[0]) == len(want[0])
            assert np.abs(got[0] - want[0]).max() < 1e-12


def test_without_a_compiler_the_casadi_fallback_gives_the_same_step(tmp_path):
    from conftest import run_python

    code = """
import json, warnings
import numpy as np
from generated import kneed_walker as kw
from ilc.sim.hybrid import simulate_step
warnings.simplefilter("ignore")
step = simulate_step(kw, np.array(kw.default_state), params={"slope": -0.0504}, sensitivities=True)
print(json.dumps({"backend": kw.backend, "x": step.x_post.tolist(),
                  "events": [[e.name, e.time] for e in step.events],
                  "jac": step.sensitivity.post_x0.tolist()}))
"""
    proc = run_python(code, {"CC": "/nonexistent/cc", "ILC_CACHE_DIR": str(tmp_path / "c")})
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    step = simulate_step(kw, X0, params=PARAMS, sensitivities=True)
    assert got["backend"] == "casadi"
    assert [e[0] for e in got["events"]] == [e.name for e in step.events]
    assert (
        np.abs(np.array([e[1] for e in got["events"]]) - [e.time for e in step.events]).max()
        < 1e-12
    )
    assert np.abs(np.array(got["x"]) - step.x_post).max() < 1e-12
    assert np.abs(np.array(got["jac"]) - step.sensitivity.post_x0).max() < 1e-9


def test_bad_phase_loop_arguments_and_overlong_samples_are_refused():
    from ilc.errors import InputError

    args = (X0, np.zeros(3), 1e-3, 10)
    for arm_min, armed, min_hip in (
        (["a"], [False], 0.5),
        ([np.nan], [False], 0.5),
        ([0.0], None, 0.5),
        ([0.0], [False], "x"),
        ([0.0, 0.0], [False, False], 0.5),
    ):
        with pytest.raises(InputError):
            kw.walk_phase("knee_free", *args, arm_min, armed, min_hip, **PARAMS)
    with pytest.raises(InputError, match="no phase 'swing'"):
        kw.walk_phase("swing", *args, [0.0], [False], 0.5)
    with pytest.raises(InputError, match="longer than the step-time limit"):
        simulate_step(kw, X0, ZeroOrderHold(np.zeros((2, 3)), 1e6), PARAMS)
