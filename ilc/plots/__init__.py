"""Figures as PNG (matplotlib, Agg backend): stick diagrams, phase portraits (per leg and per
joint), comparisons.

Every function takes the data to draw and a path, writes one PNG and returns the path.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from ilc.plots._common import (  # noqa: E402
    DPI,
    finish,
    ground_to_world,
    log_ticks,
    save,
    with_unit,
)
from ilc.plots.joints import joint_phase_portraits  # noqa: E402
from ilc.plots.stick import stick_diagram  # noqa: E402

__all__ = [
    "DPI",
    "ground_to_world",
    "stick_diagram",
    "joint_phase_portraits",
    "leg_phase",
    "phase_portrait",
    "phase_family",
    "compare_trajectories",
    "eigenvalue_map",
    "series",
    "tracking",
    "component_evolution",
    "rate_evolution",
    "heat_map",
    "loglog",
    "phase_xy",
    "finish",
    "save",
]


def leg_phase(walk, n_q: int = 2) -> tuple[np.ndarray, np.ndarray]:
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
    return finish(
        fig, ax, path, title, "leg angle from ground normal (rad)", "leg angular velocity (rad/s)"
    )


def phase_family(walks: Sequence[tuple[str, object]], path, title: str, n_q: int = 2) -> Path:
    """Phase portraits of several walks on one axis (thesis figs 3.9, 3.10)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for label, walk in walks:
        th, om = leg_phase(walk, n_q)
        ax.plot(th, om, "-", lw=1.0, label=label)
    return _finish_phase(fig, ax, path, title)


def compare_trajectories(
    t: np.ndarray, series: dict[str, np.ndarray], names: Sequence[str], path, title: str
) -> Path:
    """One panel per state component, one line per series (thesis fig. 3.8).

    Walker state names get their units (``q1 (rad)``, ``dq1 (rad/s)``).
    """
    n = len(names)
    fig, axes = plt.subplots(n, 1, figsize=(7, 1.9 * n), sharex=True)
    for i, (ax, name) in enumerate(zip(np.atleast_1d(axes), names, strict=True)):
        for (label, x), style in zip(series.items(), ("-", "--", ":", "-."), strict=False):
            ax.plot(t, x[:, i], style, label=label)
        ax.set_ylabel(with_unit(name))
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(loc="best")
    np.atleast_1d(axes)[0].set_title(title)
    np.atleast_1d(axes)[-1].set_xlabel("time in the step t (s)")
    return save(fig, path)


def eigenvalue_map(eigs: np.ndarray, path, title: str, label: str | None = None) -> Path:
    """Eigenvalues in the complex plane with the unit circle."""
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="unit circle")
    ax.plot(np.real(eigs), np.imag(eigs), "x", ms=9, mew=2, label=label or "eigenvalues")
    ax.set_aspect("equal")
    ax.set_xlabel("real part")
    ax.set_ylabel("imaginary part")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)
    return save(fig, path)


def series(
    xs: dict[str, np.ndarray],
    path,
    title: str,
    xlabel: str,
    ylabel: str,
    logy: bool = False,
    marker: str = "",
    styles: dict[str, dict] | None = None,
    integer_x: bool = False,
    start: int = 0,
) -> Path:
    """Plain line plot of named series against their index (``start``, ``start + 1``, ...).

    ``styles`` maps a series label to extra ``plot`` keywords (e.g. a dashed reference drawn
    on top: ``{"ls": "--", "zorder": 5}``); ``integer_x`` ticks the x axis at integers only.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, y in xs.items():
        kw = {"lw": 1.2, **(styles or {}).get(label, {})}
        fmt = () if "ls" in kw or "linestyle" in kw else (marker or "-",)
        ax.plot(np.arange(start, start + len(y)), y, *fmt, label=label, **kw)
    if logy:
        ax.set_yscale("log")
    if integer_x:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    return finish(fig, ax, path, title, xlabel, ylabel)


def tracking(
    history,
    path,
    title: str,
    labels: Sequence[str] | None = None,
    trial: str = "trial",
) -> Path:
    """Last kept trial against the reference: input and every state (thesis figs 4.10-4.11).

    ``labels`` name the input and the states with units (default ``input u``, ``x1``, ...);
    ``trial`` is the word for a trial in the legend (``"swing"`` for the pendulum).
    """
    ref, u, x = history.reference, history.u[-1], history.x[-1]
    first_u, first_x = history.u[0], history.x[0]
    n = ref.x.shape[1]
    labels = list(labels or ["input u"] + [f"x{i + 1}" for i in range(n)])
    fig, axes = plt.subplots(n + 1, 1, figsize=(7, 2.0 * (n + 1)), sharex=True)
    panels = [(labels[0], ref.u[:, 0], first_u[:, 0], u[:, 0])] + [
        (labels[i + 1], ref.x[:-1, i], first_x[:-1, i], x[:-1, i]) for i in range(n)
    ]
    for ax, (label, desired, first, last) in zip(axes, panels, strict=True):
        ax.plot(first, ":", color="tab:orange", label=f"first {trial}")
        ax.plot(last, "-", color="tab:blue", label=f"{trial} {history.trials}")
        ax.plot(desired, "kx", ms=5, zorder=5, label="desired")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel(f"sample i within the {trial}")
    return save(fig, path)


def component_evolution(
    trials: np.ndarray,
    values: np.ndarray,
    indices: Sequence[int],
    path,
    title: str,
    ylabel: str,
    logy: bool = True,
    hlines: dict[str, float] | None = None,
    xlabel: str = "trial k",
) -> Path:
    """Selected components (columns of ``values``) against the trial number.

    ``hlines`` are dashed horizontal lines with a legend entry each.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for i in indices:
        y = np.abs(values[:, i]) if logy else values[:, i]
        ax.plot(trials, y, lw=1.0, label=f"sample i = {i + 1}")
    for label, level in (hlines or {}).items():
        ax.axhline(level, color="k", ls="--", lw=1.0, zorder=5, label=label)
    if logy:
        ax.set_yscale("log")
    return _finish_evolution(fig, ax, path, title, xlabel, ylabel)


def _finish_evolution(fig, ax, path, title, xlabel, ylabel) -> Path:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    log_ticks(ax)
    ax.legend(loc="best", fontsize=7, ncol=2)
    return save(fig, path)


def rate_evolution(
    trials: np.ndarray,
    rates: np.ndarray,
    errors: np.ndarray,
    indices: Sequence[int],
    path,
    title: str,
    level: float,
    level_label: str,
    xlabel: str = "trial k",
    noise: float = 1e-13,
) -> Path:
    """Per-sample convergence rates ``|du(i, k+1)| / |du(i, k)|`` (rows of ``rates``, computed
    from consecutive rows of ``errors``) against the trial number, with the predicted rate
    ``level`` as a dashed line in the legend.

    Rates computed from an error below ``noise`` times the largest error are rounding noise
    and are not drawn; the y axis is clipped to the bulk of the remaining rates, at most
    ``1.5 level`` (the spikes where an error component crosses zero run off the axis).
    """
    a = np.abs(np.asarray(errors, dtype=float))
    floor = noise * np.max(a)
    r = np.array(rates, dtype=float)
    r[(a[:-1] < floor) | (a[1:] < floor)] = np.nan
    fig, ax = plt.subplots(figsize=(6.5, 4))
    shown = []
    for i in indices:
        ax.plot(trials, r[:, i], lw=1.0, label=f"sample i = {i + 1}")
        shown.append(r[:, i])
    ax.axhline(level, color="k", ls="--", lw=1.2, zorder=5, label=level_label)
    vals = np.concatenate(shown) if shown else np.array([])
    vals = vals[np.isfinite(vals)]
    if vals.size:
        lo, hi = np.percentile(vals, [2, 98])
        lo, hi = min(lo, level), max(hi, level)
        pad = max(0.1 * (hi - lo), 0.02 * max(abs(level), 1e-3))
        ax.set_ylim(max(lo - pad, 0.0), min(hi + pad, 1.5 * max(level, 1e-3)))
    drawn = np.nonzero(np.any(np.isfinite(r[:, list(indices)]), axis=1))[0]
    ax.set_xlim(trials[0], trials[drawn[-1]] if drawn.size and drawn[-1] > 0 else trials[-1])
    ylabel = "rate |du(i, k+1)| / |du(i, k)|"
    return _finish_evolution(fig, ax, path, title, xlabel, ylabel)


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
    fig.colorbar(mesh, ax=ax, label="spectral radius of T (clipped at 2)")
    ax.contour(x, y, z, levels=[level], colors="w", linewidths=2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return save(fig, path)


def loglog(
    xs: dict[str, np.ndarray],
    path,
    title: str,
    ylabel: str = "RMS error",
    xlabel: str = "step k",
) -> Path:
    """RMS histories against the step number, both axes logarithmic (thesis figs 6.14, 6.17)."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, y in xs.items():
        ax.loglog(np.arange(1, len(y) + 1), y, label=label, lw=1.2)
    return finish(fig, ax, path, title, xlabel, ylabel)


def phase_xy(x: np.ndarray, y: np.ndarray, path, title: str, xlabel: str, ylabel: str) -> Path:
    """A phase-plane curve ``y`` against ``x``, start and impact marked; saved to ``path``.

    Parameters
    ----------
    x, y : ndarray, shape (N,)
        The coordinates, e.g. a joint angle and its rate over one step.
    path : str or Path
        The figure file.
    title, xlabel, ylabel : str
        The labels.

    Returns
    -------
    Path
        The file written.
    """
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    ax.plot(x, y, "-")
    ax.plot(x[0], y[0], "go", label="start")
    ax.plot(x[-1], y[-1], "rs", label="impact")
    return finish(fig, ax, path, title, xlabel, ylabel)
