"""Thesis chapter 3: passive walking on flat ground and down the -3 degree slope, the linearised
model against the nonlinear one, and the effect of +-20 % hip and leg mass (figs 3.3-3.10).

The studies, each ``(fig_dir, quick)`` -> records, by topic: :mod:`.passive` (ten flat-ground
steps; the slope's limit cycle, its fixed point and Floquet multipliers), :mod:`.linearised`
(the linearised model against the nonlinear one) and :mod:`.masses` (+-20 % hip and leg mass);
the captions are in :mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.chapter3.captions import CAPTIONS
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="chapter3",
    title="Chapter 3: the compass-gait biped, passive walking",
    prose=(
        "Passive walking from the thesis initial state: on flat ground the impacts take energy "
        "away and every step is shorter than the last; down a 3 degree slope gravity pays for "
        "the impacts and the gait settles on a stable limit cycle, found here by Newton with "
        "its Floquet multipliers. The linearised model follows the nonlinear one closely over "
        "a swing, and with +-20 % hip or leg mass the passive gait changes but still walks."
    ),
    order=30,
    tag="3",
    captions=CAPTIONS,
    studies=(
        "passive.flat_ground_study",
        "passive.slope_limit_cycle_study",
        "linearised.linearisation_study",
        "masses.hip_mass_study",
        "masses.leg_mass_study",
    ),
)
