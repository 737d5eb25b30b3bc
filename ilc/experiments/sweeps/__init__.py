"""Beyond the thesis: sweeps, the questions one run cannot answer.

Two studies, each one ``ilc sweep`` on local processes, its results file kept beside the
figures:

- :mod:`.gain_map`: a walking gain map of the compass gait: chapter 6's run (eq. 6.4,
  designed gains, slope continuation) at every point of a grid of gain scalings, against the
  linearised learning loop's prediction;
- :mod:`.uncertainty`: the section 3.7 question as a Monte Carlo study: hip mass, leg mass and
  the split of the leg into ``a`` and ``b`` within +-20 % of the model; does the robot keep a
  stable passive gait, and does learning with the nominal reference and gains still converge
  on it?

The captions are in :mod:`.captions`.
"""

from __future__ import annotations

from pathlib import Path

from ilc.experiments.records import Record
from ilc.experiments.registry import Experiment, run_studies
from ilc.experiments.sweeps.captions import CAPTIONS

WORKERS = 2  # local processes per sweep

EXPERIMENT = Experiment(
    name="sweeps",
    title="Beyond the thesis: sweeps, gain maps and robustness",
    prose=(
        "Questions one run cannot answer, each answered by one sweep of many independent "
        "runs on local processes (the same command runs on a Dask cluster), its rows "
        "streamed to a Parquet file kept beside the figures. A walking gain map runs "
        "chapter 6's learning at every point of a grid of gain scalings and marks where "
        "the linearised learning loop's prediction and the nonlinear outcome disagree. The "
        "section 3.7 question, how model errors affect walking, becomes a Monte Carlo "
        "study of the hip and leg masses and the leg's split within 20 percent: does the "
        "robot keep a stable passive gait, and does learning designed on the nominal "
        "model still converge on it?"
    ),
    order=100,
    tag="sweeps",
    captions=CAPTIONS,
)


def run(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run both sweeps of this section in order.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures (must exist).
    quick : bool
        Smaller grids and fewer robots, for tests.

    Returns
    -------
    list of Record
        The records of all studies, concatenated in order.
    """
    from ilc.experiments.sweeps import gain_map, uncertainty

    return run_studies((gain_map.walk_gain_map, uncertainty.uncertainty_study), fig_dir, quick)


def fresh_store(path: Path) -> Path:
    """The results file ``path``, removed first if an earlier report run left it (ours to
    replace), its folder made."""
    path.parent.mkdir(parents=True, exist_ok=True)
    for leftover in (path, path.with_name(path.name + ".journal.jsonl")):
        if leftover.exists():
            leftover.unlink()
    return path
