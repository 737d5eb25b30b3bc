"""The compass-gait biped of thesis chapter 3 (point masses, Table 3-1).

Coordinates (thesis eq. 3.1): ``q1`` stance-leg angle from the ground normal, ``q2`` angle of
the swing leg relative to the stance leg, both anticlockwise. Leg masses ``m`` sit at ``a``
from the foot (``b`` from the hip), the hip mass ``m_h`` at ``l = a + b``. Inputs: ankle
torque ``u1`` on ``q1`` and hip torque ``u2`` on ``q2`` (thesis eq. 3.3, so ``B = I``).
"""

import math

import sympy as sp

from ..learning import Learning
from ..mechanism import (
    Mechanism,
    Parameter,
    PointMass,
    Walking,
    non_negative,
    positive,
    slope_gravity,
)

q1, q2 = sp.symbols("q1 q2", real=True)
PARAMETERS = (
    positive("m", 5.0, "kg", "leg mass (Table 3-1)"),
    non_negative("m_h", 10.0, "kg", "hip mass (Table 3-1)"),
    positive("a", 0.5, "m", "foot to leg mass (Table 3-1)"),
    positive("b", 0.5, "m", "leg mass to hip (Table 3-1)"),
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
m, m_h, a, b, g, slope = (p.symbol for p in PARAMETERS)
leg = a + b

hip = (-leg * sp.sin(q1), leg * sp.cos(q1))
down_swing = (sp.sin(q1 + q2), -sp.cos(q1 + q2))

MODEL = Mechanism(
    name="compass_gait",
    description="compass-gait biped, thesis chapter 3 (ankle and hip torques)",
    coordinates=(q1, q2),
    coordinate_descriptions=(
        "stance-leg angle from the ground normal",
        "swing leg relative to stance leg",
    ),
    parameters=PARAMETERS,
    bodies=(
        PointMass("stance_leg", m, (-a * sp.sin(q1), a * sp.cos(q1))),
        PointMass("hip", m_h, hip),
        PointMass("swing_leg", m, (hip[0] + b * down_swing[0], hip[1] + b * down_swing[1])),
    ),
    gravity=slope_gravity(g, slope),
    input_matrix=sp.eye(2),
    input_names=("u_ankle", "u_hip"),
    equilibrium=(-slope, sp.Integer(0)),
    walking=Walking(
        swing_foot=(hip[0] + leg * down_swing[0], hip[1] + leg * down_swing[1]),
        hip=hip,
        # New stance leg = old swing leg (absolute angle q1 + q2); the inter-leg angle flips.
        relabel=sp.Matrix([[1, 1], [0, -1]]),
        initial_state=(0.2, -0.4, -0.8, 2.1),  # thesis section 3.3.1
        # Chapter 6's run: the PD-tracked reference, eq. 6.4 without feedback, started by a
        # continuation from the -3 degree slope whose passive gait the reference is close to.
        learning=Learning(
            reference="pd",
            law="pdm",
            feedback="none",
            continuation_slope_deg=-3.0,
            input_labels=("ankle", "hip"),
            pd_reference=True,
            thesis_gains=True,
            impulse_learning=True,
            known_gait=(("period", 0.7), ("step_length", 0.5)),
        ),
    ),
)
