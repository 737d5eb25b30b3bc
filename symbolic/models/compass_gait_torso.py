"""A compass gait with a torso: three links, to show the modeller is not compass-gait code.

Coordinates: ``q1`` stance-leg angle and ``q2`` swing leg relative to stance leg, as in the
compass gait, plus ``q3``, the torso relative to the stance leg (the torso's absolute angle
from the ground normal is ``q1 + q3``; zero is upright). Legs are point masses; the torso is
a rigid link with its own rotational inertia. Inputs: ankle torque on ``q1``, hip torque
between the legs on ``q2``, and a torso torque between torso and stance leg on ``q3``.
Parameter defaults are illustrative (not from the thesis).
"""

import math

import sympy as sp

from ..mechanism import (
    Link,
    Mechanism,
    Parameter,
    PointMass,
    Walking,
    non_negative,
    positive,
    slope_gravity,
)

q1, q2, q3 = sp.symbols("q1 q2 q3", real=True)
PARAMETERS = (
    positive("m", 5.0, "kg", "leg mass"),
    non_negative("m_h", 10.0, "kg", "hip mass"),
    positive("m_t", 10.0, "kg", "torso mass"),
    positive("a", 0.5, "m", "foot to leg mass"),
    positive("b", 0.5, "m", "leg mass to hip"),
    positive("r", 0.4, "m", "hip to torso centre of mass"),
    non_negative("I_t", 0.5, "kg m^2", "torso inertia about its centre of mass"),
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
m, m_h, m_t, a, b, r, I_t, g, slope = (p.symbol for p in PARAMETERS)
leg = a + b

hip = (-leg * sp.sin(q1), leg * sp.cos(q1))
down_swing = (sp.sin(q1 + q2), -sp.cos(q1 + q2))
torso_angle = q1 + q3

MODEL = Mechanism(
    name="compass_gait_torso",
    description="compass gait with a torso link (three links, three torques)",
    coordinates=(q1, q2, q3),
    coordinate_descriptions=(
        "stance-leg angle from the ground normal",
        "swing leg relative to stance leg",
        "torso relative to stance leg",
    ),
    parameters=PARAMETERS,
    bodies=(
        PointMass("stance_leg", m, (-a * sp.sin(q1), a * sp.cos(q1))),
        PointMass("hip", m_h, hip),
        PointMass("swing_leg", m, (hip[0] + b * down_swing[0], hip[1] + b * down_swing[1])),
        Link(
            "torso",
            m_t,
            I_t,
            (hip[0] - r * sp.sin(torso_angle), hip[1] + r * sp.cos(torso_angle)),
            torso_angle,
        ),
    ),
    gravity=slope_gravity(g, slope),
    input_matrix=sp.eye(3),
    input_names=("u_ankle", "u_hip", "u_torso"),
    equilibrium=(-slope, sp.Integer(0), sp.Integer(0)),
    walking=Walking(
        swing_foot=(hip[0] + leg * down_swing[0], hip[1] + leg * down_swing[1]),
        hip=hip,
        # Legs swap as in the compass gait; the torso keeps its absolute angle q1 + q3.
        relabel=sp.Matrix([[1, 1, 0], [0, -1, 0], [0, -1, 1]]),
    ),
)
