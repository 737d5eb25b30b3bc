"""The generated rigid-body quantities of every walker against Pinocchio.

Pinocchio is an independent rigid-body library: the models below are built in the tests from
the parameters alone, with Pinocchio's own revolute/prismatic joints and spatial inertias,
never from our SymPy expressions. Each walker is a planar serial chain rooted at the stance
foot, in the x-y plane of the ground frame (``x`` along the ground in the walking direction,
``y`` along its normal), every revolute joint about ``+z`` (anticlockwise positive).

Body frames are chosen so that Pinocchio's joint angles *are* our coordinates, no offsets,
no sign flips: a stance-side link's frame has its ``+y`` along the link's "up" direction
(foot -> knee -> hip), a swing-side link's frame too, but the link hangs along its ``-y``
(hip -> knee -> foot); at ``q = 0`` every frame is aligned with the ground frame (standing
straight). The kinematics test checks this mapping point by point.

Gravity is declared in the (tilted) ground frame of a slope (docs/conventions.md: the
potential carries ``q1 + slope``): ``g_ground = (-g sin(slope), -g cos(slope))``.

Compared, at random states and random parameters within their ranges, to 1e-10 relative to
a physical scale of each quantity: the mass matrix (CRBA), the Christoffel Coriolis matrix
and ``C dq + G`` (RNEA at zero acceleration), ``G``, the forward dynamics (ABA), the kinetic
energy, potential-energy differences, the hip and swing-foot positions, and the heel-strike
map: a plastic no-slip impact solved on a floating-base model (prismatic x, prismatic y,
then the chain) as a KKT system, then relabelled, against ``impact`` and ``reset_matrix``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import pytest

import generated

TOL = 1e-10
N_SAMPLES = 25
WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

# -- the walkers ---------------------------------------------------------------------------

_MANIFEST = generated.manifest()["models"]
MANIFEST_WALKERS = tuple(n for n, e in _MANIFEST.items() if e["walking"])
PENDING = ("five_link",)  # builder written ahead of its generated code


def _cases():
    names = list(MANIFEST_WALKERS) + [n for n in PENDING if n not in MANIFEST_WALKERS]
    return [
        pytest.param(n)
        if n in MANIFEST_WALKERS
        else pytest.param(
            n,
            marks=pytest.mark.skip(
                reason=f"{n} is not in generated/manifest.json yet (model being added)"
            ),
        )
        for n in names
    ]


CASES = _cases()


# -- planar chains in Pinocchio -------------------------------------------------------------


def _se3(x=0.0, y=0.0):
    return pin.SE3(np.eye(3), np.array([x, y, 0.0]))


@dataclass
class Chain:
    """A planar Pinocchio model under construction: revolute-z joints, masses, named points.

    With ``floating``, the chain hangs from two massless prismatic joints (x then y): the
    stance foot becomes free, and the generalised velocity is ``[vx, vy, dq]``.
    """

    floating: bool
    model: pin.Model = field(default_factory=pin.Model)
    base: int = 0

    def __post_init__(self):
        if self.floating:
            jx = self.model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
            self.base = self.model.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "base_y")

    def revolute(self, parent, name, x=0.0, y=0.0):
        return self.model.addJoint(parent, pin.JointModelRZ(), _se3(x, y), name)

    def body(self, joint, mass, y, inertia=0.0):
        """A rigid body on ``joint``: ``mass`` at ``(0, y)`` in the joint frame, rotational
        inertia ``inertia`` about its COM for rotations about z (a point mass if zero)."""
        rot = np.diag([inertia, inertia, inertia])
        self.model.appendBodyToJoint(
            joint, pin.Inertia(mass, np.array([0.0, y, 0.0]), rot), pin.SE3.Identity()
        )

    def point(self, joint, name, y):
        self.model.addFrame(pin.Frame(name, joint, _se3(0.0, y), pin.FrameType.OP_FRAME))

    def finish(self, p):
        s = p["slope"]
        self.model.gravity = pin.Motion(
            np.array([-p["g"] * np.sin(s), -p["g"] * np.cos(s), 0.0]), np.zeros(3)
        )
        return self.model


@dataclass(frozen=True)
class Walker:
    """How a walker is built in Pinocchio, and its heel-strike bookkeeping."""

    build: object  # (params, floating) -> pin.Model
    relabel: np.ndarray  # q+ = relabel @ q- (derived from the geometry below, and tested)
    swap: dict  # named point -> the point it becomes when the legs swap
    guard_q: object  # (rng, params) -> a configuration with the swing foot on the ground


def _compass_gait(p, floating, torso=False):
    """Stance leg (joint q1 at the foot, mass m at a, hip mass m_h at l = a + b), swing leg
    (joint q2 at the hip, mass m at b below it, foot at l below it), optional torso (joint q3
    at the hip on the stance leg, mass m_t and inertia I_t at r above the hip)."""
    c, l = Chain(floating), p["a"] + p["b"]
    stance = c.revolute(c.base, "ankle")
    c.body(stance, p["m"], p["a"])
    c.body(stance, p["m_h"], l)
    swing = c.revolute(stance, "hip_joint", y=l)
    c.body(swing, p["m"], -p["b"])
    c.point(stance, "stance_foot", 0.0)
    c.point(stance, "stance_leg_mass", p["a"])
    c.point(stance, "hip", l)
    c.point(swing, "swing_leg_mass", -p["b"])
    c.point(swing, "swing_foot", -l)
    if torso:
        t = c.revolute(stance, "waist", y=l)
        c.body(t, p["m_t"], p["r"], p["I_t"])
        c.point(t, "torso_com", p["r"])
        c.point(t, "torso_tip", 2 * p["r"] + 0.1)
    return c.finish(p)


def _compass_guard(rng, p, n):
    """Equal legs: the swing foot is on the ground ahead iff ``q2 = -2 q1`` with ``q1 < 0``."""
    q1 = rng.uniform(-0.45, -0.08)
    return np.concatenate([[q1, -2 * q1], rng.uniform(-0.4, 0.4, n - 2)])


def _five_link(p, floating):
    """RABBIT: stance tibia (joint q1 at the foot), stance femur (q2 at the knee), torso (q3
    at the hip on the stance femur), swing femur (q4 at the hip on the stance femur), swing
    tibia (q5 at the swing knee). COMs: ``c_T`` up the torso from the hip, ``c_f`` down the
    femur from the hip, ``c_t`` down the tibia from the knee."""
    c = Chain(floating)
    st = c.revolute(c.base, "ankle")
    c.body(st, p["m_t"], p["l_t"] - p["c_t"], p["I_t"])
    sf = c.revolute(st, "stance_knee_joint", y=p["l_t"])
    c.body(sf, p["m_f"], p["l_f"] - p["c_f"], p["I_f"])
    torso = c.revolute(sf, "stance_hip_joint", y=p["l_f"])
    c.body(torso, p["m_T"], p["c_T"], p["I_T"])
    wf = c.revolute(sf, "swing_hip_joint", y=p["l_f"])
    c.body(wf, p["m_f"], -p["c_f"], p["I_f"])
    wt = c.revolute(wf, "swing_knee_joint", y=-p["l_f"])
    c.body(wt, p["m_t"], -p["c_t"], p["I_t"])
    c.point(st, "stance_foot", 0.0)
    c.point(st, "stance_tibia_com", p["l_t"] - p["c_t"])
    c.point(st, "stance_knee", p["l_t"])
    c.point(sf, "stance_femur_com", p["l_f"] - p["c_f"])
    c.point(sf, "hip", p["l_f"])
    c.point(torso, "torso_com", p["c_T"])
    c.point(torso, "head", p["l_T"])
    c.point(wf, "swing_femur_com", -p["c_f"])
    c.point(wf, "swing_knee", -p["l_f"])
    c.point(wt, "swing_tibia_com", -p["c_t"])
    c.point(wt, "swing_foot", -p["l_t"])
    return c.finish(p)


def _five_link_guard(rng, p):
    """Random stance leg, torso and swing femur; the swing-tibia angle puts the foot down."""
    lt, lf = p["l_t"], p["l_f"]
    while True:
        q1, q2, q3 = rng.uniform(-0.45, -0.08), rng.uniform(-0.3, 0.3), rng.uniform(-0.4, 0.4)
        th_femur = rng.uniform(0.05, 0.6)  # swing femur, absolute: hanging forward
        hip_y = lt * np.cos(q1) + lf * np.cos(q1 + q2)
        cos_tibia = (hip_y - lf * np.cos(th_femur)) / lt  # swing foot height zero
        if abs(cos_tibia) > 0.999:
            continue
        th_tibia = rng.choice([-1.0, 1.0]) * np.arccos(cos_tibia)
        q = np.array([q1, q2, q3, th_femur - q1 - q2, th_tibia - th_femur])
        foot_x = -lt * np.sin(q1) - lf * np.sin(q1 + q2) + lf * np.sin(th_femur)
        foot_x += lt * np.sin(th_tibia)
        if foot_x > 0.05:
            return q


_LEG_SWAP = {"stance_foot": "swing_foot", "swing_foot": "stance_foot", "hip": "hip"}
WALKERS = {
    "compass_gait": Walker(
        build=_compass_gait,
        # New stance leg = old swing leg (absolute angle q1 + q2); the inter-leg angle flips.
        relabel=np.array([[1, 1], [0, -1]], dtype=float),
        swap={
            **_LEG_SWAP,
            "stance_leg_mass": "swing_leg_mass",
            "swing_leg_mass": "stance_leg_mass",
        },
        guard_q=lambda rng, p: _compass_guard(rng, p, 2),
    ),
    "compass_gait_torso": Walker(
        build=lambda p, floating: _compass_gait(p, floating, torso=True),
        # ... and the torso keeps its absolute angle q1 + q3 = (q1 + q2) + (q3 - q2).
        relabel=np.array([[1, 1, 0], [0, -1, 0], [0, -1, 1]], dtype=float),
        swap={
            **_LEG_SWAP,
            "stance_leg_mass": "swing_leg_mass",
            "swing_leg_mass": "stance_leg_mass",
            "torso_com": "torso_com",
            "torso_tip": "torso_tip",
        },
        guard_q=lambda rng, p: _compass_guard(rng, p, 3),
    ),
    "five_link": Walker(
        build=_five_link,
        # Absolute angles: tibia q1, femur q1+q2, torso q1+q2+q3, swing femur q1+q2+q4, swing
        # tibia q1+q2+q4+q5. New stance tibia = old swing tibia, new knee = -old swing knee,
        # torso - new stance femur = q3 - q4, thighs -q4, new swing knee = -old stance knee.
        relabel=np.array(
            [
                [1, 1, 0, 1, 1],
                [0, 0, 0, 0, -1],
                [0, 0, 1, -1, 0],
                [0, 0, 0, -1, 0],
                [0, -1, 0, 0, 0],
            ],
            dtype=float,
        ),
        swap={
            **_LEG_SWAP,
            "stance_knee": "swing_knee",
            "swing_knee": "stance_knee",
            "stance_tibia_com": "swing_tibia_com",
            "swing_tibia_com": "stance_tibia_com",
            "stance_femur_com": "swing_femur_com",
            "swing_femur_com": "stance_femur_com",
            "torso_com": "torso_com",
            "head": "head",
        },
        guard_q=_five_link_guard,
    ),
}

TOTAL_MASS = {
    "compass_gait": lambda p: 2 * p["m"] + p["m_h"],
    "compass_gait_torso": lambda p: 2 * p["m"] + p["m_h"] + p["m_t"],
    "five_link": lambda p: p["m_T"] + 2 * p["m_f"] + 2 * p["m_t"],
}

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


def point(model, data, name):
    """Ground-frame position (x, y) of a named point, after forward kinematics."""
    return data.oMf[model.getFrameId(name)].translation[:2].copy()


def length_scale(model, data, q):
    pin.framesForwardKinematics(model, data, q)
    return float(np.linalg.norm(point(model, data, "hip")))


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


# -- tests ----------------------------------------------------------------------------------


def test_every_walker_in_the_manifest_has_a_pinocchio_model():
    assert MANIFEST_WALKERS, "no walkers in the manifest"
    missing = [n for n in MANIFEST_WALKERS if n not in WALKERS]
    assert not missing, f"no Pinocchio builder for walkers {missing}: add one here"
    assert "pendulum" not in MANIFEST_WALKERS


@pytest.mark.parametrize("name", CASES)
def test_chain_matches_the_coordinates(name, rng):
    """The joint layout is the declared one: one revolute joint per coordinate, masses right."""
    for gen, params, model, data, q, dq in samples(name, rng, 3):
        assert model.nq == model.nv == gen.n_q
        assert np.isclose(pin.computeTotalMass(model), TOTAL_MASS[name](params), rtol=1e-14)
        assert [model.joints[j].shortname() for j in range(1, model.njoints)] == [
            "JointModelRZ"
        ] * gen.n_q
        assert np.isclose(model.gravity.linear[:2] @ model.gravity.linear[:2], params["g"] ** 2)


@pytest.mark.parametrize("name", CASES)
def test_hip_and_swing_foot_positions(name, rng):
    for gen, params, model, data, q, dq in samples(name, rng):
        pin.framesForwardKinematics(model, data, q)
        scale = length_scale(model, data, q)
        Worst.check(
            name, "hip_position", gen.hip_position(q, **params), point(model, data, "hip"), scale
        )
        Worst.check(
            name, "swing_foot", gen.swing_foot(q, **params), point(model, data, "swing_foot"), scale
        )
        np.testing.assert_allclose(point(model, data, "stance_foot"), 0.0, atol=1e-15)


@pytest.mark.parametrize("name", CASES)
def test_mass_matrix(name, rng):
    for gen, params, model, data, q, dq in samples(name, rng):
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T  # CRBA fills the upper triangle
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
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        # Accelerations are scaled by the force scale over the smallest inertia.
        force = (
            np.linalg.norm(pin.rnea(model, data, q, dq, np.zeros(model.nv)))
            + np.linalg.norm(tau)
            + pin.computeTotalMass(model) * params["g"] * length_scale(model, data, q)
        )
        scale = force / np.linalg.eigvalsh(m_pin)[0]
        Worst.check(name, "dynamics ddq (ABA)", ddq_gen[gen.n_q :], ddq_pin, scale)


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


def guard_samples(name, rng, n=N_SAMPLES):
    """Pre-impact states: the swing foot on the ground, ahead of the stance foot."""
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
        yield gen, params, walker, fixed, q, rng.uniform(-2.5, 2.5, gen.n_q)


def pinocchio_impact(walker, params, q, dq):
    """Plastic, no-slip impact of the swing foot on the floating-base chain.

    ``[[Me, -J^T], [J, 0]] [v+; lambda] = [Me v-; 0]`` with ``v- = [0, 0, dq-]`` (the stance
    foot at rest before the impact) and ``J`` the swing foot's translational Jacobian, world
    aligned. Returns ``v+`` (base velocity first: the old stance foot's velocity after the
    impact) and the impulse ``lambda`` on the swing foot.
    """
    model = walker.build(params, True)
    data = model.createData()
    qe = np.concatenate([[0.0, 0.0], q])
    me = pin.crba(model, data, qe)
    me = np.triu(me) + np.triu(me, 1).T
    pin.computeJointJacobians(model, data, qe)
    pin.framesForwardKinematics(model, data, qe)
    jac = pin.getFrameJacobian(model, data, model.getFrameId("swing_foot"), WORLD)[:2]
    n_e = model.nv
    kkt = np.block([[me, -jac.T], [jac, np.zeros((2, 2))]])
    v_minus = np.concatenate([[0.0, 0.0], dq])
    sol = np.linalg.solve(kkt, np.concatenate([me @ v_minus, np.zeros(2)]))
    return model, data, qe, sol[:n_e], sol[n_e:], jac


@pytest.mark.parametrize("name", CASES)
def test_relabelling_is_the_same_configuration(name, rng):
    """``q+ = R q-`` puts every body where it was, seen from the new stance foot."""
    for gen, params, walker, fixed, q, dq in guard_samples(name, rng, 10):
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
        model, data, qe, v_plus, impulse, jac = pinocchio_impact(walker, params, q, dq)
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
        # The reset matrix: dq+ = R(q-) dq-, column by column (unit pre-impact velocities).
        columns = [
            walker.relabel @ pinocchio_impact(walker, params, q, e)[3][2:] for e in np.eye(n)
        ]
        expected = np.array(columns).T
        # Relative to the matrix's own size, like every other quantity here.
        Worst.check(
            name,
            "reset_matrix",
            gen.reset_matrix(q, **params),
            expected,
            max(1.0, float(np.abs(expected).max())),
        )
