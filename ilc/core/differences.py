"""Central finite differences: the independent check that experiments put beside AD Jacobians."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def central_differences(f: Callable, x, eps: float = 1e-6) -> np.ndarray:
    """``df/dx`` at ``x`` by central differences of step ``eps``.

    Parameters
    ----------
    f : callable
        ``f(x)`` for ``x`` of shape ``(n,)``, returning shape ``(m,)``.
    x : array_like, shape (n,)

    Returns
    -------
    ndarray, shape (m, n)
    """
    x = np.asarray(x, dtype=float)
    cols = [
        (np.atleast_1d(f(x + e)) - np.atleast_1d(f(x - e))) / (2 * eps)
        for e in eps * np.eye(x.size)
    ]
    return np.array(cols).T
