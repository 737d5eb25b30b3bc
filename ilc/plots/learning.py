"""Figures of learning to walk: convergence against the predicted rate, the feedback's share,
and the state error against the roughness of the ground."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ilc.plots._common import finish, plt


def convergence_with_rates(
    runs: dict[str, np.ndarray],
    predicted: dict[str, float],
    path,
    title: str,
    anchor: int = 10,
) -> object:
    """RMS state error per step (log) of each run, with its predicted rate as a dashed line
    ``rms[anchor] * rate^(k - anchor)`` in the same colour.

    Parameters
    ----------
    runs : dict of str to ndarray, shape (S,)
        The RMS state error of each run, by label.
    predicted : dict of str to float
        The predicted per-step rate of each run (the learning operator's spectral radius).
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, rms in runs.items():
        rms = np.asarray(rms, dtype=float)
        (line,) = ax.plot(np.arange(len(rms)), rms, lw=1.3, label=label)
        rate = predicted.get(label)
        if rate is not None and len(rms) > anchor:
            k = np.arange(anchor, len(rms))
            ax.plot(
                k,
                rms[anchor] * rate ** (k - anchor),
                ls="--",
                lw=1.0,
                color=line.get_color(),
                label=f"predicted rate {rate:.3f}",
            )
    floor = min(float(np.nanmin(np.asarray(r)[np.asarray(r) > 0])) for r in runs.values())
    top = max(float(np.nanmax(np.asarray(r))) for r in runs.values())
    ax.set_yscale("log")
    ax.set_ylim(bottom=max(floor / 3, 1e-16), top=3 * top)
    return finish(fig, ax, path, title, "step k", "RMS state error")


def feedback_share(runs: dict[str, dict[str, np.ndarray]], path, title: str) -> object:
    """Per step: the feedback's share of the torque ``|u_fb| / |u|`` (log), for each run.

    ``runs`` maps a label to ``{"feedback_square": (S,), "torque_square": (S,)}``.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, run in runs.items():
        fb, total = np.asarray(run["feedback_square"]), np.asarray(run["torque_square"])
        share = np.sqrt(np.divide(fb, total, out=np.zeros_like(fb), where=total > 0))
        share[share <= 0] = np.nan  # no feedback at all: nothing to draw on a log axis
        ax.plot(np.arange(len(share)), share, lw=1.3, label=label)
    ax.set_yscale("log")
    return finish(fig, ax, path, title, "step k", "RMS feedback torque / RMS torque")


def roughness_curves(
    curves: dict[str, Sequence[object]],
    limits: dict[str, float],
    path,
    title: str,
    nominal: float | None = None,
) -> object:
    """RMS state error against the ground's roughness ``H`` for each gait; a fall is an open
    marker at the roughness where it happened, and each gait's bisected limit a dotted line.

    ``curves`` maps a gait to its :class:`~ilc.walker.roughness.RoughWalk` list.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, walks in curves.items():
        h = np.array([1e3 * w.roughness for w in walks])
        err = np.array([w.rms_state_error for w in walks])
        fell = np.array([w.fell for w in walks])
        (line,) = ax.plot(h[~fell], err[~fell], "o-", ms=4, lw=1.2, label=label)
        if fell.any():
            ax.plot(h[fell], err[fell], "o", mfc="none", color=line.get_color(), ms=7)
        if label in limits:
            ax.axvline(1e3 * limits[label], color=line.get_color(), ls=":", lw=1.2)
    if nominal is not None:
        ax.axvline(1e3 * nominal, color="k", ls="--", lw=0.8)
    ax.set_yscale("log")
    return finish(
        fig,
        ax,
        path,
        title,
        "roughness H (mm): each foothold within +-H of the last",
        "RMS post-impact state error",
    )


def torque_profiles(names, sample_time: float, profiles: dict[str, np.ndarray], path, title: str):
    """Each input's torque samples within the step, one panel per input, as staircases.

    ``profiles`` maps a label (``"first step"``, ``"reference u*"`` ...) to samples of shape
    (M, n_u), held for ``sample_time`` each.
    """
    from ilc.plots._common import save

    n_u = len(names)
    fig, axes = plt.subplots(n_u, 1, figsize=(6.5, 1.9 * n_u + 0.6), sharex=True, squeeze=False)
    for j, ax in enumerate(axes[:, 0]):
        for label, u in profiles.items():
            u = np.asarray(u, dtype=float)
            t = sample_time * np.arange(len(u) + 1)
            ax.stairs(u[:, j], t, label=label, lw=1.3, baseline=None)
        ax.set_ylabel(f"{names[j]} (N m)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(title)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time within the step (s)")
    return save(fig, path)
