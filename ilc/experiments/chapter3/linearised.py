"""Thesis chapter 3, section 3.6: the linearised model against the nonlinear one over the first
flat-ground step (fig. 3.8).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.experiments.chapter3.passive import passive_flat
from ilc.experiments.records import Record, record
from ilc.sim.linearised import simulate_linear


def linearisation_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The linearised model beside the nonlinear one over one swing, section 3.6 (fig. 3.8).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Unused: the study is short either way.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    cg = compass_gait
    first = passive_flat(10).steps[0]
    dt = float(np.diff(first.t[:2])[0])
    lin = simulate_linear(cg, first.x_start, dt, len(first.t) - 2, params={"slope": 0.0})
    plots.compare_trajectories(
        first.t[:-1],
        {"nonlinear": first.x[:-1], "linearised": lin},
        cg.state_names,
        fig_dir / "fig_3_8_linear_vs_nonlinear.png",
        "Fig. 3.8: nonlinear and linearised compass gait over one swing",
    )
    dev = float(np.max(np.abs(lin[:, :2] - first.x[:-1, :2])))
    return [
        record(
            "linearised vs nonlinear: max angle gap over the first swing (rad)",
            "3.6",
            None,
            round(dev, 4),
            check=dev < 0.1 * float(np.max(np.ptp(first.x[:-1, :2], axis=0))),
            what="max angle gap < 10 % of the largest angle range over the swing "
            "(our reading of 'close')",
            note="the thesis: 'the performance of the linearised model is close to the "
            "nonlinear model' (fig. 3.8)",
        )
    ]
