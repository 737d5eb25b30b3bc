"""Animated GIFs of a walk: the walker stepping over the ground (matplotlib + Pillow)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from ilc.core.validation import positive_int  # noqa: E402
from ilc.errors import InputError, OutputPathError  # noqa: E402
from ilc.plots._common import (  # noqa: E402
    STANCE_COLOUR,
    SWING_COLOUR,
    TORSO_COLOUR,
    ground_to_world,
    step_figures,
    step_origins,
)

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = ["animate_walk"]
GIF_DPI = 70


def _frames(model: WalkerModel, walk, params: dict, frames_per_step: int):
    """``(StickFigure, step number)`` of every frame, world coordinates."""
    origins = step_origins(walk)
    out = []
    for k, step in enumerate(walk.steps):
        if step.x is None or step.t is None:
            raise InputError(
                "animate_walk needs a walk recorded with SimulationOptions(record_trajectory=True)"
            )
        # frames evenly spaced in time; the impact frame belongs to the next step's start
        t = np.asarray(step.t, dtype=float)
        times = np.linspace(t[0], t[-1], frames_per_step, endpoint=False)
        idx = np.minimum(np.searchsorted(t, times), len(t) - 1)
        out.extend((f, k + 1) for f in step_figures(model, step, params, origins[k], idx))
    last = walk.steps[-1]
    end = step_figures(model, last, params, origins[-2], np.array([len(last.x) - 1]))
    out.append((end[0], len(walk.steps)))
    return out


def animate_walk(
    model: WalkerModel, walk, params, path, title: str = "", frames_per_step: int = 8, fps: int = 20
) -> Path:
    """Write a GIF of the walker over the steps of ``walk``; return its path.

    Parameters
    ----------
    model : generated walker model
        Gives ``hip_position`` and ``swing_foot`` (stance-foot frame) and ``n_q``; a model
        with a ``skeleton`` is drawn with it (knees, torso).
    walk : ilc.sim.hybrid.WalkResult
        Walked with ``SimulationOptions(record_trajectory=True)``: every step's ``x``
        (states, ``(N, n_x)``) and ``t`` (times) are drawn.
    params : dict
        The model parameters of the walk (``slope`` in radians tilts the ground).
    path : str or Path
        The GIF file.
    title : str
        Shown above the walker, followed by the step number.
    frames_per_step : int
        Frames per step, evenly spaced in time.
    fps : int
        Frames per second of the GIF.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InputError
        If ``walk`` has no steps, a step has no recorded trajectory, or ``frames_per_step``
        or ``fps`` is not a positive integer.
    OutputPathError
        If the file cannot be written.
    """
    if not walk.steps:
        raise InputError("animate_walk needs a walk with at least one step")
    positive_int(frames_per_step, "frames_per_step")
    positive_int(fps, "fps")
    params = dict(params or {})
    frames = _frames(model, walk, params, int(frames_per_step))
    fig, ax = _stage(frames, params)
    lines = _artists(ax, frames[0][0])
    heading = ax.set_title(title, fontsize=10)
    fig.tight_layout()

    def draw(i):
        fig_k, k = frames[i]
        drawn = [*_pose(lines, fig_k), heading]
        heading.set_text(f"{title}  (step {k} of {len(walk.steps)})".strip())
        return drawn

    anim = FuncAnimation(fig, draw, frames=len(frames), interval=1000 / fps, blit=False)
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        anim.save(path, writer=PillowWriter(fps=int(fps)), dpi=GIF_DPI)
    except OSError as exc:
        raise OutputPathError(f"cannot write animation {path}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return path


def _stage(frames, params: dict):
    """The figure and its axes: the ground, and limits that hold every frame."""
    pts = np.concatenate([f.points for f, _ in frames])
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    pad = 0.15 * max(x1 - x0, y1 - y0, 0.5)
    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    ground = ground_to_world(
        np.array([[x0 - 10 * pad, 0.0], [x1 + 10 * pad, 0.0]]), params.get("slope", 0.0)
    )
    ax.plot(ground[:, 0], ground[:, 1], "k-", lw=1.5)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(min(y0, 0.0) - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def _artists(ax, first) -> dict:
    """The walker's lines and dots (torso and knees if the first frame ``first`` has them),
    empty until :func:`_pose` places them, and the legend."""
    lines = {}
    (lines["stance"],) = ax.plot([], [], "-", color=STANCE_COLOUR, lw=3, label="stance leg")
    (lines["swing"],) = ax.plot([], [], "--", color=SWING_COLOUR, lw=3, label="swing leg")
    if len(first.torso):
        (lines["torso"],) = ax.plot([], [], "-", color=TORSO_COLOUR, lw=3, label="torso")
    (lines["hip"],) = ax.plot([], [], "ko", ms=7)
    if len(first.knees):
        (lines["knees"],) = ax.plot([], [], "o", mfc="w", mec="k", mew=1.2, ms=5, label="knee")
    ax.legend(loc="upper right", fontsize=7)
    return lines


def _pose(lines: dict, figure) -> list:
    """Place the artists ``lines`` at the stick figure ``figure``; return those drawn."""
    lines["stance"].set_data(figure.stance[:, 0], figure.stance[:, 1])
    lines["swing"].set_data(figure.swing[:, 0], figure.swing[:, 1])
    lines["hip"].set_data([figure.hip[0]], [figure.hip[1]])
    drawn = [lines["stance"], lines["swing"], lines["hip"]]
    for part in ("torso", "knees"):
        if part in lines:
            points = getattr(figure, part)
            lines[part].set_data(points[:, 0], points[:, 1])
            drawn.append(lines[part])
    return drawn
