"""Shared pieces of the figures: saving, labels, sane log ticks, walker geometry."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator  # noqa: E402

from ilc.errors import InputError, OutputPathError  # noqa: E402

DPI = 110
STANCE_COLOUR = "tab:blue"  # the stance leg, solid, in stick diagrams and animations
SWING_COLOUR = "tab:red"  # the swing leg, dotted (dashed in animations)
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


def step_positions(
    model, step, params, origin: float, idx: Optional[np.ndarray] = None
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World positions ``(stance foot, hip, swing foot)``, each ``(n, 2)``, of the recorded
    samples ``idx`` (default all) of ``step``, whose stance foot is ``origin`` metres along the
    ground from the first step's."""
    if step.x is None:
        raise InputError("walker drawings need recorded trajectories (record_trajectory=True)")
    idx = np.arange(len(step.x)) if idx is None else idx
    q = step.x[idx, : model.n_q]
    slope = params.get("slope", 0.0)
    off = np.array([origin, 0.0])
    hip = model.hip_position(q, **params) + off
    foot = model.swing_foot(q, **params) + off
    stance = np.zeros_like(hip) + off
    return (
        ground_to_world(stance, slope),
        ground_to_world(hip, slope),
        ground_to_world(foot, slope),
    )


def step_origins(walk) -> np.ndarray:
    """Distance along the ground of every step's stance foot from the first step's."""
    lengths = np.array([s.step_length for s in walk.steps], dtype=float)
    return np.concatenate([[0.0], np.cumsum(lengths)])
