"""The Taylor-linearised model (generated ``linearize()``), simulated beside the nonlinear one.

About the equilibrium ``x*`` (upright for walkers) the swing phase is ``dx/dt = A (x - x*) + B u``;
for piecewise-constant input on a uniform grid its exact solution is the zero-order-hold
recursion ``x_{k+1} - x* = Ad (x_k - x*) + Bd u_k`` with ``[Ad Bd] = expm([[A, B], [0, 0]] dt)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


def zero_order_hold(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation of ``dx/dt = A x + B u`` for ``u`` held over ``dt``.

    Parameters
    ----------
    a : ndarray, shape (n, n)
    b : ndarray, shape (n, m) or (n,)
    dt : float

    Returns
    -------
    ad : ndarray, shape (n, n)
    bd : ndarray, shape (n, m)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    b = b.reshape(a.shape[0], -1)
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a, b
    e = scipy.linalg.expm(block * dt)
    return e[:n, :n], e[:n, n:]


def equilibrium_state(model: WalkerModel, params: dict) -> np.ndarray:
    """``x*`` of ``linearize()``, shape ``(n_x,)``: legs vertical in the world
    (``q1 = -slope``), at rest; zero for a model that is not a walker."""
    x = np.zeros(model.n_x)
    if model.is_walker:
        x[0] = -params.get("slope", 0.0)
    return x


def simulate_linear(
    model: WalkerModel,
    x0,
    dt: float,
    n_steps: int,
    u: np.ndarray | None = None,
    params: dict | None = None,
) -> np.ndarray:
    """States of the linearised model on the grid ``k dt``, ``k = 0..n_steps``.

    Parameters
    ----------
    model : WalkerModel
        Any generated model with ``linearize()``.
    x0 : array_like, shape (n_x,)
    dt : float
        The grid's spacing (s).
    n_steps : int
    u : ndarray, shape (n_u,) or (n_steps, n_u), optional
        The input held over each interval (default zero).
    params : dict, optional
        Model parameters.

    Returns
    -------
    ndarray, shape (n_steps + 1, n_x)
    """
    params = dict(params or {})
    a, b = model.linearize(**params)
    ad, bd = zero_order_hold(a, b, dt)
    x_star = equilibrium_state(model, params)
    us = (
        np.zeros((n_steps, model.n_u))
        if u is None
        else np.broadcast_to(np.asarray(u, float), (n_steps, model.n_u))
    )
    import scipy.signal  # (here: importing it costs half a second, and only this needs it)

    system = (ad, bd, np.eye(model.n_x), np.zeros((model.n_x, model.n_u)), dt)
    _, _, states = scipy.signal.dlsim(
        system, np.vstack([us, us[-1:]]), x0=np.asarray(x0, dtype=float) - x_star
    )
    return states + x_star
