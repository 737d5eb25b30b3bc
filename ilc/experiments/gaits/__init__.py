"""Beyond the thesis: optimised reference gaits (its "optimality and energy analysis").

The studies are in :mod:`.optimised` (the least-torque gait beside chapter 6's PD reference;
the cost of transport against speed); the captions are in :mod:`.captions`.
"""

from __future__ import annotations

from pathlib import Path

from ilc.experiments.gaits.captions import CAPTIONS
from ilc.experiments.records import Record
from ilc.experiments.registry import Experiment, run_studies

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
)


def run(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run every study of this section in order.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures (must exist).
    quick : bool
        Fewer speeds, for tests.

    Returns
    -------
    list of Record
        The records of all studies, concatenated in order.
    """
    from ilc.experiments.gaits import optimised

    studies = (optimised.reference_comparison_study, optimised.cost_of_transport_study)
    return run_studies(studies, fig_dir, quick)
