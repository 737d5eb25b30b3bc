"""Beyond the thesis: the passive kneed walker (McGeer 1990; masses and lengths of Hsu Chen 2007).

It is a cycle of two phases: the swing knee swings free until it straightens and locks (knee
strike), then the legs are straight until the heel strike. Its gait is found by Newton from the
declared initial state, checked against its own invariants (the impacts take exactly what
gravity gives) and against finite differences of the step map.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from generated import kneed_walker
from ilc import plots
from ilc.core.differences import central_differences
from ilc.experiments.records import Record, record
from ilc.plots.animation import animate_walk
from ilc.plots.joints import joint_phase_portraits
from ilc.sim.hybrid import SimulationOptions, WalkResult, walk
from ilc.sim.poincare import FixedPoint, fixed_point, step_map

KNEED_SLOPE = -0.0504  # rad, Hsu Chen (2007)
SECTION = "kneed walker"
RECORD = SimulationOptions(record_trajectory=True)


def kneed_gait_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The passive kneed gait at ``slope = -0.0504``: fixed point, events, energy, stability.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Walk 6 steps instead of 12 for the figures.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    params = {"slope": KNEED_SLOPE}
    fp = fixed_point(kneed_walker, np.array(kneed_walker.default_state), params=params)
    steps = 6 if quick else 12
    gait = _kicked_walk(fp, params, steps, fig_dir)
    return _gait_records(fp, params) + [
        record(
            "kneed walker: steps walked from a kicked start",
            SECTION,
            None,
            len(gait.steps),
            check=not gait.fell and len(gait.steps) == steps,
            what=f"all {steps} steps from the gait with dq1, dq2 kicked by 0.03 rad/s",
            note="the walk settles back onto the gait (fig_walkers_1)",
        ),
    ]


def _kicked_walk(fp: FixedPoint, params: dict, steps: int, fig_dir: Path) -> WalkResult:
    """``steps`` steps from the gait with a small kick (it settles), and its figures."""
    model = kneed_walker
    start = fp.state + np.array([0.0, 0.0, 0.0, 0.03, -0.03, 0.0])  # a small kick: it settles
    gait = walk(model, start, steps, params=params, options=RECORD)
    plots.stick_diagram(
        model,
        gait,
        params,
        fig_dir / "fig_walkers_1_kneed_stick.png",
        f"Passive kneed walker, slope {KNEED_SLOPE} rad, {len(gait.steps)} steps",
    )
    joint_phase_portraits(
        model, gait, fig_dir / "fig_walkers_2_kneed_joints.png", "Kneed walker: every joint"
    )
    plots.eigenvalue_map(
        fp.multipliers,
        fig_dir / "fig_walkers_3_kneed_multipliers.png",
        "Floquet multipliers of the passive kneed gait",
        "multipliers",
    )
    animate_walk(
        model,
        WalkResult(gait.steps[-3:]),
        params,
        fig_dir / "anim_walkers_kneed.gif",
        "passive kneed walker",
    )
    return gait


def _gait_records(fp: FixedPoint, params: dict) -> list[Record]:
    """The fixed point: residual, state, timing, step length, energy, stability and Jacobian."""
    model = kneed_walker
    step = fp.step
    knee, heel = step.events
    full = model.params(**params)
    m_total = full["m_h"] + 2 * (full["m_t"] + full["m_s"])
    gain = m_total * full["g"] * math.sin(abs(KNEED_SLOPE)) * step.step_length
    lost = knee.energy_lost + heel.energy_lost
    leg = full["a1"] + full["b1"] + full["a2"] + full["b2"]
    chord = 2 * leg * math.sin(abs(heel.x_pre[0]))

    hsu_chen = "Hsu Chen (2007) starts from q1 = 0.1877 rad from the vertical (0.2381 here)"
    return [
        record(
            "kneed walker: fixed point residual",
            SECTION,
            None,
            fp.residual,
            check=fp.residual <= 1e-10,
            what="Newton from the declared initial state converged: ||P(x) - x|| <= 1e-10",
            note=hsu_chen,
        ),
        record(
            "kneed walker: post-impact state [q1, q2, q3, dq1, dq2, dq3]",
            SECTION,
            None,
            [round(float(v), 6) for v in fp.state],
            check=abs(fp.state[1] + 2 * fp.state[0]) < 1e-9 and fp.state[2] == fp.state[5] == 0,
            what="feet on the ground (q2 = -2 q1), the new swing knee straight and at rest",
            note="the swing knee is released straight after every heel strike",
        ),
        record(
            "kneed walker: period and knee-strike time (s)",
            SECTION,
            None,
            [round(fp.period, 6), round(knee.time, 6)],
            check=0 < knee.time < fp.period,
            what="the knee locks during the step, before the heel strike",
            note="McGeer's kneed gait: the swing knee folds, swings through and locks",
        ),
        record(
            "kneed walker: step length (m)",
            SECTION,
            None,
            round(fp.step_length, 6),
            check=abs(fp.step_length - chord) < 1e-12,
            what="it is the chord 2 L sin|q1-| of two straight legs of length L at heel strike",
            note="the distance between the feet at heel strike, along the ground",
        ),
        record(
            "kneed walker: energy lost at knee and heel strike (J)",
            SECTION,
            None,
            [round(knee.energy_lost, 6), round(heel.energy_lost, 6)],
            check=abs(lost - gain) <= 1e-9 * gain,
            what=(
                "together they equal m_total g sin|slope| x step length "
                f"({gain:.9f} J) to 1e-9: over a period gravity pays for the impacts"
            ),
            note="the knee strike takes about 4 % of what the heel strike does",
        ),
        record(
            "kneed walker: spectral radius of the step map",
            SECTION,
            None,
            round(fp.spectral_radius, 6),
            check=fp.stable,
            what="the passive gait is stable: every multiplier inside the unit circle",
            note="three multipliers are zero: the impact surface, and the released knee",
        ),
        _jacobian_record(fp, params),
    ]


def _jacobian_record(fp: FixedPoint, params: dict) -> Record:
    """The step map's Jacobian (saltation at both impacts) against central differences."""
    fd = central_differences(lambda x: step_map(kneed_walker, x, params=params), fp.state)
    fd_gap = float(np.max(np.abs(fd - fp.jacobian)))
    return record(
        "kneed walker: step-map Jacobian against finite differences",
        SECTION,
        None,
        fd_gap,
        check=fd_gap < 1e-6,
        what="saltation at the knee strike and the heel strike, vs central differences",
        note="the largest entry of the difference, over the 6 x 6 Jacobian",
    )
