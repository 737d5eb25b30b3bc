"""Section 3.7 as a Monte Carlo study: hip mass, leg mass and the leg's split within +-20 %.

One ``ilc uncertainty`` sweep on local processes, its results file kept beside the figures: does
each robot keep a stable passive gait, and does learning with the nominal reference and gains
still converge on it?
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
from ilc.sweep.uncertainty import ROUGHNESS, uncertainty_point, uncertainty_settings

UNCERTAIN = ("m_h=-20%:+20%", "m=-20%:+20%", "a=-20%:+20%")
MC_POINTS = {"quick": 12, "full": 60}
MC_SEED = 1
MC_STEPS = 1000
MC_RTOL = 1e-10  # error-controlled trials: the study's 60 000 steps in seconds


def uncertainty_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Section 3.7 as a Monte Carlo study of the passive gait and of learning."""
    import generated

    robot = generated.get("compass_gait")
    nominal = robot.params()
    variations = [grid.parse_variation(text, nominal) for text in UNCERTAIN]
    points = grid.monte_carlo_points(variations, MC_POINTS["quick" if quick else "full"], MC_SEED)
    points = [dict(p, **{ROUGHNESS: 0.0}) for p in points]
    settings = uncertainty_settings("compass_gait", MC_STEPS, seed=MC_SEED, rtol=MC_RTOL)
    settings["params"] = {}
    out = fresh_store(Path(fig_dir) / "sweeps" / "uncertainty.parquet")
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
