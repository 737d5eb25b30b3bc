"""The walking gain map: chapter 6's run at every point of a grid of gain scalings.

One ``ilc walk-gains`` sweep on local processes (eq. 6.4, designed gains, slope continuation),
its results file kept beside the figures, against the linearised learning loop's prediction.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ilc.experiments.records import Record, record
from ilc.experiments.sweeps import WORKERS, fresh_store
from ilc.plots.sweep import plot_sweep
from ilc.sweep import grid
from ilc.sweep.run import run_sweep
from ilc.sweep.store import read_sweep
from ilc.sweep.walking import walk_gains_point, walk_settings

WALK_STEPS = 600
WALK_GRID = {"quick": (3, 3), "full": (5, 5)}


def walk_gain_map(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The compass gait's walking gain map, and where the linear prediction is wrong."""
    n_p, n_d = WALK_GRID["quick" if quick else "full"]
    axes = {
        "kp_scale": list(np.linspace(0.25, 1.75, n_p)),
        "kd_scale": list(np.linspace(0.25, 1.75, n_d)),
    }
    settings = walk_settings("compass_gait", WALK_STEPS)
    out = fresh_store(Path(fig_dir) / "sweeps" / "walk_gains.parquet")
    result = run_sweep(
        "walk-gains", settings, grid.grid_points(axes), walk_gains_point, out, workers=WORKERS
    )
    stored, table = read_sweep(out)
    rows = table.to_pylist()
    plot_sweep(stored, rows, Path(fig_dir) / "fig_sweeps_1_walk_gains.png")
    converged = [r for r in rows if r["converged"]]
    predicted = [r for r in rows if r["learning_spectral_radius"] < 1.0]
    disagree = [r for r in rows if disagrees(r)]
    return [
        record(
            f"walking gain map: points of {len(rows)} that converge in {WALK_STEPS} steps",
            "beyond",
            None,
            len(converged),
            check=result.failed == 0 and 0 < len(converged) <= len(rows),
            what="every point ran; the designed gains' neighbourhood converges",
            note="converged: the RMS state error below 1e-8 and 1e4 below the first step, as "
            "walk-learn judges it; figure fig_sweeps_1 shows where",
        ),
        record(
            "walking gain map: points where the linear prediction disagrees with the outcome",
            "beyond",
            None,
            len(disagree),
            check=len(predicted) > 0,
            what="the linearised loop predicts convergence somewhere on the grid",
            note="predicted to converge (spectral radius < 1) but fell or diverged, or "
            "predicted to diverge but converged",
        ),
    ]


def disagrees(row) -> bool:
    """Whether the linearised loop's prediction and a walking map point's outcome differ."""
    if row["learning_spectral_radius"] < 1.0:
        return row["status"] in ("fell", "diverged")
    return bool(row["converged"])
