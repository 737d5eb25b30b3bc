"""Shared pieces of the figures: saving, labels, sane log ticks, walker geometry."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator  # noqa: E402

from ilc.errors import InputError, OutputPathError  # noqa: E402

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

DPI = 110
STANCE_COLOUR = "tab:blue"  # the stance leg, solid, in stick diagrams and animations
SWING_COLOUR = "tab:red"  # the swing leg, dotted (dashed in animations)
TORSO_COLOUR = "0.25"  # a torso (hip to head), solid
_NICE_DECADES = (1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500)


def save(fig, path) -> Path:
    """Save and close ``fig``; OS errors become :class:`~ilc.errors.OutputPathError`."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=DPI, bbox_inches="tight")
    except OSError as exc:
        raise OutputPathError(f"cannot write figure {path}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return path


def finish(fig, ax, path, title: str, xlabel: str, ylabel: str, legend: bool = True) -> Path:
    """Labels, grid, sane log ticks and legend, then save: the common tail of the line plots."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, which="major")
    log_ticks(ax)
    if legend:
        ax.legend(loc="best", fontsize=8)
    return save(fig, path)


def _decade_label(value: float, _pos=None) -> str:
    # Locators may probe 0 or negative positions (e.g. while autoscaling): no label there.
    if not (value > 0 and math.isfinite(value)):
        return ""
    return f"$10^{{{round(math.log10(value))}}}$"


def log_ticks(ax, max_ticks: int = 8) -> None:
    """On a logarithmic y axis, major ticks every 1, 2, 5, 10, 20, ... decades (at most
    ``max_ticks`` of them), labelled ``10^n``; nothing on a linear axis."""
    if ax.get_yscale() != "log":
        return
    lo, hi = ax.get_ylim()
    if not (lo > 0 and hi > lo):
        return
    span = math.log10(hi) - math.log10(lo)
    step = next((d for d in _NICE_DECADES if span / d <= max_ticks), _NICE_DECADES[-1])
    if step == 1:
        return  # matplotlib's own ticks (with minor ticks) are fine then
    ax.yaxis.set_major_locator(LogLocator(base=10.0**step, numticks=max_ticks + 2))
    ax.yaxis.set_major_formatter(FuncFormatter(_decade_label))
    ax.yaxis.set_minor_locator(NullLocator())


def with_unit(name: str) -> str:
    """A walker state name with its unit: ``q1 (rad)``, ``dq1 (rad/s)``; unchanged if it has
    one already (or is not a state name)."""
    if "(" in name:
        return name
    if name.startswith("dq") or name.startswith("d"):
        return f"{name} (rad/s)"
    if name.startswith("q") or name in ("theta",):
        return f"{name} (rad)"
    return name


def ground_to_world(points: np.ndarray, slope: float) -> np.ndarray:
    """Ground-frame points ``(..., 2)`` to world coordinates (x right, y up)."""
    c, s = np.cos(slope), np.sin(slope)
    return np.stack(
        [c * points[..., 0] - s * points[..., 1], s * points[..., 0] + c * points[..., 1]], -1
    )


def step_origins(walk) -> np.ndarray:
    """Distance along the ground of every step's stance foot from the first step's."""
    lengths = np.array([s.step_length for s in walk.steps], dtype=float)
    return np.concatenate([[0.0], np.cumsum(lengths)])


@dataclass(frozen=True)
class StickFigure:
    """One drawn configuration of a walker, world coordinates (metres), as polylines.

    ``stance`` runs from the stance foot to the hip, ``swing`` from the hip to the swing foot
    and ``torso`` from the hip to the head (``(0, 2)`` without a torso); ``hip`` is the hip
    and ``knees`` the other joints drawn (``(0, 2)`` for the compass gait's straight legs).
    """

    stance: np.ndarray
    swing: np.ndarray
    torso: np.ndarray
    hip: np.ndarray
    knees: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """Every point of the figure, ``(k, 2)`` (for axis limits)."""
        return np.concatenate([self.stance, self.swing, self.torso])


def has_skeleton(model: WalkerModel) -> bool:
    """Whether ``model`` declares a skeleton (knees, torso) to draw."""
    return "skeleton" in getattr(model, "function_names", ())


def skeleton_points(model: WalkerModel, q: np.ndarray, params: dict) -> tuple[np.ndarray, tuple]:
    """Ground-frame points ``(n, k, 2)`` of the configurations ``q`` ``(n, n_q)`` and their
    layout ``(hip_row, torso_end)``: rows ``0..hip_row`` are the stance side, a torso
    (rows ``hip_row..torso_end``, which end at the hip again) follows when ``torso_end`` is
    not ``None``, then the swing side up to the last row.

    Models without a skeleton get the straight-leg figure (stance foot, hip, swing foot).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    hip = np.asarray(model.hip_position(q, **params), dtype=float).reshape(len(q), 2)
    if not has_skeleton(model):
        foot = np.asarray(model.swing_foot(q, **params), dtype=float).reshape(len(q), 2)
        return np.stack([np.zeros_like(hip), hip, foot], axis=1), (1, None)
    pts = np.asarray(model.skeleton(q, **params), dtype=float).reshape(len(q), -1, 2)
    at_hip = np.nonzero(np.all(np.isclose(pts, hip[:, None, :], atol=1e-12), axis=(0, 2)))[0]
    if at_hip.size == 0:
        raise InputError(f"the skeleton of {model.name} does not pass through its hip")
    hip_row = int(at_hip[0])
    later = [int(r) for r in at_hip[1:] if r > hip_row + 1]
    return pts, (hip_row, later[0] if later else None)


def stick_figures(
    model: WalkerModel, q: np.ndarray, params: dict, origin: float = 0.0
) -> list[StickFigure]:
    """The :class:`StickFigure` of each configuration ``q`` ``(n, n_q)`` (or one ``(n_q,)``)
    whose stance foot is ``origin`` metres along the ground; ``params["slope"]`` tilts it."""
    pts, (hip_row, torso_end) = skeleton_points(model, q, params)
    world = ground_to_world(pts + np.array([origin, 0.0]), params.get("slope", 0.0))
    swing_from = hip_row if torso_end is None else torso_end
    empty = np.zeros((0, 2))
    out = []
    for p in world:
        stance, swing = p[: hip_row + 1], p[swing_from:]
        torso = empty if torso_end is None else p[hip_row:torso_end]
        knees = np.concatenate([stance[1:-1], swing[1:-1]])
        out.append(StickFigure(stance, swing, torso, p[hip_row], knees))
    return out


def step_figures(
    model: WalkerModel, step, params, origin: float, idx: np.ndarray | None = None
) -> list[StickFigure]:
    """:func:`stick_figures` of the recorded samples ``idx`` (default all) of ``step``."""
    if step.x is None:
        raise InputError("walker drawings need recorded trajectories (record_trajectory=True)")
    idx = np.arange(len(step.x)) if idx is None else idx
    return stick_figures(model, step.x[idx, : model.n_q], params, origin)
