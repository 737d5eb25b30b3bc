"""Figures of an optimised gait: torques, joint angles, a stick diagram and phase portraits.

The stick diagram and phase portraits are drawn from the gait *replayed* by the hybrid
simulator (its torques from its start state), so they show what the robot does, events and
impacts included; the torque and angle plots show the optimiser's own solution, with the
phase boundaries (events) as vertical lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ilc.plots._common import finish  # noqa: E402
from ilc.plots.joints import joint_phase_portraits  # noqa: E402
from ilc.plots.stick import stick_diagram  # noqa: E402
from ilc.sim.hybrid import SimulationOptions, walk  # noqa: E402

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = ["gait_figures", "gait_torques", "gait_angles", "torque_staircase"]


def _events(ax, event_times) -> None:
    for name, t in event_times.items():
        ax.axvline(t, color="0.5", lw=0.8, ls="--")
        ax.annotate(
            name.replace("_", " "),
            (t, 1.0),
            xycoords=("data", "axes fraction"),
            ha="right",
            va="top",
            fontsize=7,
            rotation=90,
            color="0.35",
        )


def torque_staircase(names, breakpoints, u, path, title: str, event_times=None) -> Path:
    """Held torques as staircases: ``u[k]`` (shape ``(K, n_u)``) on ``[t_k, t_k+1)`` of
    ``breakpoints`` (shape ``(K + 1,)``), one line per input ``names``; events as dashed lines."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for j, name in enumerate(names):
        ax.step(breakpoints, np.append(u[:, j], u[-1, j]), where="post", lw=1.3, label=name)
    _events(ax, event_times or {})
    return finish(fig, ax, path, title, "time in the step (s)", "torque (N m)")


def gait_torques(model: WalkerModel, result, path, title: str) -> Path:
    """Each input's torque over the step, held on the optimiser's intervals."""
    return torque_staircase(
        model.input_names, result.breakpoints, result.u, path, title, result.event_times
    )


def gait_angles(model: WalkerModel, result, path, title: str) -> Path:
    """Each coordinate over the step, at the collocation knots."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for i, name in enumerate(model.coordinates):
        ax.plot(result.t, result.x[:, i], "-", lw=1.3, marker=".", ms=3, label=name)
    _events(ax, result.event_times)
    return finish(fig, ax, path, title, "time in the step (s)", "angle (rad)")


def gait_figures(model: WalkerModel, result, plot_dir, tag: str, steps: int = 3) -> list[Path]:
    """``gait_torques.png``, ``gait_angles.png``, ``gait_stick.png`` and ``gait_joints.png``.

    The stick diagram and portraits replay ``steps`` steps of the gait's torques (an open-loop
    replay: an unstable gait drifts, which the figures then show).
    """
    plot_dir = Path(plot_dir)
    out = [
        gait_torques(model, result, plot_dir / "gait_torques.png", f"Torques, {tag}"),
        gait_angles(model, result, plot_dir / "gait_angles.png", f"Joint angles, {tag}"),
    ]
    replay = walk(
        model,
        result.x0,
        steps,
        inputs=result.step_input(),
        params=result.params,
        options=SimulationOptions(record_trajectory=True),
    )
    if replay.steps:
        out.append(
            stick_diagram(
                model, replay, result.params, plot_dir / "gait_stick.png", f"Optimised gait, {tag}"
            )
        )
        out.append(
            joint_phase_portraits(
                model, replay, plot_dir / "gait_joints.png", f"Optimised gait, {tag}: every joint"
            )
        )
    return out
