"""The generated rigid-body quantities of every walker against Pinocchio.

Pinocchio is an independent rigid-body library: the models (``pinocchio_walkers.py``) are
built in the tests from the parameters alone, with Pinocchio's own revolute/prismatic joints
and spatial inertias, never from our SymPy expressions or the generated code.

Compared, at random states and random parameters within their ranges, to 1e-10 relative to
a physical scale of each quantity: the mass matrix (CRBA), the Christoffel Coriolis matrix
and ``C dq + G`` (RNEA at zero acceleration), ``G``, the forward dynamics (ABA, and ABA of
the reduced model for a phase with locked joints), the kinetic energy, potential-energy
differences, the hip, swing-foot and skeleton positions, and every impact map: the heel
strike, a plastic no-slip impact solved on a floating-base model (prismatic x, prismatic y,
then the chain) as a KKT system with the held joints locked, then relabelled, against
``impact`` and ``reset_matrix``; a lock event (a knee strike), the fixed-base KKT system that
brings the locked joints to rest, against ``impact_<event>`` and ``reset_matrix_<event>``.

Every walker in ``generated/manifest.json`` is checked; one without a Pinocchio builder is
skipped with the reason, and the shipped walkers are required to have theirs.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_walkers import (
    WALKERS,
    WORLD,
    heel_strike,
    length_scale,
    mass_matrix,
    plastic_impact,
    point,
)

import generated

TOL = 1e-10
N_SAMPLES = 25
SHIPPED_WALKERS = ("compass_gait", "compass_gait_torso", "five_link", "kneed_walker")

# -- the walkers ---------------------------------------------------------------------------

_MANIFEST = generated.manifest()["models"]
MANIFEST_WALKERS = tuple(n for n, e in _MANIFEST.items() if e["walking"])


def _param(name, *rest):
    """A case of walker ``name``, skipped (with the reason) if it has no Pinocchio builder."""
    if name in WALKERS:
        return pytest.param(name, *rest)
    reason = f"no Pinocchio builder for {name}: add one in tests/symbolic/pinocchio_walkers.py"
    return pytest.param(name, *rest, marks=pytest.mark.skip(reason=reason))


def _events(name, contact):
    """``(phase, event)`` manifest entries of walker ``name``, with or without a contact."""
    return [
        (phase, event)
        for phase in _MANIFEST[name]["cycle"]
        for event in phase["events"]
        if event["contact"] == contact
    ]


CASES = [_param(n) for n in MANIFEST_WALKERS]
LOCKED_PHASES = [
    _param(n, ph["name"]) for n in MANIFEST_WALKERS for ph in _MANIFEST[n]["cycle"] if ph["locks"]
]
LOCK_EVENTS = [_param(n, e["name"]) for n in MANIFEST_WALKERS for _, e in _events(n, False)]


def _indices(name, coordinates):
    return tuple(_MANIFEST[name]["coordinates"].index(c) for c in coordinates)


# -- sampling and evaluation ----------------------------------------------------------------


def random_params(gen, rng) -> dict:
    """Random parameters inside their declared ranges: a bounded one (the slope) uniformly
    over its open interval, a zero default uniformly in [0, 1], others 0.5-1.5 x default."""
    out = {}
    for p in gen.parameters:
        if np.isfinite(p.lower) and np.isfinite(p.upper):
            width = p.upper - p.lower
            value = rng.uniform(p.lower + 0.01 * width, p.upper - 0.01 * width)
        elif p.default == 0:
            value = rng.uniform(0.0, 1.0)
        else:
            value = p.default * rng.uniform(0.5, 1.5)
        assert value > p.lower or (value == p.lower and not p.lower_open)
        out[p.name] = float(value)
    return out


def random_state(gen, rng):
    n = gen.n_q
    return rng.uniform(-0.8, 0.8, n), rng.uniform(-2.5, 2.5, n)


def samples(name, rng, n=N_SAMPLES):
    """``(gen, params, pinocchio model, data, q, dq)`` at random parameters and states."""
    gen = generated.get(name)
    for _ in range(n):
        params = random_params(gen, rng)
        model = WALKERS[name].build(params, False)
        q, dq = random_state(gen, rng)
        yield gen, params, model, model.createData(), q, dq


def force_scale(model, data, q, dq, tau, params):
    """Joint forces of these speeds, these torques and the robot leaning one length out."""
    return (
        np.linalg.norm(pin.rnea(model, data, q, dq, np.zeros(model.nv)))
        + np.linalg.norm(tau)
        + pin.computeTotalMass(model) * params["g"] * length_scale(model, data, q)
    )


class Worst:
    """Largest scaled error seen per (model, quantity); printed with ``pytest -s``."""

    errors: dict = {}

    @classmethod
    def check(cls, name, what, actual, expected, scale):
        err = float(np.max(np.abs(np.asarray(actual) - np.asarray(expected))) / scale)
        key = (name, what)
        cls.errors[key] = max(cls.errors.get(key, 0.0), err)
        assert err < TOL, f"{name}: {what} differs from Pinocchio by {err:.3e} (scaled)"


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    print("\nworst scaled errors against Pinocchio:")
    for (name, what), err in sorted(Worst.errors.items()):
        print(f"  {name:20s} {what:34s} {err:.2e}")


# -- coverage -------------------------------------------------------------------------------


def test_the_shipped_walkers_have_pinocchio_builders():
    """Coverage cannot drop silently: a walker without a builder is only skipped."""
    missing = [n for n in SHIPPED_WALKERS if n not in WALKERS]
    assert not missing, f"no Pinocchio builder for shipped walkers {missing}"
    absent = [n for n in SHIPPED_WALKERS if n not in MANIFEST_WALKERS]
    assert not absent, f"shipped walkers {absent} are not walkers in generated/manifest.json"
    assert "pendulum" not in MANIFEST_WALKERS


@pytest.mark.parametrize("name", CASES)
def test_the_builder_declares_every_lock(name):
    """The joints a builder holds through each impact are the manifest's, none forgotten."""
    walker = WALKERS[name]
    for phase, event in _events(name, True):
        assert walker.held == _indices(name, phase["locks"]), f"{event['name']} holds"
    lock_events = {e["name"] for _, e in _events(name, False)}
    assert set(walker.lock_events) == lock_events, "lock events without a Pinocchio check"
    for _phase, event in _events(name, False):
        nxt = next(p for p in _MANIFEST[name]["cycle"] if p["name"] == event["next_phase"])
        assert set(walker.lock_events[event["name"]]) <= set(_indices(name, nxt["locks"]))


# -- rigid-body quantities ------------------------------------------------------------------


@pytest.mark.parametrize("name", CASES)
def test_chain_matches_the_coordinates(name, rng):
    """The joint layout is the declared one: one revolute joint per coordinate, masses right."""
    for gen, params, model, _data, _q, _dq in samples(name, rng, 3):
        assert model.nq == model.nv == gen.n_q
        total = WALKERS[name].total_mass(params)
        assert np.isclose(pin.computeTotalMass(model), total, rtol=1e-14)
        assert [model.joints[j].shortname() for j in range(1, model.njoints)] == [
            "JointModelRZ"
        ] * gen.n_q
        assert np.isclose(model.gravity.linear[:2] @ model.gravity.linear[:2], params["g"] ** 2)


@pytest.mark.parametrize("name", CASES)
def test_hip_swing_foot_and_skeleton_positions(name, rng):
    skeleton = WALKERS[name].skeleton
    if not skeleton:  # a generated skeleton needs its points named in the builder
        assert not hasattr(generated.get(name), "skeleton"), "name the skeleton's points"
    for gen, params, model, data, q, _dq in samples(name, rng):
        pin.framesForwardKinematics(model, data, q)
        scale = length_scale(model, data, q)
        Worst.check(
            name, "hip_position", gen.hip_position(q, **params), point(model, data, "hip"), scale
        )
        Worst.check(
            name, "swing_foot", gen.swing_foot(q, **params), point(model, data, "swing_foot"), scale
        )
        np.testing.assert_allclose(point(model, data, "stance_foot"), 0.0, atol=1e-15)
        if skeleton:
            expected = np.array([point(model, data, f) for f in skeleton])
            Worst.check(name, "skeleton", gen.skeleton(q, **params), expected, scale)


@pytest.mark.parametrize("name", CASES)
def test_mass_matrix(name, rng):
    for gen, params, model, data, q, _dq in samples(name, rng):
        m_pin = mass_matrix(model, data, q)
        m_gen = gen.mass_matrix(q, **params)
        scale = np.linalg.norm(m_pin, 2)
        Worst.check(name, "mass_matrix", m_gen, m_pin, scale)
        Worst.check(name, "mass_matrix symmetry", m_gen, m_gen.T, scale)


@pytest.mark.parametrize("name", CASES)
def test_gravity_coriolis_and_nonlinear_terms(name, rng):
    for gen, params, model, data, q, dq in samples(name, rng):
        g_pin = pin.computeGeneralizedGravity(model, data, q)
        nle_pin = pin.rnea(model, data, q, dq, np.zeros(model.nv))  # C(q, dq) dq + G(q)
        np.testing.assert_allclose(
            pin.nonLinearEffects(model, data, q, dq), nle_pin, rtol=1e-13, atol=1e-12
        )
        c_pin = pin.computeCoriolisMatrix(model, data, q, dq)
        m_norm = np.linalg.norm(pin.crba(model, data, q), 2)
        length = length_scale(model, data, q)
        # Scales: gravity torques of the whole robot leaning one length out; Coriolis terms of
        # the inertia at these speeds.
        g_scale = pin.computeTotalMass(model) * params["g"] * length
        c_scale = m_norm * np.linalg.norm(dq)
        g_gen, c_gen = gen.gravity(q, **params), gen.coriolis(q, dq, **params)
        Worst.check(name, "gravity G", g_gen, g_pin, g_scale)
        Worst.check(
            name, "C dq + G", c_gen @ dq + g_gen, nle_pin, g_scale + c_scale * np.linalg.norm(dq)
        )
        # Pinocchio's C (Mdot - 2C skew-symmetric) is the Christoffel one for these chains.
        Worst.check(name, "coriolis matrix C", c_gen, c_pin, c_scale)


@pytest.mark.parametrize("name", CASES)
def test_forward_dynamics(name, rng):
    for gen, params, model, data, q, dq in samples(name, rng):
        u = rng.normal(size=gen.n_u) * 5.0
        tau = gen.input_matrix(q, **params) @ u  # joint torques (B is not a rigid-body quantity)
        ddq_pin = pin.aba(model, data, q, dq, tau)
        ddq_gen = gen.dynamics(np.concatenate([q, dq]), u, **params)
        np.testing.assert_allclose(ddq_gen[: gen.n_q], dq, rtol=0, atol=0)
        # Accelerations are scaled by the force scale over the smallest inertia.
        m_pin = mass_matrix(model, data, q)
        scale = force_scale(model, data, q, dq, tau, params) / np.linalg.eigvalsh(m_pin)[0]
        Worst.check(name, "dynamics ddq (ABA)", ddq_gen[gen.n_q :], ddq_pin, scale)


@pytest.mark.parametrize("name, phase", LOCKED_PHASES)
def test_locked_phase_dynamics(name, phase, rng):
    """A phase's dynamics with its locked joints at their values and at rest: Pinocchio's ABA
    on the model reduced by those joints (``buildReducedModel``), the locked ones not moving."""
    entry = next(p for p in _MANIFEST[name]["cycle"] if p["name"] == phase)
    locked = _indices(name, entry["locks"])
    free = [i for i in range(len(_MANIFEST[name]["coordinates"])) if i not in locked]
    for gen, params, model, data, q, dq in samples(name, rng):
        q[list(locked)], dq[list(locked)] = entry["lock_values"], 0.0
        reduced = pin.buildReducedModel(model, [i + 1 for i in locked], q)  # joint i+1 is q_i
        r_data = reduced.createData()
        assert reduced.nv == len(free) and np.allclose(reduced.gravity, model.gravity)
        u = rng.normal(size=gen.n_u) * 5.0
        tau = gen.input_matrix(q, **params) @ u
        ddq_pin = pin.aba(reduced, r_data, q[free], dq[free], tau[free])
        dx_gen = getattr(gen, entry["dynamics"])(np.concatenate([q, dq]), u, **params)
        np.testing.assert_allclose(dx_gen[: gen.n_q], dq, rtol=0, atol=0)
        m_red = mass_matrix(reduced, r_data, q[free])
        scale = force_scale(model, data, q, dq, tau, params) / np.linalg.eigvalsh(m_red)[0]
        ddq = np.zeros(gen.n_q)
        ddq[free] = ddq_pin
        Worst.check(name, f"{phase} dynamics ddq (ABA)", dx_gen[gen.n_q :], ddq, scale)


@pytest.mark.parametrize("name", CASES)
def test_kinetic_and_potential_energy(name, rng):
    for gen, params, model, data, q, dq in samples(name, rng):
        ke_pin = pin.computeKineticEnergy(model, data, q, dq)
        pe_pin = pin.computePotentialEnergy(model, data, q)
        # Potential energies are defined up to a constant: compare against another state.
        q_ref = rng.uniform(-0.8, 0.8, gen.n_q)
        pe_ref_pin = pin.computePotentialEnergy(model, data, q_ref)
        ke_gen, pe_gen = gen.energy(np.concatenate([q, dq]), **params)
        _, pe_ref_gen = gen.energy(np.concatenate([q_ref, dq]), **params)
        Worst.check(name, "kinetic energy", ke_gen, ke_pin, ke_pin)
        pe_scale = pin.computeTotalMass(model) * params["g"] * length_scale(model, data, q)
        Worst.check(
            name, "potential energy difference", pe_gen - pe_ref_gen, pe_pin - pe_ref_pin, pe_scale
        )
        # Both put the zero of the potential at the stance foot (a body there has no energy).
        Worst.check(name, "potential energy (absolute)", pe_gen, pe_pin, pe_scale)


# -- impacts --------------------------------------------------------------------------------


def guard_samples(name, rng, n=N_SAMPLES):
    """Pre-impact states: the swing foot on the ground, ahead of the stance foot, the joints
    held through the impact at rest (they are locked in the phase before it)."""
    gen = generated.get(name)
    walker = WALKERS[name]
    for _ in range(n):
        params = random_params(gen, rng)
        fixed = walker.build(params, False)
        q = walker.guard_q(rng, params)
        data = fixed.createData()
        pin.framesForwardKinematics(fixed, data, q)
        foot = point(fixed, data, "swing_foot")
        length = float(np.linalg.norm(point(fixed, data, "hip")))
        assert abs(foot[1]) < 1e-13 * length and foot[0] > 0, "not a pre-impact configuration"
        dq = rng.uniform(-2.5, 2.5, gen.n_q)
        dq[list(walker.held)] = 0.0
        yield gen, params, walker, fixed, q, dq


def reset_check(name, what, actual, expected):
    """A reset matrix, relative to its own size, like every other quantity here."""
    Worst.check(name, what, actual, expected, max(1.0, float(np.abs(expected).max())))


@pytest.mark.parametrize("name", CASES)
def test_relabelling_is_the_same_configuration(name, rng):
    """``q+ = R q-`` puts every body where it was, seen from the new stance foot."""
    for gen, params, walker, fixed, q, _dq in guard_samples(name, rng, 10):
        data = fixed.createData()
        pin.framesForwardKinematics(fixed, data, q)
        before = {f: point(fixed, data, f) for f in walker.swap}
        origin = before["swing_foot"]
        pin.framesForwardKinematics(fixed, data, walker.relabel @ q)
        for old, new in walker.swap.items():
            Worst.check(
                name, "relabelled positions", point(fixed, data, new), before[old] - origin, 1.0
            )
        if "torso_com" in walker.swap:  # the torso keeps its orientation
            r_old = walker.build(params, False).createData()
            pin.framesForwardKinematics(fixed, r_old, q)
            fid = fixed.getFrameId("torso_com")
            Worst.check(
                name, "relabelled torso angle", data.oMf[fid].rotation, r_old.oMf[fid].rotation, 1.0
            )
        assert np.allclose(walker.relabel @ walker.relabel, np.eye(gen.n_q))  # an involution


@pytest.mark.parametrize("name", CASES)
def test_impact_map(name, rng):
    for gen, params, walker, fixed, q, dq in guard_samples(name, rng):
        n = gen.n_q
        model, data, qe, v_plus, impulse, jac = heel_strike(walker, params, q, dq)
        v_scale = float(np.linalg.norm(dq))
        length = length_scale(fixed, fixed.createData(), q)
        # The impacting foot stops dead (no slip, no rebound) ...
        Worst.check(name, "impact: swing foot velocity", jac @ v_plus, 0.0, v_scale * length)
        # ... so the chain rooted at it has a zero base velocity: re-express the joint part.
        q_plus, dq_plus = walker.relabel @ q, walker.relabel @ v_plus[2:]
        # Check the re-expression: every point moves as in the floating-base solution.
        pin.forwardKinematics(model, data, qe, v_plus)
        pin.updateFramePlacements(model, data)
        data_new = fixed.createData()
        pin.forwardKinematics(fixed, data_new, q_plus, dq_plus)
        pin.updateFramePlacements(fixed, data_new)
        for old, new in walker.swap.items():
            v_old = pin.getFrameVelocity(model, data, model.getFrameId(old), WORLD).linear[:2]
            v_new = pin.getFrameVelocity(fixed, data_new, fixed.getFrameId(new), WORLD).linear[:2]
            Worst.check(name, "impact: relabelled velocities", v_new, v_old, v_scale * length)
        x_gen = gen.impact(np.concatenate([q, dq]), **params)
        Worst.check(name, "impact q+", x_gen[:n], q_plus, 1.0)
        Worst.check(name, "impact dq+", x_gen[n:], dq_plus, v_scale)
        # The reset matrix: dq+ = R(q-) dq-, column by column (unit pre-impact velocities; a
        # held joint's column is what its lock's impulse leaves of a unit velocity).
        columns = [walker.relabel @ heel_strike(walker, params, q, e)[3][2:] for e in np.eye(n)]
        reset_check(name, "reset_matrix", gen.reset_matrix(q, **params), np.array(columns).T)


@pytest.mark.parametrize("name, event", LOCK_EVENTS)
def test_lock_impact_map(name, event, rng):
    """A joint locking (the knee strike): ``M (dq+ - dq-) = S^T lambda``, ``S dq+ = 0`` with
    ``S`` the rows of the locked joints, on the fixed-base chain (the stance foot stays put)."""
    locked = list(WALKERS[name].lock_events[event])
    impact = next(e for _, e in _events(name, False) if e["name"] == event)["functions"]["impact"]
    reset = "reset_matrix" + impact.removeprefix("impact")
    for gen, params, model, data, q, dq in samples(name, rng):
        n = gen.n_q
        m_pin = mass_matrix(model, data, q)
        select = np.eye(n)[locked]
        dq_plus, _ = plastic_impact(m_pin, select, dq)
        x_gen = getattr(gen, impact)(np.concatenate([q, dq]), **params)
        Worst.check(name, f"{event} q+", x_gen[:n], q, 1.0)
        Worst.check(name, f"{event} dq+", x_gen[n:], dq_plus, float(np.linalg.norm(dq)))
        # Plastic: the locked joints stop, and kinetic energy is lost, never gained.
        Worst.check(
            name, f"{event}: locked joints at rest", x_gen[n:][locked], 0.0, np.linalg.norm(dq)
        )
        assert x_gen[n:] @ m_pin @ x_gen[n:] <= dq @ m_pin @ dq * (1 + 1e-12)
        columns = [plastic_impact(m_pin, select, e)[0] for e in np.eye(n)]
        reset_check(
            name, f"reset_matrix_{event}", getattr(gen, reset)(q, **params), np.array(columns).T
        )
