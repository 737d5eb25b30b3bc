"""Thesis chapter 5: cyclic (no-reset) D- and PD-ILC on the damped pendulum (section 5.5).

The studies, each ``(fig_dir, quick)`` -> records: :mod:`.cyclic` (the three cyclic cases:
D-ILC and its eigenvalue 1, PD-ILC with two proportional gains) and :mod:`.stability` (the
stability map of (Kp, Kd)); the figures are drawn in :mod:`.figures`, the captions are in
:mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.chapter5.captions import CAPTIONS
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="chapter5",
    title="Chapter 5: cyclic ILC without reset",
    prose=(
        "When each swing starts from where the last one ended, the operator gains a block for "
        "the initial state. Cyclic D-ILC then has an eigenvalue exactly 1 with the eigenvector "
        "of Theorem 5.1, so a constant offset remains; adding a proportional term (PD-ILC) "
        "moves every eigenvalue inside the unit circle and the errors vanish. The stability "
        "map shows the sector of stable (Kp, Kd)."
    ),
    order=50,
    tag="5",
    captions=CAPTIONS,
    studies=(
        "cyclic.cyclic_d_study",
        "cyclic.cyclic_pd_study",
        "cyclic.cyclic_pd_small_kp_study",
        "stability.stability_map_study",
    ),
)
