"""The reference feedback of walking ILC: per-joint PD, or a periodic LQR for any walker.

The learner's trial input is ``u = u_ff + a K_k (x*(k) - x(k))`` (:mod:`ilc.walker.trials`):
the learned feedforward plus a feedback about the reference, scaled by ``a`` on a schedule
(:func:`ilc.walker.pd_ilc.feedback_fade`). Two gains:

* :func:`joint_pd`: ``K = [Kp B^T, Kd B^T]``, a PD on each actuated joint (``B`` the input
  map), the same at every sample. For the compass gait (``B = I``) this is the chapter-6
  reference feedback ``[Kp I, Kd I]``.
* :func:`periodic_lqr`: one gain per sample from the periodic discrete Riccati equation on the
  reference step's own sample maps ``x(k+1) = A_k x(k) + B_k u(k)`` (the last one through the
  heel strike), iterated around the cycle until it repeats. It weighs every state, so it also
  holds unactuated coordinates (RABBIT's stance leg) and scales with each joint's inertia (a
  kneed walker's light shank, which a PD of a few N m s/rad at ``Ts = 14`` ms makes unstable:
  the discrete loop ``1 - Kd Ts / I`` leaves the unit circle).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError
from ilc.walker.lifted_step import lifted_step
from ilc.walker.reference import WalkerReference

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

FEEDBACK_KINDS = ("pd", "lqr")
DEFAULT_LQR_WEIGHTS = (1.0, 1e-3)  # Q on every state, R on every input, per sample


def joint_pd(model: WalkerModel, kp: float, kd: float, reference: WalkerReference) -> np.ndarray:
    """``[Kp B^T, Kd B^T]`` at the reference's start, shape (n_u, n_x).

    ``kp`` (N m/rad) and ``kd`` (N m s/rad) act on each actuated joint's error ``B^T e_q``.
    """
    b = np.asarray(model.input_matrix(np.asarray(reference.x0)[: model.n_q]), dtype=float)
    return np.hstack([kp * b.T, kd * b.T])


def periodic_lqr(
    model: WalkerModel,
    reference: WalkerReference,
    params: dict | None = None,
    q_weight: float = DEFAULT_LQR_WEIGHTS[0],
    r_weight: float = DEFAULT_LQR_WEIGHTS[1],
    cycles: int = 200,
    tol: float = 1e-10,
) -> np.ndarray:
    """Per-sample gains ``K_k`` minimising ``sum_k |dx(k)|^2_Q + |du(k)|^2_R`` around the cycle.

    Parameters
    ----------
    model
        A walker with inputs.
    reference : WalkerReference
        ``M`` samples; its open-loop sample maps come from :func:`lifted_step`.
    params : dict, optional
        Model parameters (flat ground unless a slope is given).
    q_weight, r_weight : float
        ``Q = q_weight I`` (``n_x``) and ``R = r_weight I`` (``n_u``).
    cycles : int
        Most sweeps of the backward Riccati recursion around the cycle.
    tol : float
        Converged when the cost-to-go at the step's start changes by less than ``tol``
        (relative) over one cycle.

    Returns
    -------
    ndarray, shape (M, n_u, n_x)
        ``K_k``; the feedback is ``u_fb(k) = K_k (x*(k) - x(k))``.

    Raises
    ------
    InputError
        If the weights are not positive, or the recursion does not settle (the reference is
        not stabilisable from these inputs).
    """
    if not (q_weight > 0 and r_weight > 0):
        raise InputError(f"LQR weights must be positive, got Q {q_weight:g}, R {r_weight:g}")
    step = lifted_step(model, reference, params)
    a_k, b_k = step.local_a, step.local_b
    m, n, p = len(a_k), model.n_x, model.n_u
    q, r = q_weight * np.eye(n), r_weight * np.eye(p)
    cost = q.copy()  # cost-to-go at the next step's start
    gains = np.zeros((m, p, n))
    start = None
    for _ in range(cycles):
        for k in range(m - 1, -1, -1):
            a, b = a_k[k], b_k[k]
            pb = cost @ b
            gains[k] = np.linalg.solve(r + b.T @ pb, pb.T @ a)
            cost = q + a.T @ cost @ (a - b @ gains[k])
            cost = 0.5 * (cost + cost.T)
        if not np.all(np.isfinite(cost)):
            break
        if start is not None and np.linalg.norm(cost - start) <= tol * np.linalg.norm(cost):
            return gains
        start = cost.copy()
    raise InputError(
        "the periodic LQR recursion did not settle: the reference gait is not stabilisable "
        "by its inputs sample by sample; give --feedback-gains KP,KD instead"
    )
