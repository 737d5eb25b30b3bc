"""Thesis chapter 3, passive walking: ten steps on flat ground from the thesis' initial state,
and the passive gait down the -3 degree slope, its limit cycle, fixed point and Floquet
multipliers (figs 3.3-3.7).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.experiments.records import Record, record
from ilc.plots.animation import animate_walk
from ilc.sim import THESIS_X0
from ilc.sim.hybrid import SimulationOptions, WalkResult, walk
from ilc.sim.poincare import FixedPoint, fixed_point

THESIS_SLOPE = math.radians(-3.0)  # section 3.4.2, downhill
RECORD = SimulationOptions(record_trajectory=True)


def passive_flat(steps: int = 10):
    """Walk the passive compass gait on flat ground from the thesis' initial state.

    Parameters
    ----------
    steps : int
        Number of steps to attempt.

    Returns
    -------
    Walk
        The walk with recorded trajectories, as returned by :func:`ilc.sim.hybrid.walk`.
    """
    return walk(compass_gait, THESIS_X0, steps, params={"slope": 0.0}, options=RECORD)


def passive_slope(steps: int = 30):
    """Walk the passive compass gait down the -3 degree slope from the thesis' initial state.

    Parameters
    ----------
    steps : int
        Number of steps to attempt.

    Returns
    -------
    Walk
        The walk with recorded trajectories, as returned by :func:`ilc.sim.hybrid.walk`.
    """
    return walk(compass_gait, THESIS_X0, steps, params={"slope": THESIS_SLOPE}, options=RECORD)


def flat_ground_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Passive gait on flat ground, section 3.3.1 (figs 3.3 and 3.4).

    Ten passive steps from the thesis' initial state: the walk completes, the steps shrink and
    every impact loses energy.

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
    flat = passive_flat(10)
    plots.stick_diagram(
        compass_gait,
        flat,
        {"slope": 0.0},
        fig_dir / "fig_3_3_stick_flat.png",
        "Fig. 3.3: passive compass gait, flat ground, 10 steps",
        detail="first",
    )
    plots.phase_portrait(
        flat, fig_dir / "fig_3_4_phase_flat.png", "Fig. 3.4: one leg, flat ground, 10 steps"
    )
    lengths = [s.step_length for s in flat.steps]
    losses = [s.energy_pre - s.energy_post for s in flat.steps]
    shrinking = bool(np.all(np.diff(lengths) < 0))
    return [
        record(
            "flat ground: steps completed of 10",
            "3.3.1",
            None,
            len(flat.steps),
            check=len(flat.steps) == 10 and not flat.fell,
            what="all 10 steps completed without a fall",
            note="fig. 3.3: ten passive steps on flat ground",
        ),
        record(
            "flat ground: step length decreases every step",
            "3.3.1",
            None,
            shrinking,
            check=shrinking,
            what="every step length is shorter than the one before",
            note="the thesis: 'steps ... getting smaller and smaller'",
        ),
        record(
            "flat ground: energy lost at every impact (J, smallest)",
            "3.3.1",
            None,
            float(min(losses)),
            check=min(losses) > 0,
            what="the energy just after every impact is below the energy just before",
            note="the thesis: the passive compass gait on flat ground 'is losing energy'",
        ),
    ]


def slope_limit_cycle_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Passive gait down the -3 degree slope and its fixed point, section 3.4.2 (figs 3.6, 3.7).

    The walk from the thesis' initial state converges to a stable limit cycle: the Poincare
    fixed point, its step period and Floquet multipliers, and the gap left by the walk.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Walk 12 steps instead of 30 (and accept a larger gap to the fixed point).

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    slope = passive_slope(12 if quick else 30)
    _slope_walk_figures(slope, fig_dir)
    fp = fixed_point(compass_gait, slope.steps[-1].x_post, params={"slope": THESIS_SLOPE})
    plots.eigenvalue_map(
        fp.multipliers,
        fig_dir / "fig_3_7b_multipliers_slope.png",
        "Floquet multipliers of the -3 degree passive gait",
        "multipliers",
    )
    return _limit_cycle_records(slope, fp, quick)


def _slope_walk_figures(slope: WalkResult, fig_dir: Path) -> None:
    """Figs 3.6 and 3.7 and the animation of the last steps down the slope."""
    plots.stick_diagram(
        compass_gait,
        slope,
        {"slope": THESIS_SLOPE},
        fig_dir / "fig_3_6_stick_slope.png",
        "Fig. 3.6: passive compass gait down a 3 degree slope",
    )
    animate_walk(
        compass_gait,
        WalkResult(slope.steps[-4:]),
        {"slope": THESIS_SLOPE},
        fig_dir / "anim_3_passive_slope.gif",
        "passive gait down -3 deg, limit cycle",
    )
    plots.phase_portrait(
        slope, fig_dir / "fig_3_7_limit_cycle_slope.png", "Fig. 3.7: limit cycle down the slope"
    )


def _limit_cycle_records(slope: WalkResult, fp: FixedPoint, quick: bool) -> list[Record]:
    """The fixed point's residual, state, period and multipliers, and the walk's gap to it."""
    gap = float(np.max(np.abs(slope.steps[-1].x_post - fp.state)))
    tol = 1e-3 if quick else 1e-6  # quick: 12 steps instead of 30
    return [
        record(
            "slope -3 deg: fixed point residual",
            "3.4.2",
            None,
            fp.residual,
            check=fp.residual <= 1e-10,
            what="Newton converged: the fixed point's residual ||P(x) - x|| <= 1e-10",
            note="the periodic gait the thesis' walk converges to (fig. 3.7)",
        ),
        record(
            "slope -3 deg: post-impact fixed point [q1, q2, dq1, dq2]",
            "3.4.2",
            None,
            [round(float(v), 6) for v in fp.state],
            check=abs(fp.state[1] + 2 * fp.state[0]) < 1e-9,
            what="both feet on the ground, as just after heel strike: |q2 + 2 q1| < 1e-9",
            note="the state of the limit cycle of fig. 3.7 just after heel strike",
        ),
        record(
            "slope -3 deg: step period (s)",
            "3.4.2",
            None,
            round(fp.period, 6),
            check=abs(slope.steps[-1].t_impact - fp.period) < 1e-3,
            what="the walk's last step from x0 lasts the fixed point's period to 1e-3 s",
            note="the period of the limit cycle of fig. 3.7",
        ),
        record(
            "slope -3 deg: largest multiplier modulus",
            "3.4.2",
            None,
            round(fp.spectral_radius, 6),
            check=fp.stable,
            what="every Floquet multiplier inside the unit circle (modulus < 1)",
            note="the thesis: 'converged to a stable limit cycle'",
        ),
        record(
            "slope -3 deg: walk from x0 reaches the fixed point (max abs gap)",
            "3.4.2",
            None,
            gap,
            check=gap < tol,
            what=f"max abs gap < {tol:g} after {len(slope.steps)} steps",
            note="the thesis: the walk from x0 'has converged to a stable limit cycle'",
        ),
    ]
