"""How rough a ground a gait survives: walks over rough ground and the roughness limit.

A *gait* here is a way of walking a given number of steps on :class:`~ilc.sim.terrain.
RoughGround` of roughness ``H`` (m) and seed ``S``: the passive gait down its slope, a learned
gait's torques replayed open loop, or a learned gait that goes on learning while it walks.
Each walk is judged by whether it falls and by its RMS state error: the RMS over the steps
walked of the post-impact state's distance from the gait's own periodic start state ``x*``,
so every gait is measured the same way. :func:`roughness_limit` bisects over ``H`` for the
largest roughness the gait walks without a fall (for one seed).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError
from ilc.sim.hybrid import walk
from ilc.sim.terrain import RoughGround

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


@dataclass
class RoughWalk:
    """One walk over rough ground.

    Attributes
    ----------
    roughness : float
        ``H`` (m).
    seed : int
    steps : int
        Steps asked for.
    steps_completed : int
    fell : bool
    rms_state_error : float
        RMS over the completed steps of ``x_post - x*`` (all states).
    """

    roughness: float
    seed: int
    steps: int
    steps_completed: int
    fell: bool
    rms_state_error: float

    def to_json(self) -> dict:
        """The walk as a JSON-ready dict."""
        return asdict(self)


def rms_from(post_states: np.ndarray, x_star: np.ndarray) -> float:
    """RMS of ``post_states - x_star`` over every step and state (``nan`` for no step).

    ``post_states``: shape (S, n_x); ``x_star``: shape (n_x,).
    """
    post_states = np.asarray(post_states, dtype=float)
    if not len(post_states):
        return math.nan
    return float(np.sqrt(np.mean((post_states - np.asarray(x_star)) ** 2)))


def replay_gait(
    model: WalkerModel, x_star, step_input, params: dict
) -> Callable[[float, int, int], RoughWalk]:
    """A gait that replays one step input every step (the passive gait: ``step_input=None``).

    Returns ``walk_on(H, seed, steps) -> RoughWalk``; the walk starts at ``x_star``.
    """

    def walk_on(roughness: float, seed: int, steps: int) -> RoughWalk:
        terrain = RoughGround(roughness, seed) if roughness else None
        res = walk(model, np.asarray(x_star), steps, step_input, params, terrain=terrain)
        posts = res.post_impact_states()
        return RoughWalk(
            roughness, seed, steps, res.steps_completed, res.fell, rms_from(posts, x_star)
        )

    return walk_on


def learning_gait(
    model: WalkerModel, reference, u_start, law, params: dict, feedback=None, fb_matrix=None
) -> Callable[[float, int, int], RoughWalk]:
    """A gait that keeps learning (:func:`ilc.walker.pd_ilc.pd_ilc`) as it walks, from the
    torques ``u_start`` (shape (M, n_u)) and the reference's start state."""
    from ilc.walker.pd_ilc import pd_ilc

    def walk_on(roughness: float, seed: int, steps: int) -> RoughWalk:
        terrain = RoughGround(roughness, seed) if roughness else None
        run = pd_ilc(
            model,
            reference,
            steps,
            None,
            None,
            dict(params, slope=0.0),
            u_init=u_start,
            law=law,
            feedback=feedback,
            fb_matrix=fb_matrix,
            terrain=terrain,
        )
        posts = run.x0[1:]  # each step's post-impact state starts the next
        return RoughWalk(
            roughness,
            seed,
            steps,
            run.steps_completed,
            run.fell or run.diverged,
            rms_from(posts, reference.x0),
        )

    return walk_on


def roughness_limit(
    walk_on: Callable[[float, int, int], RoughWalk],
    steps: int,
    seed: int = 0,
    high: float = 0.05,
    resolution: float = 2.5e-4,
    log: Callable[[RoughWalk], None] | None = None,
) -> float:
    """The largest ``H`` in ``[0, high]`` on which the gait walks ``steps`` steps without a
    fall, by bisection to ``resolution`` (m).

    Bisection assumes that a gait which survives ``H`` survives any smaller roughness; for one
    seed the heights scale with ``H`` (the same draws), which makes this nearly so.

    Returns
    -------
    float
        0 if the gait falls even on flat ground; ``high`` if it survives ``high``.
    """
    if not (high > 0 and resolution > 0):
        raise InputError("roughness_limit needs high > 0 and resolution > 0")

    def survives(h):
        out = walk_on(h, seed, steps)
        if log:
            log(out)
        return not out.fell

    if not survives(0.0):
        return 0.0
    if survives(high):
        return high
    lo, hi = 0.0, high
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if survives(mid) else (lo, mid)
    return lo


def roughness_curve(
    walk_on: Callable[[float, int, int], RoughWalk],
    roughness: list[float],
    steps: int,
    seed: int = 0,
) -> list[RoughWalk]:
    """The gait's walks over each ``H`` of ``roughness`` (m), for the error-vs-roughness
    curve."""
    return [walk_on(float(h), seed, steps) for h in roughness]
