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

import os
from pathlib import Path

import numpy as np

from ilc.errors import InputError, OutputPathError
from ilc.plots._common import plt, save

DEFAULTS = {
    "gains": ("kp", "kd", "spectral_radius"),
    "walk-gains": ("kp_scale", "kd_scale", "final_rms_state_error"),
}
RESERVED = {"point", "status", "error", "wall_time_s"}


def figure_formats() -> list[str]:
    """The file extensions matplotlib can write a figure as (``png``, ``pdf``, ``svg``...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def figure_path(path, source=None, name: str = "path") -> Path:
    """The file a figure drawn to ``path`` will be: ``path`` itself, or ``path.png`` for a
    name without extension (as matplotlib saves it).

    Raises
    ------
    OutputPathError
        Naming ``name``: an empty path, a folder, an extension matplotlib cannot write, or
        the results file ``source`` itself (never overwritten).
    """
    text = os.fspath(path) if path is not None else ""
    if not text.strip():
        raise OutputPathError(f"{name} must be a non-empty file name")
    out = Path(text).expanduser()
    if text.endswith(("/", os.sep)) or out.is_dir():
        raise OutputPathError(
            f"{name} {text!r} names a folder; give a file name such as {out / 'sweep.png'}"
        )
    ext = out.suffix[1:].lower()
    if not ext:
        out = out.with_name(out.name + ".png")
    elif ext not in figure_formats():
        raise OutputPathError(
            f"{name} {text!r}: a figure cannot be written as .{ext}; "
            f"use one of {', '.join('.' + e for e in figure_formats())}"
        )
    if source is not None and _same_file(out, Path(source)):
        raise OutputPathError(f"{name} {text!r} is the results file itself; choose another name")
    return out


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def _column(rows: list[dict], name: str) -> np.ndarray:
    if not rows or name not in rows[0]:
        known = ", ".join(sorted(rows[0])) if rows else "none"
        raise InputError(f"the results have no column {name!r}; they have: {known}")
    try:
        values = np.array(
            [np.nan if r[name] is None else float(r[name]) for r in rows], dtype=float
        )
    except (TypeError, ValueError):
        shown = next(repr(r[name]) for r in rows if r[name] is not None)[:40]
        raise InputError(
            f"column {name!r} holds values that are not numbers (such as {shown}); "
            "plot a numeric column"
        ) from None
    return values


def default_axes(settings: dict, rows: list[dict]):
    """``(x, y, z)`` column names for a sweep of this kind."""
    kind = settings.get("kind")
    if kind in DEFAULTS:
        return DEFAULTS[kind]
    coords = [k for k in rows[0] if k not in RESERVED and not k.startswith(("gait_", "learning"))]
    coords = [k for k in coords if k not in ("fall_step", "final_rms_state_error", "roughness")]
    coords = coords + [k for k in ("roughness", "point") if k in rows[0] and k not in coords]
    if len(coords) < 2:
        coords = coords + ["point"]
    return coords[0], coords[1], None


def plot_sweep(settings: dict, rows: list[dict], path, x=None, y=None, z=None, source=None):
    """Draw ``rows`` to ``path``; returns the file written (:func:`figure_path`).

    A sweep of one point, or of one value along an axis, is drawn as a scatter plot.

    Raises
    ------
    InputError
        Before drawing: if the file has no rows, lacks a named column or names one that
        does not hold numbers, or ``path`` cannot be written (:func:`figure_path`; ``source``
        is the results file, never overwritten).
    """
    path = figure_path(path, source)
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
