"""Thesis chapter 5, section 5.6: stability region of cyclic PD-ILC over (Kp, Kd), fig. 5.21."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ilc import plots
from ilc.experiments.chapter5.cyclic import M
from ilc.experiments.records import Record, record
from ilc.learn import analysis
from ilc.learn.laws import PD
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import pendulum


def stability_map_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Stability region of cyclic PD-ILC over (Kp, Kd) = (a, b) x [1, 1], section 5.6 (fig. 5.21).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        A 21 x 21 grid instead of 41 x 41.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    plant = pendulum("thesis")
    n = 21 if quick else 41
    kp_s, kd_s = np.linspace(0, 2.0, n), np.linspace(0.02, 2.0, n)
    radius = analysis.stability_map(
        lambda a, b: input_error_operator(plant, PD([a, a], [b, b]), M, cyclic=True), kp_s, kd_s
    )
    plots.heat_map(
        kp_s,
        kd_s,
        radius,
        fig_dir / "fig_5_21_stability_map.png",
        "Fig. 5.21: spectral radius of cyclic PD-ILC (white: 1)",
        "Kp scale a (Kp = a x [1, 1])",
        "Kd scale b (Kd = b x [1, 1])",
    )
    stable = float(np.mean(radius < 1.0))
    return [
        record(
            "stability map: fraction of the (Kp, Kd) grid with spectral radius < 1",
            "5.6",
            None,
            round(stable, 3),
            check=0.0 < stable < 1.0,
            what="some but not all of the grid has spectral radius < 1",
            note="a bounded stable sector, as in fig. 5.21",
        )
    ]
