"""Figures as PNG (matplotlib, Agg backend): stick diagrams, phase portraits, comparisons.

Every function takes the data to draw and a path, writes one PNG and returns the path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ilc.errors import InputError, OutputPathError  # noqa: E402

DPI = 110


def _save(fig, path) -> Path:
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


def _finish(fig, ax, path, title: str, xlabel: str, ylabel: str, legend: bool = True) -> Path:
    """Labels, grid and legend, then save: the common tail of the line plots."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    if legend:
        ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def ground_to_world(points: np.ndarray, slope: float) -> np.ndarray:
    """Ground-frame points ``(..., 2)`` to world coordinates (x right, y up)."""
    c, s = np.cos(slope), np.sin(slope)
    return np.stack(
        [c * points[..., 0] - s * points[..., 1], s * points[..., 0] + c * points[..., 1]], -1
    )


def stick_diagram(model, walk, params: Dict, path, title: str, snapshots_per_step: int = 6) -> Path:
    """Snapshots of every recorded step.

    Stance leg solid, swing leg dotted (thesis figs 3.3, 3.6).
    """
    slope = params.get("slope", 0.0)
    fig, ax = plt.subplots(figsize=(11, 3.2))
    origin = 0.0
    colours = plt.cm.viridis(np.linspace(0, 0.9, max(len(walk.steps), 1)))
    for step, colour in zip(walk.steps, colours):
        if step.x is None:
            raise InputError("stick diagrams need recorded trajectories (record_trajectory=True)")
        idx = np.unique(np.linspace(0, len(step.x) - 1, snapshots_per_step).astype(int))
        q = step.x[idx, : model.n_q]
        hip = model.hip_position(q, **params)
        foot = model.swing_foot(q, **params)
        stance = np.zeros_like(hip)
        off = np.array([origin, 0.0])
        for h, f, st in zip(
            ground_to_world(hip + off, slope),
            ground_to_world(foot + off, slope),
            ground_to_world(stance + off, slope),
        ):
            ax.plot([st[0], h[0]], [st[1], h[1]], "-", color=colour, lw=1.6)
            ax.plot([h[0], f[0]], [h[1], f[1]], ":", color=colour, lw=1.4)
            ax.plot(h[0], h[1], "o", color=colour, ms=4)
        origin += step.step_length
    ends = ground_to_world(np.array([[-0.5, 0.0], [origin + 0.5, 0.0]]), slope)
    ax.plot(ends[:, 0], ends[:, 1], "k-", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    return _save(fig, path)


def leg_phase(walk, n_q: int = 2) -> Tuple[np.ndarray, np.ndarray]:
    """Absolute angle and rate of the leg that is the stance leg in step 0, across all steps.

    It is the stance leg (``q1``) in even steps and the swing leg (``q1 + q2``) in odd steps;
    the velocity jumps at impacts appear as vertical segments.
    """
    angles, rates = [], []
    for step in walk.steps:
        x = step.x if step.x is not None else np.array([step.x_start, step.x_pre])
        q, dq = x[:, :n_q], x[:, n_q:]
        if step.index % 2 == 0:
            angles.append(q[:, 0])
            rates.append(dq[:, 0])
        else:
            angles.append(q[:, 0] + q[:, 1])
            rates.append(dq[:, 0] + dq[:, 1])
    return np.concatenate(angles), np.concatenate(rates)


def phase_portrait(walk, path, title: str, n_q: int = 2) -> Path:
    """Phase portrait of one leg over all steps (thesis figs 3.4, 3.7)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    th, om = leg_phase(walk, n_q)
    ax.plot(th, om, "-", lw=1.0)
    ax.plot(th[0], om[0], "go", label="start")
    ax.plot(th[-1], om[-1], "rs", label="end")
    return _finish_phase(fig, ax, path, title)


def _finish_phase(fig, ax, path, title):
    return _finish(
        fig, ax, path, title, "leg angle from ground normal (rad)", "leg angular velocity (rad/s)"
    )


def phase_family(walks: Sequence[Tuple[str, object]], path, title: str, n_q: int = 2) -> Path:
    """Phase portraits of several walks on one axis (thesis figs 3.9, 3.10)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for label, walk in walks:
        th, om = leg_phase(walk, n_q)
        ax.plot(th, om, "-", lw=1.0, label=label)
    return _finish_phase(fig, ax, path, title)


def compare_trajectories(
    t: np.ndarray, series: Dict[str, np.ndarray], names: Sequence[str], path, title: str
) -> Path:
    """One panel per state component, one line per series (thesis fig. 3.8)."""
    n = len(names)
    fig, axes = plt.subplots(n, 1, figsize=(7, 1.9 * n), sharex=True)
    for i, (ax, name) in enumerate(zip(np.atleast_1d(axes), names)):
        for (label, x), style in zip(series.items(), ("-", "--", ":", "-.")):
            ax.plot(t, x[:, i], style, label=label)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(loc="best")
    np.atleast_1d(axes)[0].set_title(title)
    np.atleast_1d(axes)[-1].set_xlabel("t (s)")
    return _save(fig, path)


def eigenvalue_map(eigs: np.ndarray, path, title: str, label: Optional[str] = None) -> Path:
    """Eigenvalues in the complex plane with the unit circle."""
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="unit circle")
    ax.plot(np.real(eigs), np.imag(eigs), "x", ms=9, mew=2, label=label or "eigenvalues")
    ax.set_aspect("equal")
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(title)
    return _save(fig, path)


def series(
    xs: Dict[str, np.ndarray],
    path,
    title: str,
    xlabel: str,
    ylabel: str,
    logy: bool = False,
    marker: str = "",
) -> Path:
    """Plain line plot of named series against their index."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, y in xs.items():
        ax.plot(np.arange(len(y)), y, marker or "-", label=label, lw=1.2)
    if logy:
        ax.set_yscale("log")
    return _finish(fig, ax, path, title, xlabel, ylabel)


def tracking(history, path, title: str) -> Path:
    """Last kept trial against the reference: input and every state (thesis figs 4.10-4.11)."""
    ref, u, x = history.reference, history.u[-1], history.x[-1]
    first_u, first_x = history.u[0], history.x[0]
    n = ref.x.shape[1]
    fig, axes = plt.subplots(n + 1, 1, figsize=(7, 2.0 * (n + 1)), sharex=True)
    panels = [("input", ref.u[:, 0], first_u[:, 0], u[:, 0])] + [
        (f"state {i + 1}", ref.x[:-1, i], first_x[:-1, i], x[:-1, i]) for i in range(n)
    ]
    for ax, (label, desired, first, last) in zip(axes, panels):
        ax.plot(desired, "kx", label="desired")
        ax.plot(first, ":", label="first trial")
        ax.plot(last, "-", label=f"trial {history.trials}")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("sample i")
    return _save(fig, path)


def component_evolution(
    trials: np.ndarray,
    values: np.ndarray,
    indices: Sequence[int],
    path,
    title: str,
    ylabel: str,
    logy: bool = True,
    hlines: Optional[Dict[str, float]] = None,
) -> Path:
    """Selected components (columns of ``values``) against the trial number."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for i in indices:
        y = np.abs(values[:, i]) if logy else values[:, i]
        ax.plot(trials, y, lw=1.0, label=f"i = {i + 1}")
    for label, level in (hlines or {}).items():
        ax.axhline(level, color="k", ls="--", lw=0.8)
        ax.text(trials[0], level, f" {label}", va="bottom", fontsize=8)
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel("trial k")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=7, ncol=2)
    return _save(fig, path)


def heat_map(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    path,
    title: str,
    xlabel: str,
    ylabel: str,
    level: float = 1.0,
) -> Path:
    """``z`` over the grid with the ``level`` contour marked (thesis fig. 5.21)."""
    fig, ax = plt.subplots(figsize=(6, 4.8))
    mesh = ax.pcolormesh(x, y, np.minimum(z, 2.0), shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="spectral radius (clipped at 2)")
    ax.contour(x, y, z, levels=[level], colors="w", linewidths=2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return _save(fig, path)


def loglog(xs: Dict[str, np.ndarray], path, title: str) -> Path:
    """RMS histories against the step number, both axes logarithmic (thesis figs 6.14, 6.17)."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, y in xs.items():
        ax.loglog(np.arange(1, len(y) + 1), y, label=label, lw=1.2)
    return _finish(fig, ax, path, title, "step k", "RMS error")


def phase_xy(x: np.ndarray, y: np.ndarray, path, title: str, xlabel: str, ylabel: str) -> Path:
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    ax.plot(x, y, "-")
    ax.plot(x[0], y[0], "go", label="start")
    ax.plot(x[-1], y[-1], "rs", label="impact")
    return _finish(fig, ax, path, title, xlabel, ylabel)
