"""Thesis chapter 5: cyclic (no-reset) D- and PD-ILC on the damped pendulum (section 5.5).

The studies, each ``(fig_dir, quick)`` -> records: :mod:`.cyclic` (the three cyclic cases:
D-ILC and its eigenvalue 1, PD-ILC with two proportional gains) and :mod:`.stability` (the
stability map of (Kp, Kd)); the figures are drawn in :mod:`.figures`, the captions are in
:mod:`.captions`.
"""

from __future__ import annotations

from pathlib import Path

from ilc.experiments.chapter5.captions import CAPTIONS
from ilc.experiments.records import Record
from ilc.experiments.registry import Experiment, run_studies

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
)


def run(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run every chapter 5 study in order.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures (must exist).
    quick : bool
        Fewer swings and a coarser stability map, for tests.

    Returns
    -------
    list of Record
        The records of all studies, concatenated in order.
    """
    from ilc.experiments.chapter5 import cyclic, stability

    studies = (
        cyclic.cyclic_d_study,
        cyclic.cyclic_pd_study,
        cyclic.cyclic_pd_small_kp_study,
        stability.stability_map_study,
    )
    return run_studies(studies, fig_dir, quick)
