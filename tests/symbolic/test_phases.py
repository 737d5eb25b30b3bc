"""The generated functions of every phase and event of every walker, against numpy + SymPy.

For a one-phase walker the cycle is its swing phase and heel strike (functions ``dynamics``,
``guard``, ``impact``); a multi-phase walker (the kneed walker) adds per-phase dynamics,
per-event guards and resets, and the monitors of the compiled phase loop. The references are
the lambdified SymPy inertia and a numpy KKT solve of each impact with every held coordinate
as a constraint row (:class:`conftest.Reference`), independent of the reduced SPD form that
the generated code solves.
"""

import numpy as np
import pytest
import sympy as sp
from conftest import WALKERS, model, pvec, random_params, random_state, reference, rel_err

TOL = 1e-12
IMPACT_TOL = {"five_link": 1e-10}  # see test_generated_vs_sympy
SAMPLES = 8


def _event(gen, phase, event):
    return next(e for e in gen.phase(phase)["events"] if e["name"] == event)


def _events(name):
    return [(ph, ev) for ph in model(name).cycle for ev in ph["events"]]


CASES = [(n, ph["name"], ev["name"]) for n in WALKERS for ph, ev in _events(n)]


@pytest.mark.parametrize("name", WALKERS)
def test_cycle_is_declared_consistently(name):
    gen = model(name)
    names = [ph["name"] for ph in gen.cycle]
    heel = [ev for _, ev in _events(name) if ev["name"] == "heel_strike"]
    assert len(heel) == 1 and heel[0]["functions"]["impact"] == "impact"
    for ph in gen.cycle:
        for key in ("dynamics", "rk4_step", "rk4_step_sens"):
            assert ph[key] in gen.function_names
        for ev in ph["events"]:
            assert ev["next_phase"] in names
            assert set(ev["functions"].values()) <= set(gen.function_names)
    if len(gen.cycle) > 1:
        assert all(ph["monitor"] in gen.function_names for ph in gen.cycle)


@pytest.mark.parametrize("name,phase,event", CASES)
def test_event_reset_matches_numpy_kkt(name, phase, event, rng):
    ref, gen = reference(name), model(name)
    ev = _event(gen, phase, event)
    n, tol = gen.n_q, IMPACT_TOL.get(name, TOL)
    for _ in range(SAMPLES):
        params = random_params(name, rng)
        p = pvec(name, params)
        x = random_state(name, rng)
        reset = getattr(gen, "reset_matrix" + ("" if event == "heel_strike" else "_" + event))
        assert rel_err(reset(x[:n], **params), ref.event_reset_matrix(event, x[:n], p)) < tol
        got = getattr(gen, ev["functions"]["impact"])(x, **params)
        assert rel_err(got, ref.event_impact(event, x, p)) < tol


@pytest.mark.parametrize("name,phase,event", CASES)
def test_resets_leave_held_coordinates_at_rest(name, phase, event, rng):
    """Post-impact velocities of the held coordinates are zero, in the new labels too."""
    ref, gen = reference(name), model(name)
    held = ref.events[event]["held"]
    relabel = ref.events[event]["relabel"]
    n = gen.n_q
    for _ in range(SAMPLES):
        params = random_params(name, rng)
        x = random_state(name, rng)
        x_plus = getattr(gen, _event(gen, phase, event)["functions"]["impact"])(x, **params)
        dq_pre_labels = np.linalg.solve(relabel, x_plus[n:])
        assert np.all(np.abs(dq_pre_labels[held]) < 1e-12 * (1 + np.abs(x[n:]).max()))


@pytest.mark.parametrize("name", WALKERS)
def test_phase_dynamics_match_restricted_equations(name, rng):
    ref, gen = reference(name), model(name)
    for ph in gen.cycle:
        for _ in range(SAMPLES):
            params = random_params(name, rng)
            p = pvec(name, params)
            x, u = random_state(name, rng), rng.normal(size=gen.n_u)
            got = getattr(gen, ph["dynamics"])(x, u, **params)
            assert rel_err(got, ref.phase_dynamics(ph["name"], x, u, p)) < TOL


@pytest.mark.parametrize("name", [n for n in WALKERS if len(model(n).cycle) > 1])
def test_phase_monitor_and_rk4_guard(name, rng):
    """The monitor's signed guards are the event guards; rk4_guard is the guard after a step
    of the phase's own RK4, and its h-derivative matches a central difference."""
    gen = model(name)
    for ph in gen.cycle:
        for _ in range(SAMPLES):
            params = random_params(name, rng)
            x, u, h = random_state(name, rng, 0.5), rng.normal(size=gen.n_u), 3e-3
            mon = getattr(gen, ph["monitor"])(x, **params)
            assert mon[0] == pytest.approx(gen.hip_position(x[: gen.n_q], **params)[1], abs=1e-14)
            step = getattr(gen, ph["rk4_step"])
            for i, ev in enumerate(ph["events"]):
                guard = getattr(gen, ev["functions"]["guard"])
                assert mon[1 + 2 * i] == pytest.approx(-ev["direction"] * guard(x, **params))
                val, slope = getattr(gen, ev["functions"]["rk4_guard"])(x, u, h, **params)
                assert val == pytest.approx(guard(step(x, u, h, **params), **params), abs=1e-13)
                e = 1e-6
                fd = (
                    guard(step(x, u, h + e, **params), **params)
                    - guard(step(x, u, h - e, **params), **params)
                ) / (2 * e)
                assert slope == pytest.approx(fd, rel=1e-6, abs=1e-8)


def _central(f, x, eps=1e-6):
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = eps
        cols.append((np.atleast_1d(f(x + e)) - np.atleast_1d(f(x - e))) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("name", WALKERS)
def test_event_and_phase_jacobians_match_finite_differences(name, rng):
    """AD Jacobians of every event's guard and reset and every phase's RK4 step."""
    gen = model(name)
    params = random_params(name, rng)
    x, u, h = random_state(name, rng, 0.5), rng.normal(size=gen.n_u), 2e-3
    for ph in gen.cycle:
        x_next, jx, ju = getattr(gen, ph["rk4_step_sens"])(x, u, h, **params)
        step = getattr(gen, ph["rk4_step"])
        assert rel_err(x_next, step(x, u, h, **params)) < 1e-15
        assert rel_err(jx, _central(lambda z, step=step: step(z, u, h, **params), x)) < 1e-7
        # dx/du is O(h^2) small: central differences carry ~1e-7 of its scale in rounding.
        assert rel_err(ju, _central(lambda v, step=step: step(x, v, h, **params), u, 1e-4)) < 1e-6
        for ev in ph["events"]:
            fns = {k: getattr(gen, v) for k, v in ev["functions"].items()}
            # The five-link reset is good to ~1e-11 (test_generated_vs_sympy): wider steps.
            fd = _central(lambda z, fns=fns: fns["impact"](z, **params), x, 1e-4)
            assert rel_err(fns["impact_jac"](x, **params), fd) < 1e-6
            fd_g = _central(lambda z, fns=fns: fns["guard"](z, **params), x).ravel()
            assert rel_err(fns["guard_jac"](x, **params).ravel(), fd_g) < 1e-7


BAD_CYCLES = {
    "unknown next phase": lambda E, P, q, foot: (P("a", (E("heel_strike", foot[1], "b"),)),),
    "two heel strikes": lambda E, P, q, foot: (
        P("a", (E("heel_strike", foot[1], "b"),)),
        P("b", (E("heel_strike", foot[1], "a"),)),
    ),
    "no heel strike": lambda E, P, q, foot: (P("a", (E("knee", -q[1], "a"),)),),
    "bad direction": lambda E, P, q, foot: (P("a", (E("heel_strike", foot[1], "a", 0),)),),
    "event lock of an unknown coordinate": lambda E, P, q, foot: (
        P("a", (E("heel_strike", foot[1], "a", locks=(sp.Symbol("z"),)),)),
    ),
    "lock of an unknown coordinate": lambda E, P, q, foot: (
        P("a", (E("heel_strike", foot[1], "a"),), locks=((sp.Symbol("z"), 0),)),
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_CYCLES))
def test_inconsistent_cycles_are_refused_at_declaration(case):
    import dataclasses

    from symbolic.mechanism import Event, Phase
    from symbolic.models import load

    base = load("compass_gait")
    walking = dataclasses.replace(
        base.walking,
        phases=BAD_CYCLES[case](Event, Phase, base.coordinates, base.walking.swing_foot),
    )
    with pytest.raises(ValueError, match="model compass_gait"):
        dataclasses.replace(base, walking=walking)
