"""Figures of sweep results (``ilc plot-sweep``): heat maps of grids, scatter plots otherwise.

``rows`` are a results file's rows (one dict per point). A full grid over ``x`` and ``y``
becomes a heat map of ``z``; anything else (Monte Carlo points) a scatter plot coloured by
``z``. The defaults by kind say what a reader looks for:

- ``gains``: the spectral radius over ``(kp, kd)``, the contour 1 marked (thesis fig. 5.21);
- ``walk-gains``: the final RMS state error over the gain scalings (log colour), the falls
  crossed out, and ringed where the linear prediction and the outcome disagree (predicted
  to converge, ``learning_spectral_radius < 1``, but fell or diverged; or predicted to
  diverge but converged);
- ``uncertainty``: the first two varied parameters, coloured by whether the robot kept its
  gait and walked every step while learning.
"""

from __future__ import annotations

import numpy as np

from ilc.errors import InputError
from ilc.plots._common import plt, save

DEFAULTS = {
    "gains": ("kp", "kd", "spectral_radius"),
    "walk-gains": ("kp_scale", "kd_scale", "final_rms_state_error"),
}
RESERVED = {"point", "status", "error", "wall_time_s"}


def _column(rows: list[dict], name: str) -> np.ndarray:
    if not rows or name not in rows[0]:
        known = ", ".join(sorted(rows[0])) if rows else "none"
        raise InputError(f"the results have no column {name!r}; they have: {known}")
    return np.array([np.nan if r[name] is None else float(r[name]) for r in rows])


def default_axes(settings: dict, rows: list[dict]):
    """``(x, y, z)`` column names for a sweep of this kind."""
    kind = settings.get("kind")
    if kind in DEFAULTS:
        return DEFAULTS[kind]
    coords = [k for k in rows[0] if k not in RESERVED and not k.startswith(("gait_", "learning"))]
    coords = [k for k in coords if k not in ("fall_step", "final_rms_state_error", "roughness")]
    if len(coords) < 2:
        coords = coords + ["roughness"]
    return coords[0], coords[1], None


def plot_sweep(settings: dict, rows: list[dict], path, x=None, y=None, z=None):
    """Draw ``rows`` to ``path``; returns the path.

    Raises
    ------
    InputError
        If the file has no rows or lacks a named column.
    """
    if not rows:
        raise InputError("the results file holds no points yet")
    dx, dy, dz = default_axes(settings, rows)
    x, y, z = x or dx, y or dy, z or dz
    xs, ys = _column(rows, x), _column(rows, y)
    kind = settings.get("kind", "sweep")
    fig, ax = plt.subplots(figsize=(6.4, 5))
    ux, uy = np.unique(xs), np.unique(ys)
    if z is None:
        _outcome_scatter(ax, rows, xs, ys)
    elif len(ux) * len(uy) == len(rows) and len(ux) > 1 and len(uy) > 1:
        _heat(ax, fig, rows, xs, ys, ux, uy, z, kind)
    else:
        zs = _column(rows, z)
        sc = ax.scatter(xs, ys, c=zs, cmap="viridis", s=25)
        fig.colorbar(sc, ax=ax, label=z)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(f"ilc sweep {kind}: {len(rows)} points")
    return save(fig, path)


def _heat(ax, fig, rows, xs, ys, ux, uy, z, kind):
    zs = _column(rows, z)
    grid = np.full((len(uy), len(ux)), np.nan)
    ix, iy = np.searchsorted(ux, xs), np.searchsorted(uy, ys)
    grid[iy, ix] = zs
    log = kind == "walk-gains" or (np.nanmin(zs) > 0 and np.nanmax(zs) / np.nanmin(zs) > 1e3)
    shown = np.log10(np.maximum(grid, 1e-300)) if log else np.minimum(grid, 2.0)
    mesh = ax.pcolormesh(ux, uy, shown, shading="auto", cmap="viridis")
    label = f"log10 {z}" if log else (f"{z} (clipped at 2)" if z == "spectral_radius" else z)
    fig.colorbar(mesh, ax=ax, label=label)
    if z == "spectral_radius" and np.nanmin(grid) < 1 < np.nanmax(grid):
        ax.contour(ux, uy, grid, levels=[1.0], colors="w", linewidths=2)
    if kind == "walk-gains":
        fell = np.array([bool(r.get("fell")) for r in rows])
        ax.scatter(xs[fell], ys[fell], marker="x", c="r", s=40, label="fell")
        predicted = _column(rows, "learning_spectral_radius") < 1.0
        converged = np.array([bool(r.get("converged")) for r in rows])
        failed = np.array([r.get("status") in ("fell", "diverged") for r in rows])
        odd = (predicted & failed) | (~predicted & converged)
        ax.scatter(
            xs[odd],
            ys[odd],
            facecolors="none",
            edgecolors="w",
            s=90,
            label="linear prediction disagrees",
        )
        if fell.any() or odd.any():
            ax.legend(loc="upper right", fontsize=8)


def _outcome_scatter(ax, rows, xs, ys):
    ok = np.array([r.get("status") == "ok" for r in rows])
    gait = np.array([bool(r.get("gait_exists", True)) for r in rows])
    groups = (
        (ok, "tab:green", "o", "passive gait kept; walks while learning"),
        (gait & ~ok, "tab:orange", "s", "passive gait kept; falls while learning"),
        (~gait, "tab:red", "x", "no passive gait"),
    )
    for mask, colour, marker, label in groups:
        if mask.any():
            ax.scatter(xs[mask], ys[mask], c=colour, marker=marker, s=25, label=label)
    ax.legend(loc="best", fontsize=8)
