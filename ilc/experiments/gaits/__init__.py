"""Beyond the thesis: optimised reference gaits (its "optimality and energy analysis").

The studies are in :mod:`.optimised` (the least-torque gait beside chapter 6's PD reference;
the cost of transport against speed); the captions are in :mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.gaits.captions import CAPTIONS
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="gaits",
    title="Beyond the thesis: optimised reference gaits",
    prose=(
        "Walking ILC needs a reference gait, and the thesis lists optimality and energy as "
        "future work. Direct collocation through the impacts (Hermite-Simpson on every "
        "phase, the generated reset maps, IPOPT) finds the least-torque compass gait at the "
        "chapter-6 reference's period and step length, with less torque than that PD "
        "reference, and the cost of transport against speed by continuation."
    ),
    order=80,
    tag="gaits",
    captions=CAPTIONS,
    studies=(
        "optimised.reference_comparison_study",
        "optimised.cost_of_transport_study",
    ),
)
