"""Thesis chapter 6: cyclic ILC teaches the compass gait to walk (figs 6.1-6.17).

:func:`run` runs the studies in order, each a function that returns its records and writes
its figures:

1. :func:`.impulse.impulse_study`: section 6.1, D-ILC with impulses (flat, slope, slope with
   0.1 Kd);
2. :func:`.gains.reference_study`: the PD reference gait of sections 6.2-6.3;
3. :func:`.gains.thesis_gains_study`: the section 6.3 gains on the linearised learning loop;
4. :func:`.gains.designed_gains_study`: the designed gains on it;
5. :func:`.learning.thesis_gains_run_study`: learning with the section 6.3 gains (fig. 6.17);
6. :func:`.learning.headline_study`: learning with the designed gains from zero torque (figs
   6.6-6.16);
7. :func:`.learning.prediction_study`: the observed convergence rate against the operator's;
8. :func:`.learning.basin_study`: the largest initial torque error that still converges;
9. :func:`.learning.model_free_study`: learning on a robot whose masses are 15 % off the model;
10. :func:`.learning.flat_start_study`: starting on flat ground, without and with fading
    feedback.

The studies after the first share a :class:`.gains.Setup` (reference gait, both gain sets, run
lengths), made once by :func:`.gains.prepare`. The figures are drawn in :mod:`.figures` (also those
of ``ilc walk-learn`` for chapter 6's walker); the captions are in :mod:`.captions`.
"""

from __future__ import annotations

from pathlib import Path

from ilc.experiments.chapter6.captions import CAPTIONS
from ilc.experiments.records import Record
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="chapter6",
    title="Chapter 6: cyclic ILC teaches the compass gait to walk",
    prose=(
        "Each step is one trial and the impact carries the state error into the next. "
        "Impulsive D-ILC finds a periodic gait; the modified PD-ILC of eq. 6.4, with gains "
        "designed on the linearised learning loop, learns the whole torque profile of a "
        "flat-ground reference gait from zero torque, ending on feedforward alone in a stable "
        "gait. The section 6.3 gains sit at the stability boundary of our reference and fail, "
        "which we report as measured."
    ),
    order=60,
    tag="6",
    captions=CAPTIONS,
)


def run(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run every chapter 6 study in order.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures (must exist).
    quick : bool
        Shorter runs, for tests.

    Returns
    -------
    list of Record
        The records of all studies, concatenated in order.
    """
    from ilc.experiments.chapter6 import gains, impulse, learning

    fig_dir = Path(fig_dir)
    out = impulse.impulse_study(fig_dir)
    setup = gains.prepare(quick)
    out += gains.reference_study(setup)
    out += gains.thesis_gains_study(setup)
    out += gains.designed_gains_study(setup)
    out += learning.thesis_gains_run_study(setup, fig_dir)
    out += learning.headline_study(setup, fig_dir)
    out += learning.prediction_study(setup, fig_dir)
    out += learning.basin_study(setup, quick)
    out += learning.model_free_study(setup, fig_dir)
    out += learning.flat_start_study(setup)
    return out
