"""Thesis chapter 6, section 6.1: cyclic D-ILC with impulses (figs 6.1-6.5).

:func:`impulse_study` learns 500 steps on flat ground, on the slope, and on the slope with
0.1 Kd; :func:`largest_multiplier` is shared with the PD-ILC studies.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from generated import compass_gait
from ilc.experiments.chapter6.figures import impulse_figures
from ilc.experiments.records import Record, record
from ilc.walker.run import WalkLearnResult, WalkLearnSpec, run_spec

SLOPE_DEG = -3.0


def largest_multiplier(result: WalkLearnResult, default=None):
    """The largest modulus of the learned gait's step-map multipliers, or ``default`` if none."""
    mult = result.fixed_point_multipliers
    return max(math.hypot(*m) for m in mult) if mult else default


def impulse_study(fig_dir: Path) -> list[Record]:
    """Section 6.1: cyclic D-ILC with impulses, 500 steps on flat ground, on the slope, and on
    the slope with 0.1 Kd (figs 6.1-6.5)."""
    out: list[Record] = []
    printed_steps = {"flat": (20, "6.1.1"), "slope": (40, "6.1.2")}
    for tag, slope, scale, f_torque, f_phase in (
        ("flat", 0.0, 1.0, "6_1", "6_2"),
        ("slope", SLOPE_DEG, 1.0, "6_3", "6_4"),
        ("slope_kd_0.1", SLOPE_DEG, 0.1, "6_5", None),
    ):
        spec = WalkLearnSpec.defaults_for(
            compass_gait, method="d-impulse", steps=500, slope_deg=slope, kd_scale=scale
        )
        res = run_spec(compass_gait, spec, keep_run=True)
        impulse_figures(res, fig_dir, tag, f_torque, f_phase)
        if tag in printed_steps:
            torques = res.run.torques
            final = torques[-1]
            off = np.max(np.abs(torques - final), axis=1) > 0.01 * np.max(np.abs(final))
            settled = int(np.nonzero(off)[0][-1]) + 2 if off.any() else 1
            printed, sec = printed_steps[tag]
            out.append(
                record(
                    f"D-ILC impulses, {tag}: steps until the torques stay within 1 % "
                    "of their final value",
                    sec,
                    printed,
                    settled,
                    check=res.converged,
                    what="D-ILC converged in 500 steps: torque and state change < 1e-9 over "
                    "the last 5 steps",
                    note="the thesis reads 'steady state' off its figure; its desired state x* "
                    "and its impulsive torque are not given: here x* is the thesis' initial state "
                    "and the torque an angular impulse at the start of a step (docs/"
                    "conventions.md), so the learned gait and its transient differ; ours is the "
                    "last step outside a 1 % band around the final torque",
                )
            )
        radius = largest_multiplier(res)
        out.append(
            record(
                f"D-ILC impulses, {tag}: converged to a periodic gait (torque constant to 1e-9)",
                "6.1",
                None,
                res.converged,
                check=res.converged,
                what="torque and state change < 1e-9 over the last 5 of 500 steps",
                note="the thesis: a stable walking pattern (figs 6.2, 6.4, 6.5)"
                + (
                    f"; final impulse {np.round(res.final_torque, 5).tolist()} N m s"
                    if res.final_torque
                    else ""
                ),
            )
        )
        if radius is not None:
            out.append(
                record(
                    f"D-ILC impulses, {tag}: learned gait's largest multiplier",
                    "6.1",
                    None,
                    round(radius, 4),
                    check=radius < 1.0,
                    what="every multiplier of the learned gait's step map inside the unit circle",
                    note="a stable fixed point of the step map: the thesis' 'stable walking "
                    "pattern'",
                )
            )
    return out
