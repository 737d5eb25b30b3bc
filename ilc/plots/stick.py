"""Stick diagrams of a walk (thesis figs 3.3, 3.6): a few steps large, every step as a strip."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from ilc.errors import InputError
from ilc.plots._common import (
    STANCE_COLOUR,
    SWING_COLOUR,
    TORSO_COLOUR,
    ground_to_world,
    save,
    step_figures,
    step_origins,
    stick_figures,
)

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


def _draw_figure(ax, fig, lw, alpha) -> None:
    """One configuration: stance side solid, swing side dotted, torso solid; joints marked."""
    ax.plot(fig.stance[:, 0], fig.stance[:, 1], "-", color=STANCE_COLOUR, lw=lw, alpha=alpha)
    ax.plot(fig.swing[:, 0], fig.swing[:, 1], ":", color=SWING_COLOUR, lw=lw, alpha=alpha)
    if len(fig.torso):
        ax.plot(fig.torso[:, 0], fig.torso[:, 1], "-", color=TORSO_COLOUR, lw=lw, alpha=alpha)
    ax.plot(fig.hip[0], fig.hip[1], "o", color="k", ms=3 if lw > 1 else 1.5, alpha=alpha)
    if len(fig.knees):
        ax.plot(
            fig.knees[:, 0],
            fig.knees[:, 1],
            "o",
            mfc="w",
            mec="k",
            mew=0.7 if lw > 1 else 0.4,
            ms=3 if lw > 1 else 1.5,
            alpha=alpha,
        )


def snapshot_indices(step, snapshots: int) -> np.ndarray:
    """The recorded samples of ``step`` drawn as its ``snapshots`` snapshots."""
    return np.unique(np.linspace(0, len(step.x) - 1, snapshots).astype(int))


def _draw_steps(ax, model: WalkerModel, walk, params, which, origins, snapshots, lw=1.6) -> None:
    """Snapshots of the steps ``which``; later snapshots of a step are drawn darker."""
    alphas = np.linspace(0.3, 1.0, snapshots)
    for k in which:
        step = walk.steps[k]
        idx = snapshot_indices(step, snapshots)
        figures = step_figures(model, step, params, origins[k], idx)
        for fig, a in zip(figures, alphas[-len(idx) :], strict=True):
            _draw_figure(ax, fig, lw, a)


def _ground(ax, slope, start, end) -> None:
    ends = ground_to_world(np.array([[start, 0.0], [end, 0.0]]), slope)
    ax.plot(ends[:, 0], ends[:, 1], "k-", lw=1)


def _legend(ax, model: WalkerModel, params) -> None:
    handles = [
        Line2D([], [], color=STANCE_COLOUR, ls="-", lw=1.6, label="stance leg"),
        Line2D([], [], color=SWING_COLOUR, ls=":", lw=1.6, label="swing leg"),
    ]
    sample = stick_figures(model, np.linspace(0.1, 0.3, model.n_q), params)[0]
    if len(sample.torso):
        handles.append(Line2D([], [], color=TORSO_COLOUR, ls="-", lw=1.6, label="torso"))
    handles.append(Line2D([], [], color="k", marker="o", ls="", ms=3, label="hip"))
    if len(sample.knees):
        handles.append(
            Line2D([], [], color="k", marker="o", mfc="w", mew=0.7, ls="", ms=3, label="knee")
        )
    ax.legend(
        handles=handles,
        loc="upper left",
        fontsize=8,
        framealpha=0.9,
    )


def stick_diagram(
    model: WalkerModel,
    walk,
    params: dict,
    path,
    title: str,
    snapshots_per_step: int = 6,
    detail_steps: int = 3,
    detail: str = "last",
) -> Path:
    """Snapshots of the recorded steps, stance leg solid (blue), swing leg dotted (red).

    A model with a skeleton (``model.skeleton``) is drawn with it: knees (open circles) and a
    torso (solid grey, hip to head) appear; otherwise each leg is one line from foot to hip.

    With more than ``detail_steps + 1`` steps, the top panel shows ``detail_steps`` steps
    (the ``"first"`` or ``"last"`` ones) large and the bottom panel every step as a strip, the
    detailed steps shaded; otherwise one panel shows them all. Later snapshots within a step
    are drawn darker. Lengths in metres (world frame: x right, y up).
    """
    if any(s.x is None for s in walk.steps):
        raise InputError("stick diagrams need recorded trajectories (record_trajectory=True)")
    slope = params.get("slope", 0.0)
    n = len(walk.steps)
    origins = step_origins(walk)
    split = n > detail_steps + 1
    if not split:
        fig, ax = plt.subplots(figsize=(8, 3.6))
        _draw_steps(ax, model, walk, params, range(n), origins, snapshots_per_step)
        _ground(ax, slope, -0.5, origins[-1] + 0.5)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(title)
        _legend(ax, model, params)
        return save(fig, path)
    which = range(detail_steps) if detail == "first" else range(n - detail_steps, n)
    fig, (top, strip) = plt.subplots(
        2, 1, figsize=(9, 6.2), gridspec_kw={"height_ratios": [3.2, 1.0]}, layout="constrained"
    )
    _draw_steps(top, model, walk, params, which, origins, snapshots_per_step)
    lo, hi = origins[which[0]], origins[which[-1] + 1]
    _ground(top, slope, lo - 0.4, hi + 0.4)
    top.set_aspect("equal")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title(f"{title}\nsteps {which[0] + 1}-{which[-1] + 1} of {n}", fontsize=10)
    top.grid(alpha=0.2)
    _legend(top, model, params)
    _draw_steps(strip, model, walk, params, range(n), origins, 3, lw=0.8)
    _ground(strip, slope, -0.3, origins[-1] + 0.3)
    band = ground_to_world(np.array([[lo, 0.0], [hi, 0.0]]), slope)
    strip.axvspan(band[0, 0], band[1, 0], color="0.85", zorder=0, label="steps above")
    strip.set_aspect("equal")
    strip.set_xlabel("x (m)")
    strip.set_ylabel("y (m)")
    strip.set_title(f"all {n} steps (3 snapshots each); shaded: the steps above", fontsize=9)
    return save(fig, path)
