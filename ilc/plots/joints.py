"""Phase portraits per joint: every coordinate ``q_i`` against its rate ``dq_i``, all steps."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.colors import ListedColormap, Normalize  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from ilc.errors import InputError  # noqa: E402
from ilc.plots._common import save  # noqa: E402

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = ["joint_phase_portraits", "event_points"]
MAX_STEP_LEGEND = 8  # more steps than this: a colour bar instead of one legend entry each
_EVENT_STYLES = {  # marker and colour of an event's pre- and post-impact states
    "heel_strike": ("s", "tab:red"),
    "knee_strike": ("^", "tab:purple"),
}
_OTHER_STYLES = (("D", "tab:brown"), ("v", "tab:olive"), ("P", "tab:cyan"))


def event_points(walk) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The states just before and after every event of the walk, by event name:
    ``{name: (x_pre (m, n_x), x_post (m, n_x))}`` in the order they happened.

    The heel strike's ``x_post`` is the next step's start (the legs relabelled).
    """
    out: dict[str, tuple[list, list]] = {}
    for step in walk.steps:
        for ev in step.events:
            pre, post = out.setdefault(ev.name, ([], []))
            pre.append(np.asarray(ev.x_pre, dtype=float))
            post.append(np.asarray(ev.x_post, dtype=float))
    return {name: (np.array(pre), np.array(post)) for name, (pre, post) in out.items()}


def _style(name: str, others: dict[str, tuple[str, str]]) -> tuple[str, str]:
    if name in _EVENT_STYLES:
        return _EVENT_STYLES[name]
    if name not in others:
        others[name] = _OTHER_STYLES[len(others) % len(_OTHER_STYLES)]
    return others[name]


def _grid(n: int) -> tuple[int, int]:
    cols = n if n <= 3 else 3
    return math.ceil(n / cols), cols


def joint_phase_portraits(model: WalkerModel, walk, path, title: str) -> Path:
    """One panel per coordinate of ``model``: ``q_i`` (rad) against ``dq_i`` (rad/s), every
    step of ``walk`` overlaid (coloured by step); saved to ``path``.

    The impacts are jumps: the states just before (filled marker) and after (open marker) each
    event are marked and joined by a thin dashed line (a knee strike changes the rates only, a
    heel strike also relabels the legs, so the angles jump to the next step's start).

    Parameters
    ----------
    model : generated walker model
        Gives ``n_q`` and the coordinate names ``coordinates``.
    walk : ilc.sim.hybrid.WalkResult
        Walked with ``SimulationOptions(record_trajectory=True)``.
    path : str or Path
        The figure file.
    title : str
        The figure's title.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InputError
        If ``walk`` has no steps or a step has no recorded trajectory.
    OutputPathError
        If the file cannot be written.
    """
    if not walk.steps:
        raise InputError("joint phase portraits need a walk with at least one step")
    if any(s.x is None for s in walk.steps):
        raise InputError(
            "joint phase portraits need recorded trajectories (record_trajectory=True)"
        )
    n_q, n = model.n_q, len(walk.steps)
    names = list(model.coordinates)
    rows, cols = _grid(n_q)
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.6 * cols, 3.2 * rows + 0.6), squeeze=False, layout="constrained"
    )
    axes = axes.ravel()
    for ax in axes[n_q:]:
        fig.delaxes(ax)
    cmap = ListedColormap(plt.get_cmap("viridis")(np.linspace(0.0, 0.9, 256)))  # no yellow
    colours = [cmap(0.5 if n == 1 else k / (n - 1)) for k in range(n)]
    events = event_points(walk)
    others: dict[str, tuple[str, str]] = {}
    for i, ax in enumerate(axes[:n_q]):
        _panel(ax, i, n_q, walk, colours, events, others)
        ax.set_xlabel(f"{names[i]} (rad)")
        ax.set_ylabel(f"d{names[i]} (rad/s)")
        ax.set_title(names[i], fontsize=10)
        ax.grid(alpha=0.3)
    handles = _event_handles(events, others)
    if n <= MAX_STEP_LEGEND:
        handles += [Line2D([], [], color=c, label=f"step {k + 1}") for k, c in enumerate(colours)]
    else:
        bar = ScalarMappable(cmap=cmap, norm=Normalize(1, n))
        fig.colorbar(bar, ax=list(axes[:n_q]), shrink=0.8, pad=0.01, label="step")
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 6), fontsize=8)
    fig.suptitle(title, fontsize=11)
    return save(fig, path)


def _panel(ax, i: int, n_q: int, walk, colours, events, others) -> None:
    """Coordinate ``i``'s portrait: every step, the start, and each event's jumps."""
    for step, colour in zip(walk.steps, colours, strict=True):
        ax.plot(step.x[:, i], step.x[:, n_q + i], "-", color=colour, lw=1.0)
    first = walk.steps[0].x[0]
    ax.plot(first[i], first[n_q + i], "o", color="tab:green", ms=6, zorder=4)
    for name, (pre, post) in events.items():
        marker, colour = _style(name, others)
        for a, b in zip(pre, post, strict=True):
            ax.plot([a[i], b[i]], [a[n_q + i], b[n_q + i]], "--", color="0.5", lw=0.6)
        ax.plot(pre[:, i], pre[:, n_q + i], marker, color=colour, ms=5, zorder=5)
        ax.plot(post[:, i], post[:, n_q + i], marker, mfc="w", mec=colour, mew=1.2, ms=5, zorder=5)


def _event_handles(events, others) -> list:
    """Legend entries: the start, and each event's states before and after it."""
    handles = [Line2D([], [], color="tab:green", marker="o", ls="", label="start")]
    for name in events:
        marker, colour = _style(name, others)
        label = name.replace("_", " ")
        handles += [
            Line2D([], [], color=colour, marker=marker, ls="", label=f"{label}: before"),
            Line2D([], [], mfc="w", mec=colour, marker=marker, ls="", label=f"{label}: after"),
        ]
    return handles
