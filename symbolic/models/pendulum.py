"""The damped pendulum of thesis section 4.7 (eq. 4.62, Table 4-1).

``theta`` is measured anticlockwise from hanging straight down; the input is a joint torque,
so the *physical* input matrix of the linearisation is ``[0, 1/(m L^2)]^T`` as eq. 4.62
writes it. The thesis' printed discrete matrices use ``[0, 1]^T`` instead (docs/conventions.md,
fact 6); the ILC plant chooses between the two, the model stays physical.
"""

import sympy as sp

from ..learning import InputConvention, Plant
from ..mechanism import Mechanism, PointMass, non_negative, positive

theta = sp.Symbol("theta", real=True)
PARAMETERS = (
    positive("m", 0.5, "kg", "bob mass (Table 4-1)"),
    positive("L", 1.0, "m", "rod length (Table 4-1)"),
    positive("g", 9.81, "m/s^2", "gravitational acceleration (Table 4-1)"),
    non_negative("b", 0.25, "N m s/rad", "viscous joint damping (Table 4-1)"),
)
m, L, g, b = (p.symbol for p in PARAMETERS)

MODEL = Mechanism(
    name="pendulum",
    description="damped pendulum, thesis section 4.7 (joint torque)",
    coordinates=(theta,),
    coordinate_descriptions=("angle from hanging down",),
    parameters=PARAMETERS,
    bodies=(PointMass("bob", m, (L * sp.sin(theta), -L * sp.cos(theta))),),
    gravity=(sp.Integer(0), -g),
    input_matrix=sp.Matrix([[1]]),
    input_names=("u",),
    equilibrium=(sp.Integer(0),),
    damping=sp.Matrix([[b]]),
    # Chapters 4-5's plant: sampled at 0.05 s (section 4.7); 40 samples per trial, 20 in
    # chapter 5's cyclic runs (section 5.5).
    plant=Plant(
        name="pendulum",
        summary="the linearised pendulum of section 4.7",
        sample_time=0.05,
        conventions=(
            InputConvention("thesis", "[0, 1]", ((0.0,), (1.0,))),
            InputConvention("physical", "[0, 1/(m L^2)]"),
        ),
        samples=40,
        cyclic_samples=20,
        reference="pd-tracking",
        gain_example="0,0.5",
    ),
)
