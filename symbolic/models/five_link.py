"""RABBIT, the five-link planar biped of Chevallereau et al. (2003): torso, two femurs, two
tibias, point feet; one swing phase and a heel strike that swaps the legs.

Absolute angles
    Every link has an "up" direction: foot -> knee for a tibia, knee -> hip for a femur,
    hip -> head for the torso. Its absolute angle is that of the up direction from the ground
    normal, anticlockwise positive, so a point at distance ``d`` up a link from its base is
    ``base + d (-sin th, cos th)`` (as the compass gait's hip ``(-l sin q1, l cos q1)``).

Coordinates (``q = 0``: standing straight, legs together, torso upright)
    ``q1`` stance tibia (absolute); ``q2`` stance femur - stance tibia (stance knee);
    ``q3`` torso - stance femur (stance hip); ``q4`` swing femur - stance femur (between the
    thighs); ``q5`` swing tibia - swing femur (swing knee). The absolute angles are

    * stance tibia ``q1``, stance femur ``q1 + q2``, torso ``q1 + q2 + q3``,
    * swing femur ``q1 + q2 + q4``, swing tibia ``q1 + q2 + q4 + q5``.

    The swing leg hangs down from the hip: hip -> swing knee and swing knee -> swing foot are
    *minus* the up directions of the swing femur and tibia.

Links (Chevallereau et al. 2003, Table 1): mass, length, inertia about the COM and COM
position: ``c_T`` and ``c_f`` from the hip (up the torso, down the femur), ``c_t`` from the
knee (down the tibia).

Inputs: the four motor torques, the ankle being unactuated. A torque ``tau`` at the joint
between bodies A and B acts with ``+tau`` on B and ``-tau`` on A, so its virtual work is
``tau * d(th_B - th_A)``. The relative angles of the motors are

* stance knee ``th_stance_femur - th_stance_tibia = q2``,
* stance hip ``th_torso - th_stance_femur = q3``,
* swing hip ``th_swing_femur - th_torso = q4 - q3``,
* swing knee ``th_swing_tibia - th_swing_femur = q5``,

so with ``u = (u_knee_stance, u_hip_stance, u_hip_swing, u_knee_swing)`` the virtual work is
``u . (J_rel dq)`` and the generalised forces are ``B u`` with ``B = J_rel^T``::

        q1 [ 0  0  0  0 ]
        q2 [ 1  0  0  0 ]
    B = q3 [ 0  1 -1  0 ]
        q4 [ 0  0  1  0 ]
        q5 [ 0  0  0  1 ]

The first row is zero: internal torques exert no net moment on the robot about its foot.

Heel strike: the old swing leg becomes the stance leg. From the old absolute angles, the new
coordinates are ``q1+ = q1 + q2 + q4 + q5`` (old swing tibia), ``q2+ = -q5``,
``q3+ = q3 - q4``, ``q4+ = -q4`` and ``q5+ = -q2``: a constant integer matrix, an involution
(swapping twice is the identity).
"""

import math

import sympy as sp

from ..learning import Learning
from ..mechanism import (
    Link,
    Mechanism,
    Parameter,
    Walking,
    non_negative,
    positive,
    slope_gravity,
)

q1, q2, q3, q4, q5 = sp.symbols("q1 q2 q3 q4 q5", real=True)
PARAMETERS = (
    positive("m_T", 12.0, "kg", "torso mass (Chevallereau et al. 2003)"),
    positive("l_T", 0.625, "m", "torso length, hip to head (Chevallereau et al. 2003)"),
    non_negative(
        "I_T", 1.33, "kg m^2", "torso inertia about its centre of mass (Chevallereau et al. 2003)"
    ),
    positive("c_T", 0.24, "m", "hip to torso centre of mass (Chevallereau et al. 2003)"),
    positive("m_f", 6.8, "kg", "femur mass (Chevallereau et al. 2003)"),
    positive("l_f", 0.4, "m", "femur length, hip to knee (Chevallereau et al. 2003)"),
    non_negative(
        "I_f", 0.47, "kg m^2", "femur inertia about its centre of mass (Chevallereau et al. 2003)"
    ),
    positive("c_f", 0.11, "m", "hip to femur centre of mass (Chevallereau et al. 2003)"),
    positive("m_t", 3.2, "kg", "tibia mass (Chevallereau et al. 2003)"),
    positive("l_t", 0.4, "m", "tibia length, knee to foot (Chevallereau et al. 2003)"),
    non_negative(
        "I_t", 0.20, "kg m^2", "tibia inertia about its centre of mass (Chevallereau et al. 2003)"
    ),
    positive("c_t", 0.24, "m", "knee to tibia centre of mass (Chevallereau et al. 2003)"),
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
m_T, l_T, I_T, c_T, m_f, l_f, I_f, c_f, m_t, l_t, I_t, c_t, g, slope = (
    p.symbol for p in PARAMETERS
)

# Absolute angles of the links' up directions.
th_stance_tibia = q1
th_stance_femur = q1 + q2
th_torso = q1 + q2 + q3
th_swing_femur = q1 + q2 + q4
th_swing_tibia = q1 + q2 + q4 + q5


def _up(angle):
    """Unit vector of a link's up direction at absolute ``angle``."""
    return (-sp.sin(angle), sp.cos(angle))


def _along(base, d, angle):
    """The point at (signed) distance ``d`` up a link at ``angle`` from ``base``."""
    e = _up(angle)
    return (base[0] + d * e[0], base[1] + d * e[1])


stance_foot = (sp.Integer(0), sp.Integer(0))
stance_knee = _along(stance_foot, l_t, th_stance_tibia)
hip = _along(stance_knee, l_f, th_stance_femur)
head = _along(hip, l_T, th_torso)
swing_knee = _along(hip, -l_f, th_swing_femur)
swing_foot = _along(swing_knee, -l_t, th_swing_tibia)

# Relabelling at heel strike (rows: new q1..q5 in the old q1..q5), derived in the docstring.
RELABEL = sp.Matrix(
    [
        [1, 1, 0, 1, 1],
        [0, 0, 0, 0, -1],
        [0, 0, 1, -1, 0],
        [0, 0, 0, -1, 0],
        [0, -1, 0, 0, 0],
    ]
)

MODEL = Mechanism(
    name="five_link",
    description="RABBIT five-link biped, Chevallereau et al. 2003 (hip and knee torques)",
    coordinates=(q1, q2, q3, q4, q5),
    coordinate_descriptions=(
        "stance-tibia angle from the ground normal",
        "stance knee: stance femur relative to stance tibia",
        "stance hip: torso relative to stance femur",
        "swing femur relative to stance femur",
        "swing knee: swing tibia relative to swing femur",
    ),
    parameters=PARAMETERS,
    bodies=(
        Link("stance_tibia", m_t, I_t, _along(stance_knee, -c_t, th_stance_tibia), th_stance_tibia),
        Link("stance_femur", m_f, I_f, _along(hip, -c_f, th_stance_femur), th_stance_femur),
        Link("torso", m_T, I_T, _along(hip, c_T, th_torso), th_torso),
        Link("swing_femur", m_f, I_f, _along(hip, -c_f, th_swing_femur), th_swing_femur),
        Link("swing_tibia", m_t, I_t, _along(swing_knee, -c_t, th_swing_tibia), th_swing_tibia),
    ),
    gravity=slope_gravity(g, slope),
    # Columns: stance knee (q2), stance hip (q3), swing hip (q4 - q3), swing knee (q5).
    input_matrix=sp.Matrix(
        [
            [0, 0, 0, 0],
            [1, 0, 0, 0],
            [0, 1, -1, 0],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ]
    ),
    input_names=("u_knee_stance", "u_hip_stance", "u_hip_swing", "u_knee_swing"),
    equilibrium=(-slope, sp.Integer(0), sp.Integer(0), sp.Integer(0), sp.Integer(0)),
    walking=Walking(
        swing_foot=swing_foot,
        hip=hip,
        relabel=RELABEL,
        skeleton=(stance_foot, stance_knee, hip, head, hip, swing_knee, swing_foot),
        # RABBIT's optimised flat gait (0.6 s, 0.45 m), for the help's examples.
        learning=Learning(known_gait=(("period", 0.6), ("step_length", 0.45))),
    ),
)
