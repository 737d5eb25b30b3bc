"""The lifted form of an update law: the matrices ``R``, ``G`` and the anchor ``a`` of

    u(k+1) = R u(k) + G e(k) + a u(1st trial),

and the pieces laws build them from: gain matrices, error stencils, running sums and the
zero-phase filter. The laws themselves are :mod:`ilc.learn.laws`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ilc.errors import InputError


@dataclass(frozen=True)
class LiftedLaw:
    """A law's lifted matrices for one plant and ``M``: ``u(k+1) = R u(k) + G e(k) + a u(1)``.

    Attributes
    ----------
    retain : ndarray, shape (M p, M p)
        ``R``, acting on the stacked inputs ``u(1..M)``.
    gain : ndarray, shape (M p, (M + 1) q)
        ``G``, acting on the stacked errors ``e(1..M+1)``.
    anchor : float
        ``a``, the weight of the first trial's input (the forgetting factor; else 0).
    """

    retain: np.ndarray
    gain: np.ndarray
    anchor: float = 0.0

    def update(self, u: np.ndarray, e: np.ndarray, u_first: np.ndarray | None = None) -> np.ndarray:
        """Next trial's stacked input from this trial's stacked input and errors."""
        out = self.retain @ u + self.gain @ e
        if self.anchor:
            out = out + self.anchor * u_first
        return out


def gain_matrix(value, p: int, q: int, name: str) -> np.ndarray:
    """A learning gain as a ``p x q`` matrix.

    A scalar or a length-``q`` list is accepted for ``p = 1``.
    """
    k = np.asarray(value, dtype=float)
    if k.ndim == 0:
        k = np.full((p, q), float(k)) if (p, q) == (1, 1) else k * np.ones((p, q))
    elif k.ndim == 1 and p == 1:
        k = k[None, :]
    if k.shape != (p, q):
        raise InputError(f"gain {name} must be {p}x{q} (inputs x outputs), got shape {k.shape}")
    if not np.all(np.isfinite(k)):
        raise InputError(f"gain {name} has non-finite entries")
    return k


def stencil(m: int, p: int, q: int, terms: Sequence[tuple[int, np.ndarray]]) -> np.ndarray:
    """``G`` with ``u(i) += K e(i + offset)`` for each ``(offset, K)``.

    Out-of-trial errors are dropped.
    """
    g = np.zeros((m * p, (m + 1) * q))
    for offset, k in terms:
        for i in range(m):
            j = i + offset
            if 0 <= j <= m:
                g[i * p : (i + 1) * p, j * q : (j + 1) * q] += k
    return g


def running_sum(m: int, p: int, q: int, ki: np.ndarray) -> np.ndarray:
    """``G`` with ``u(i) += Ki sum_{j <= i} e(j)``, shape (M p, (M + 1) q); ``ki`` (p, q)."""
    g = np.zeros((m * p, (m + 1) * q))
    for i in range(m):
        for j in range(i + 1):
            g[i * p : (i + 1) * p, j * q : (j + 1) * q] = ki
    return g


def zero_phase_filter_matrix(m: int, kernel: Sequence[float]) -> np.ndarray:
    """Lifted symmetric FIR filter (non-causal, zero phase); rows renormalised at the trial ends."""
    kernel = np.asarray(kernel, dtype=float)
    if kernel.ndim != 1 or kernel.size % 2 == 0 or not np.allclose(kernel, kernel[::-1]):
        raise InputError("a zero-phase Q-filter needs a symmetric kernel of odd length")
    half = kernel.size // 2
    q = np.zeros((m, m))
    for i in range(m):
        for j, w in enumerate(kernel):
            col = i + j - half
            if 0 <= col < m:
                q[i, col] = w
    return q / q.sum(axis=1, keepdims=True)
