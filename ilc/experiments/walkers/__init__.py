"""Beyond the thesis: walkers with knees, through the same pipeline (its "kneed robot model").

The passive kneed walker (McGeer 1990; masses and lengths of Hsu Chen 2007) is a cycle of two
phases: the swing knee swings free until it straightens and locks (knee strike), then the legs
are straight until the heel strike (:mod:`.kneed`). The five-link RABBIT has no passive gait;
under a virtual-constraint PD controller it walks on flat ground, and Newton finds its
periodic gait with the controller in the loop (:mod:`.five_link`; the controller is in
:mod:`.virtual_constraints`). The captions are in :mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.registry import Experiment
from ilc.experiments.walkers.captions import CAPTIONS

EXPERIMENT = Experiment(
    name="walkers",
    title="Beyond the thesis: walkers with knees",
    prose=(
        "The thesis' future work names a kneed robot model. The passive kneed walker "
        "(McGeer 1990, with Hsu Chen's 2007 masses) is declared as a cycle of two phases, "
        "swing knee free until it locks at the knee strike, then straight legs until the heel "
        "strike, and goes through the same derivation, generated code and simulator as the "
        "compass gait. Newton finds its passive gait from the declared start; the two impacts "
        "together take exactly the energy that the descent gives, and the gait is stable. "
        "The five-link RABBIT has no passive gait; under a virtual-constraint PD controller "
        "(phase variable the stance tibia angle) it walks on flat ground, and Newton through "
        "the controlled step map finds a stable periodic gait with moderate torques, the "
        "stance foot pressed on the ground throughout the step."
    ),
    order=70,
    tag="walkers",
    captions=CAPTIONS,
    studies=(
        "kneed.kneed_gait_study",
        "five_link.five_link_gait_study",
    ),
)
