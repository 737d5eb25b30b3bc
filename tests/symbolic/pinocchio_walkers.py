"""Every walker rebuilt in Pinocchio from its parameters alone (used by ``test_pinocchio.py``).

Each walker is a planar serial chain rooted at the stance foot, in the x-y plane of the ground
frame (``x`` along the ground in the walking direction, ``y`` along its normal), every revolute
joint about ``+z`` (anticlockwise positive), built with Pinocchio's own joints and spatial
inertias, never from our SymPy expressions.

Body frames are chosen so that Pinocchio's joint angles *are* our coordinates, no offsets,
no sign flips: a stance-side link's frame has its ``+y`` along the link's "up" direction
(foot -> knee -> hip), a swing-side link's frame too, but the link hangs along its ``-y``
(hip -> knee -> foot); at ``q = 0`` every frame is aligned with the ground frame (standing
straight). The kinematics tests check this mapping point by point.

Gravity is declared in the (tilted) ground frame of a slope (docs/conventions.md: the
potential carries ``q1 + slope``): ``g_ground = (-g sin(slope), -g cos(slope))``.

To cover a new walker, add a :class:`Walker` to :data:`WALKERS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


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

    frames: dict = field(default_factory=lambda: {0: 0})  # joint -> its joint frame

    def __post_init__(self):
        if self.floating:
            jx = self._joint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
            self.base = self._joint(jx, pin.JointModelPY(), pin.SE3.Identity(), "base_y")

    def _joint(self, parent, joint, placement, name):
        """A joint and its frame (with which frames hang from it, as ``buildReducedModel``
        needs to re-attach them when it locks the joint)."""
        jid = self.model.addJoint(parent, joint, placement, name)
        self.frames[jid] = self.model.addJointFrame(jid, self.frames[parent])
        return jid

    def revolute(self, parent, name, x=0.0, y=0.0):
        return self._joint(parent, pin.JointModelRZ(), _se3(x, y), name)

    def body(self, joint, mass, y, inertia=0.0):
        """A rigid body on ``joint``: ``mass`` at ``(0, y)`` in the joint frame, rotational
        inertia ``inertia`` about its COM for rotations about z (a point mass if zero)."""
        rot = np.diag([inertia, inertia, inertia])
        self.model.appendBodyToJoint(
            joint, pin.Inertia(mass, np.array([0.0, y, 0.0]), rot), pin.SE3.Identity()
        )

    def point(self, joint, name, y):
        frame = pin.Frame(name, joint, self.frames[joint], _se3(0.0, y), pin.FrameType.OP_FRAME)
        self.model.addFrame(frame)

    def finish(self, p):
        s = p["slope"]
        self.model.gravity = pin.Motion(
            np.array([-p["g"] * np.sin(s), -p["g"] * np.cos(s), 0.0]), np.zeros(3)
        )
        return self.model


@dataclass(frozen=True)
class Walker:
    """How a walker is built in Pinocchio, and its impact bookkeeping."""

    build: object  # (params, floating) -> pin.Model
    total_mass: object  # params -> kg
    relabel: np.ndarray  # q+ = relabel @ q- (derived from the geometry below, and tested)
    swap: dict  # named point -> the point it becomes when the legs swap
    guard_q: object  # (rng, params) -> a configuration with the swing foot on the ground
    skeleton: tuple = ()  # named points, in the order of the generated ``skeleton`` rows
    held: tuple = ()  # coordinates (indices) held rigid through the heel strike
    lock_events: dict = field(default_factory=dict)  # contact-free event -> indices it locks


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


def _kneed_walker(p, floating):
    """McGeer's kneed walker, point masses only. The stance leg (joint q1 at the foot; its
    knee is locked, so one rigid body) carries the shank mass m_s at a1, the thigh mass m_t at
    a1 + b1 + a2 and the hip mass m_h at L = a1 + b1 + a2 + b2; the swing thigh (joint q2 at
    the hip) m_t at b2 below the hip, its knee at a2 + b2 below it; the swing shank (joint q3
    at the knee) m_s at b1 below the knee, the foot at a1 + b1 below it."""
    c = Chain(floating)
    shank, thigh = p["a1"] + p["b1"], p["a2"] + p["b2"]
    stance = c.revolute(c.base, "ankle")
    c.body(stance, p["m_s"], p["a1"])
    c.body(stance, p["m_t"], shank + p["a2"])
    c.body(stance, p["m_h"], shank + thigh)
    swing_thigh = c.revolute(stance, "hip_joint", y=shank + thigh)
    c.body(swing_thigh, p["m_t"], -p["b2"])
    swing_shank = c.revolute(swing_thigh, "knee_joint", y=-thigh)
    c.body(swing_shank, p["m_s"], -p["b1"])
    c.point(stance, "stance_foot", 0.0)
    c.point(stance, "stance_shank_mass", p["a1"])
    c.point(stance, "stance_knee", shank)
    c.point(stance, "stance_thigh_mass", shank + p["a2"])
    c.point(stance, "hip", shank + thigh)
    c.point(swing_thigh, "swing_thigh_mass", -p["b2"])
    c.point(swing_thigh, "swing_knee", -thigh)
    c.point(swing_shank, "swing_shank_mass", -p["b1"])
    c.point(swing_shank, "swing_foot", -shank)
    return c.finish(p)


def _kneed_guard(rng, p):
    """Heel strike happens in the straight phase (``q3 = 0``): then a compass gait."""
    q1 = rng.uniform(-0.45, -0.08)
    return np.array([q1, -2 * q1, 0.0])


def _swapping(*pairs):
    """The legs swap: each pair's points trade places; the hip stays the hip."""
    out = {"stance_foot": "swing_foot", "swing_foot": "stance_foot", "hip": "hip"}
    for a, b in pairs:
        out.update({a: b, b: a})
    return out


WALKERS = {
    "compass_gait": Walker(
        build=_compass_gait,
        total_mass=lambda p: 2 * p["m"] + p["m_h"],
        # New stance leg = old swing leg (absolute angle q1 + q2); the inter-leg angle flips.
        relabel=np.array([[1, 1], [0, -1]], dtype=float),
        swap=_swapping(("stance_leg_mass", "swing_leg_mass")),
        guard_q=lambda rng, p: _compass_guard(rng, p, 2),
    ),
    "compass_gait_torso": Walker(
        build=lambda p, floating: _compass_gait(p, floating, torso=True),
        total_mass=lambda p: 2 * p["m"] + p["m_h"] + p["m_t"],
        # ... and the torso keeps its absolute angle q1 + q3 = (q1 + q2) + (q3 - q2).
        relabel=np.array([[1, 1, 0], [0, -1, 0], [0, -1, 1]], dtype=float),
        swap={
            **_swapping(("stance_leg_mass", "swing_leg_mass")),
            "torso_com": "torso_com",
            "torso_tip": "torso_tip",
        },
        guard_q=lambda rng, p: _compass_guard(rng, p, 3),
    ),
    "five_link": Walker(
        build=_five_link,
        total_mass=lambda p: p["m_T"] + 2 * p["m_f"] + 2 * p["m_t"],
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
            **_swapping(
                ("stance_knee", "swing_knee"),
                ("stance_tibia_com", "swing_tibia_com"),
                ("stance_femur_com", "swing_femur_com"),
            ),
            "torso_com": "torso_com",
            "head": "head",
        },
        guard_q=_five_link_guard,
        skeleton=("stance_foot", "stance_knee", "hip", "head", "hip", "swing_knee", "swing_foot"),
    ),
    "kneed_walker": Walker(
        build=_kneed_walker,
        total_mass=lambda p: p["m_h"] + 2 * p["m_t"] + 2 * p["m_s"],
        # With both knees straight, a compass gait: the new stance leg is the old swing leg
        # (absolute angle q1 + q2), the inter-leg angle flips, the (straight) knee stays.
        relabel=np.array([[1, 1, 0], [0, -1, 0], [0, 0, 1]], dtype=float),
        swap=_swapping(
            ("stance_knee", "swing_knee"),
            ("stance_shank_mass", "swing_shank_mass"),
            ("stance_thigh_mass", "swing_thigh_mass"),
        ),
        guard_q=_kneed_guard,
        skeleton=("stance_foot", "stance_knee", "hip", "swing_knee", "swing_foot"),
        held=(2,),  # the swing knee stays locked through the heel strike
        lock_events={"knee_strike": (2,)},  # the swing knee locks on straightening
    ),
}


# -- Pinocchio helpers ----------------------------------------------------------------------


def point(model, data, name):
    """Ground-frame position (x, y) of a named point, after forward kinematics."""
    return data.oMf[model.getFrameId(name)].translation[:2].copy()


def length_scale(model, data, q):
    pin.framesForwardKinematics(model, data, q)
    return float(np.linalg.norm(point(model, data, "hip")))


def mass_matrix(model, data, q):
    """The full joint-space inertia (CRBA fills the upper triangle only)."""
    m = pin.crba(model, data, q)
    return np.triu(m) + np.triu(m, 1).T


def plastic_impact(inertia, constraints, v_minus):
    """``[[M, -A^T], [A, 0]] [v+; lambda] = [M v-; 0]``: the velocity after a plastic impact
    that brings ``A v`` to zero, and the impulse ``lambda`` that does it."""
    n, k = inertia.shape[0], constraints.shape[0]
    kkt = np.block([[inertia, -constraints.T], [constraints, np.zeros((k, k))]])
    sol = np.linalg.solve(kkt, np.concatenate([inertia @ v_minus, np.zeros(k)]))
    return sol[:n], sol[n:]


def heel_strike(walker, params, q, dq):
    """Plastic, no-slip impact of the swing foot on the floating-base chain, ``walker.held``
    joints held rigid through it.

    ``v- = [0, 0, dq-]`` (the stance foot at rest before the impact); the constraints are the
    swing foot's translational Jacobian (world aligned) and one row selecting each held joint.
    Returns ``model, data, qe, v+`` (base velocity first: the old stance foot's velocity after
    the impact), the impulse (foot first) and the foot Jacobian.
    """
    model = walker.build(params, True)
    data = model.createData()
    qe = np.concatenate([[0.0, 0.0], q])
    me = mass_matrix(model, data, qe)
    pin.computeJointJacobians(model, data, qe)
    pin.framesForwardKinematics(model, data, qe)
    jac = pin.getFrameJacobian(model, data, model.getFrameId("swing_foot"), WORLD)[:2]
    held = np.eye(model.nv)[[2 + i for i in walker.held]]
    v_plus, impulse = plastic_impact(me, np.vstack([jac, held]), np.concatenate([[0.0, 0.0], dq]))
    return model, data, qe, v_plus, impulse, jac
