"""The kneed walker from ``kneed_walker.urdf``: a model file of the URDF route.

The URDF's joints are the shipped coordinates (``ankle = q1``, ``hip = q2``, ``knee = q3``),
so the relabelling at heel strike is the shipped one, ``q+ = (q1 + q2, -q2, q3)``. This model
has the one-phase cycle of a compass gait (no knee lock): the shipped declaration's phases are
not part of a URDF.
"""

from pathlib import Path

from symbolic import from_urdf

MODEL = from_urdf(
    Path(__file__).with_name("kneed_walker.urdf"),
    plane="xz",
    stance_contact=("stance_leg", (0, 0, 0)),
    swing_contact=("swing_shank", (0, 0, -0.5)),
    relabel=[[1, 1, 0], [0, -1, 0], [0, 0, 1]],
    params={
        "m_h": "pelvis.mass",
        "m_t": ("stance_thigh.mass", "swing_thigh.mass"),
        "m_s": ("stance_leg.mass", "swing_shank.mass"),
    },
    name="kneed_walker_urdf",
    description="kneed walker from URDF (ankle, hip, knee torques)",
)
