"""The passive kneed walker of McGeer (1990), with the point feet and masses of Hsu Chen (2007).

Each leg is a thigh and a shank with point masses: the shank mass ``m_s`` at ``a1`` above the
foot (``b1`` below the knee), the thigh mass ``m_t`` at ``a2`` above the knee (``b2`` below
the hip), and the hip mass ``m_h``; leg length ``L = a1 + b1 + a2 + b2``.

Coordinates (anticlockwise, as the compass gait's ``q1, q2``)
    ``q1`` stance-leg angle from the ground normal (the stance knee is always locked);
    ``q2`` swing thigh relative to the stance leg; ``q3`` swing knee: swing shank relative to
    swing thigh, ``0`` straight and negative when flexed (the foot behind the thigh's line).

Cycle
    ``knee_free`` (after heel strike): the swing knee swings freely. Its event ``knee_strike``
    fires when ``-q3`` falls through zero (the knee straightens while extending); it is armed
    only once the knee has flexed by more than 1 mrad, so that the released, straight knee
    cannot strike at the start of the step. The plastic impact locks the knee (``dq3+ = 0``).

    ``straight``: both legs are straight (``q3 = 0`` locked) and the walker is a compass gait.
    Its event ``heel_strike`` fires when the swing foot falls through the ground line while
    ahead of the stance foot; the impact (knee held) is followed by the leg swap
    ``q+ = (q1 + q2, -q2, q3)``, and the new swing knee is released.

    A knee that would hyperextend at release (``ddq3 > 0`` at ``q3 = 0``) is not handled: it
    never arms the knee strike, and the step ends with ``no_heel_strike``.

Inputs: ankle torque on ``q1``, hip torque on ``q2`` and swing-knee torque on ``q3`` (each acts
on its own relative angle, so ``B = I``); the knee torque does nothing in ``straight``.

The default initial state is the gait of Hsu Chen (2007) at the slope 0.0504 rad, rotated
from her vertical-referenced angles to the ground normal.
"""

import math

import sympy as sp

from ..learning import Learning
from ..mechanism import (
    Event,
    Mechanism,
    Parameter,
    Phase,
    PointMass,
    Walking,
    non_negative,
    positive,
    slope_gravity,
)

q1, q2, q3 = sp.symbols("q1 q2 q3", real=True)
PARAMETERS = (
    non_negative("m_h", 0.5, "kg", "hip mass (Hsu Chen 2007)"),
    positive("m_t", 0.5, "kg", "thigh mass (Hsu Chen 2007)"),
    positive("m_s", 0.05, "kg", "shank mass (Hsu Chen 2007)"),
    positive("a1", 0.375, "m", "foot to shank mass (Hsu Chen 2007)"),
    positive("b1", 0.125, "m", "shank mass to knee (Hsu Chen 2007)"),
    positive("a2", 0.175, "m", "knee to thigh mass (Hsu Chen 2007)"),
    positive("b2", 0.325, "m", "thigh mass to hip (Hsu Chen 2007)"),
    positive("g", 9.81, "m/s^2", "gravitational acceleration"),
    Parameter(
        "slope",
        0.0,
        -math.pi / 4,
        math.pi / 4,
        unit="rad",
        description="ground angle; negative is downhill in the walking direction",
    ),
)
m_h, m_t, m_s, a1, b1, a2, b2, g, slope = (p.symbol for p in PARAMETERS)
shank, thigh = a1 + b1, a2 + b2
leg = shank + thigh


def _up(d, angle):
    return (-d * sp.sin(angle), d * sp.cos(angle))


def _at(base, offset):
    return (base[0] + offset[0], base[1] + offset[1])


stance_foot = (sp.Integer(0), sp.Integer(0))
stance_knee = _up(shank, q1)
hip = _up(leg, q1)
# The swing leg hangs from the hip: down its thigh (angle q1 + q2), then its shank (+ q3).
swing_knee = _at(hip, _up(-thigh, q1 + q2))
swing_foot = _at(swing_knee, _up(-shank, q1 + q2 + q3))

RELABEL = sp.Matrix([[1, 1, 0], [0, -1, 0], [0, 0, 1]])
KNEE_ARMING_ANGLE = sp.Rational(1, 1000)  # rad of flexion before a knee strike can fire

MODEL = Mechanism(
    name="kneed_walker",
    description="passive kneed walker, McGeer 1990 / Hsu Chen 2007 (ankle, hip, knee torques)",
    coordinates=(q1, q2, q3),
    coordinate_descriptions=(
        "stance-leg angle from the ground normal",
        "swing thigh relative to stance leg",
        "swing knee: swing shank relative to swing thigh (negative flexed)",
    ),
    parameters=PARAMETERS,
    bodies=(
        PointMass("stance_shank", m_s, _up(a1, q1)),
        PointMass("stance_thigh", m_t, _up(shank + a2, q1)),
        PointMass("hip", m_h, hip),
        PointMass("swing_thigh", m_t, _at(hip, _up(-b2, q1 + q2))),
        PointMass("swing_shank", m_s, _at(swing_knee, _up(-b1, q1 + q2 + q3))),
    ),
    gravity=slope_gravity(g, slope),
    input_matrix=sp.eye(3),
    input_names=("u_ankle", "u_hip", "u_knee"),
    equilibrium=(-slope, sp.Integer(0), sp.Integer(0)),
    walking=Walking(
        swing_foot=swing_foot,
        hip=hip,
        relabel=RELABEL,
        phases=(
            Phase(
                "knee_free",
                events=(
                    Event(
                        "knee_strike",
                        guard=-q3,
                        next_phase="straight",
                        arm=-q3 - KNEE_ARMING_ANGLE,
                        locks=(q3,),
                    ),
                ),
            ),
            Phase(
                "straight",
                locks=((q3, sp.Integer(0)),),
                events=(
                    Event(
                        "heel_strike",
                        guard=swing_foot[1],
                        next_phase="knee_free",
                        arm=swing_foot[0],
                        contact=swing_foot,
                        relabel=RELABEL,
                    ),
                ),
            ),
        ),
        skeleton=(stance_foot, stance_knee, hip, swing_knee, swing_foot),
        # Hsu Chen (2007): q = (0.1877, -0.2884, -0.2884) from the vertical, dq = (-1.1014,
        # -0.0399, -0.0399), in absolute angles; here from the ground normal (+0.0504) and
        # relative, q = (0.2381, -0.4761, 0), dq = (-1.1014, 1.0615, 0).
        initial_state=(0.2381, -0.4761, 0.0, -1.1014, 1.0615, 0.0),
        learning=Learning(known_gait=(("speed", 0.6),)),  # for the help's examples
    ),
)
