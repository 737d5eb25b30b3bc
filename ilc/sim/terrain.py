"""Rough ground: a reproducible sequence of foothold heights, one per step.

Step ``k`` lands on a foothold ``delta_k`` above the ground line through its stance foot (along
the ground's normal, so on a slope the terrain follows the slope). With ``roughness H`` every
``delta_k`` is drawn uniformly from ``[-H, H]``: the ground changes by at most ``H`` from one
foothold to the next. The walker's dynamics are written about its stance foot, so a step on
rough ground differs from one on flat ground only in where its heel strike happens (the guard
``swing foot height = delta_k``, :func:`ilc.sim.hybrid.simulate_step`).
"""

from __future__ import annotations

import math

import numpy as np

from ilc.core.validation import nonnegative_int
from ilc.errors import InputError


class RoughGround:
    """``terrain(k)``: the foothold height of step ``k`` (m), reproducible from ``seed``.

    Parameters
    ----------
    roughness : float
        ``H >= 0`` (m); ``0`` is flat ground.
    seed : int
        The seed of the sequence (NumPy's ``default_rng``); the same seed gives the same
        heights whatever steps are asked for, in whatever order.
    """

    def __init__(self, roughness: float, seed: int = 0):
        if not (
            isinstance(roughness, (int, float)) and math.isfinite(roughness) and roughness >= 0
        ):
            raise InputError(f"terrain roughness must be a finite number >= 0, got {roughness!r}")
        self.roughness, self.seed = float(roughness), nonnegative_int(seed, "seed")
        self._rng = np.random.default_rng(self.seed)
        self._heights: list[float] = []

    def __call__(self, k: int) -> float:
        k = nonnegative_int(k, "step index")
        while len(self._heights) <= k:  # in order, so any access pattern gives the same value
            self._heights.append(float(self._rng.uniform(-self.roughness, self.roughness)))
        return self._heights[k]

    def heights(self, n: int) -> np.ndarray:
        """The first ``n`` foothold heights, shape ``(n,)``."""
        return np.array([self(k) for k in range(n)])
