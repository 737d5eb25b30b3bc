"""A user model file: the thesis' compass gait with longer legs (``b = 0.6 m``, ``l = 1.1 m``).

A model file is Python code that declares ``MODEL = Mechanism(...)`` with the API of the
shipped models (compare ``symbolic/models/compass_gait.py``). Use it from anywhere::

    ilc model build examples/long_leg_compass.py
    ilc walk --model examples/long_leg_compass.py --steps 3
    ILC_MODEL_PATH=examples ilc walk --model long_leg_compass

Coordinates: ``q1`` stance-leg angle from the ground normal, ``q2`` swing leg relative to the
stance leg. Inputs: ankle torque on ``q1`` and hip torque on ``q2``.
"""

import math

import sympy as sp

from symbolic.learning import Learning
from symbolic.mechanism import (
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
    positive("b", 0.6, "m", "leg mass to hip (longer than Table 3-1)"),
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
    name="long_leg_compass",
    description="compass-gait biped with longer legs (a user model file)",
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
        # Its passive gait at -3 degrees (`ilc fixed-point --model examples/long_leg_compass.py`).
        initial_state=(0.2726150081, -0.5452300161, -1.0415204424, 0.594731907),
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
