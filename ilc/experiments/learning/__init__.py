"""Beyond the thesis: learning to walk for any walker, with any law, on rough ground.

The section's studies live in two modules: :mod:`.walkers` (RABBIT and the kneed walker learn
optimised gaits; every walker with 15 % mass errors) and :mod:`.ground` (norm-optimal ILC
beside eq. 6.4; the compass gait on rough ground). :mod:`.figures` draws a walker's learning
(also for ``ilc walk-learn``); the captions are in :mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.learning.captions import CAPTIONS
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="learning",
    title="Beyond the thesis: learning to walk, any walker, any law, rough ground",
    prose=(
        "Chapter 6's learning loop, generalised: each step of any declared walker is one "
        "trial, its sensitivities come from the compiled step through every phase and "
        "impact, and any lifted law runs on it. RABBIT and the kneed walker learn optimised "
        "gaits that are unstable open loop: RABBIT keeps a periodic LQR feedback whose "
        "effort learning removes; the kneed walker learns from zero feedforward and its "
        "feedback fades to nothing. Norm-optimal ILC converges on the compass gait at the "
        "rate its learning operator predicts, and learning on the way lets the compass gait "
        "walk far rougher ground than its passive or replayed gait."
    ),
    order=90,
    tag="learning",
    captions=CAPTIONS,
    studies=(
        "walkers.walkers_learning_study",
        "walkers.mass_mismatch_study",
        "ground.norm_optimal_study",
        "ground.rough_ground_study",
    ),
)
