"""Beyond the thesis: sweeps, the questions one run cannot answer.

Two studies, each one ``ilc sweep`` on local processes, its results file kept beside the
figures:

- a walking gain map of the compass gait: chapter 6's run (eq. 6.4, designed gains, slope
  continuation) at every point of a grid of gain scalings, against the linearised learning
  loop's prediction;
- the section 3.7 question as a Monte Carlo study: hip mass, leg mass and the split of the
  leg into ``a`` and ``b`` within +-20 % of the model; does the robot keep a stable passive
  gait, and does learning with the nominal reference and gains still converge on it?
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import numpy as np

from ilc.experiments.records import record
from ilc.plots.sweep import plot_sweep
from ilc.sweep import grid
from ilc.sweep.run import run_sweep
from ilc.sweep.store import read_sweep
from ilc.sweep.uncertainty import ROUGHNESS, uncertainty_point, uncertainty_settings
from ilc.sweep.walking import walk_gains_point, walk_settings

WORKERS = 2
WALK_STEPS = 600
WALK_GRID = {"quick": (3, 3), "full": (5, 5)}
UNCERTAIN = ("m_h=-20%:+20%", "m=-20%:+20%", "a=-20%:+20%")
MC_POINTS = {"quick": 12, "full": 60}
MC_SEED = 1
MC_STEPS = 1000
MC_RTOL = 1e-10  # error-controlled trials: the study's 60 000 steps in seconds


def _fresh(path: Path) -> Path:
    """The results file, removed first if an earlier report run left it (ours to replace)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    for leftover in (path, path.with_name(path.name + ".journal.jsonl")):
        if leftover.exists():
            leftover.unlink()
    return path


def walk_gain_map(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """The compass gait's walking gain map, and where the linear prediction is wrong."""
    n_p, n_d = WALK_GRID["quick" if quick else "full"]
    axes = {
        "kp_scale": list(np.linspace(0.25, 1.75, n_p)),
        "kd_scale": list(np.linspace(0.25, 1.75, n_d)),
    }
    settings = walk_settings("compass_gait", WALK_STEPS)
    out = _fresh(Path(fig_dir) / "sweeps" / "walk_gains.parquet")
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


def uncertainty_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Section 3.7 as a Monte Carlo study of the passive gait and of learning."""
    import generated

    robot = generated.get("compass_gait")
    nominal = robot.params()
    variations = [grid.parse_variation(text, nominal) for text in UNCERTAIN]
    points = grid.monte_carlo_points(variations, MC_POINTS["quick" if quick else "full"], MC_SEED)
    points = [dict(p, **{ROUGHNESS: 0.0}) for p in points]
    settings = uncertainty_settings("compass_gait", MC_STEPS, seed=MC_SEED, rtol=MC_RTOL)
    settings["params"] = {}
    out = _fresh(Path(fig_dir) / "sweeps" / "uncertainty.parquet")
    result = run_sweep("uncertainty", settings, points, uncertainty_point, out, workers=WORKERS)
    stored, table = read_sweep(out)
    rows = table.to_pylist()
    plot_sweep(stored, rows, Path(fig_dir) / "fig_sweeps_2_uncertainty.png", x="m_h", y="m")
    gait = sum(bool(r["gait_exists"]) for r in rows)
    stable = sum(bool(r["gait_stable"]) for r in rows)
    walked = [r for r in rows if r["learning_succeeded"]]
    floor = float(np.median([r["final_rms_state_error"] for r in walked])) if walked else None
    return [
        record(
            f"masses and leg split +-20 %: robots of {len(rows)} with a stable passive gait",
            "3.7",
            None,
            stable,
            check=result.failed == 0 and 0 < stable <= gait <= len(rows),
            what="a passive gait survives parameter errors",
            note="Newton on each perturbed robot's step map from the nominal gait, -3 degrees",
        ),
        record(
            f"masses and leg split +-20 %: robots of {len(rows)} that walk all {MC_STEPS} "
            "steps while learning with the nominal reference and gains",
            "3.7",
            None,
            len(walked),
            check=result.failed == 0,
            what="every robot of the study ran",
            note="the falls are the robots with light hips and heavy legs (fig_sweeps_2)",
        ),
        record(
            "masses and leg split +-20 %: median final RMS state error of those that walk",
            "3.7",
            None,
            None if floor is None else float(f"{floor:.3g}"),
            check=floor is None or floor > 1e-8,
            what="the error stays above the nominal robot's 1e-8: no exact learning",
            note="a reference periodic for the model is not periodic for a robot of another "
            "mass ratio or leg split: its impact maps the reference's pre-impact state "
            "elsewhere, so learning cannot remove that error (uniformly scaled masses, which "
            "keep the ratios, do converge)",
        ),
    ]


STUDIES = (walk_gain_map, uncertainty_study)


def run(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Run both studies; returns the records."""
    records: List[Dict] = []
    for study in STUDIES:
        records += study(Path(fig_dir), quick)
    return records
