"""The linearised learning loop of the whole-step PD-ILC, and gains designed on it.

One learning step maps ``[x0, U]`` (post-impact state, ``M`` torque samples) to
``[x0', U']``; its Jacobian at the reference (:func:`learning_operator`) predicts the per-step
convergence rate near the reference (its spectral radius) and is what :func:`design_gains`
minimises over a range of masses.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.spectra import spectral_radius
from ilc.learn.laws import LiftedLaw, PDModified, UpdateLaw
from ilc.walker.lifted_step import lifted_step
from ilc.walker.reference import WalkerReference
from ilc.walker.trials import dims
from ilc.walker.walker_law import WalkerLaw

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

THESIS_KP_PD = np.array([[0.1, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0]])  # section 6.3
THESIS_KD_PD = np.ones((2, 4))  # section 6.3


def learning_operator(
    model: WalkerModel,
    reference: WalkerReference,
    kp=None,
    kd=None,
    params: dict | None = None,
    law: UpdateLaw | None = None,
    feedback_gain: float = 0.0,
    k_fb: np.ndarray | None = None,
) -> np.ndarray:
    """Jacobian of one learning step ``[x0, U] -> [x0', U']`` at the reference, any walker.

    ``x0' = P(x0, U)`` (the post-impact state, through every phase and event) and
    ``U' = R U + G (X* - X(x0, U))``, the lifted law (default eq. 6.4, ``PDModified(kp, kd)``)
    on the sample states; all sensitivities come from :func:`ilc.walker.lifted_step.lifted_step`
    (the closed loop's when ``feedback_gain`` is non-zero).

    Parameters
    ----------
    model
        A walker (``n_x`` states, ``n_u`` inputs).
    reference : WalkerReference
        ``M`` samples.
    kp, kd : ndarray, shape (n_u, n_x), optional
        The gains of eq. 6.4 (when no ``law`` is given).
    params : dict, optional
        Model parameters (the slope is set to 0 unless given).
    law : ilc.learn.laws.UpdateLaw, optional
        Any law of the lifted family, applied as walk-learn applies it
        (:class:`ilc.walker.walker_law.WalkerLaw`: ``NormOptimal`` on the trial's lifted plant,
        with the next start state compensated).
    feedback_gain : float
        The reference feedback's scale.
    k_fb : ndarray, shape (n_u, n_x), optional
        The reference feedback's gain.

    Returns
    -------
    ndarray, shape (n_x + M n_u, n_x + M n_u)
        The operator on ``[x0; U]``, samples of ``U`` interleaved by input; its spectral
        radius predicts the per-step convergence rate.

    Raises
    ------
    WalkerFell
        If the reference step falls under these parameters.
    InputError
        If a gain has the wrong shape, or a parameter is invalid.
    """
    law = law if law is not None else PDModified(kp, kd)
    step = lifted_step(model, reference, params, feedback_gain, k_fb)
    return WalkerLaw(law, step).operator()


def operator_parts(model: WalkerModel, reference: WalkerReference, params: dict | None = None):
    """The gain-independent pieces of :func:`learning_operator` for a one-phase walker, as
    chapter 6's gain design (:func:`design_gains`) uses them.

    The post-impact responses come from the step of the model ``params`` describe; the sample
    states' responses are chained along the *nominal* reference's samples ``x*(k)`` (for
    the nominal model this equals :func:`ilc.walker.lifted_step.lifted_step` bit for bit; for
    a mass variant it is the thesis-reproducing design choice).

    Returns
    -------
    top : ndarray, shape (n_x, n_x + M n_u)
        ``[P_x, P_u]``, the post-impact state's sensitivities to ``x0`` and ``U``.
    s_x : ndarray, shape ((M + 1) n_x, n_x)
        The sample states' sensitivities to ``x0``.
    s_u : ndarray, shape ((M + 1) n_x, M n_u)
        The sample states' sensitivities to ``U``.
    """
    params = dict(params or {}, slope=0.0)
    m, ts = reference.samples, reference.sample_time
    n, p = model.n_x, model.n_u
    top = lifted_step(model, reference, params).post
    nsub = max(1, int(math.ceil(ts / 1e-3 - 1e-9)))
    s_x = np.zeros(((m + 1) * n, n))
    s_u = np.zeros(((m + 1) * n, m * p))
    phi, gam = np.eye(n), np.zeros((n, m * p))
    s_x[:n] = phi
    for k in range(m):
        _, a, b = model.rollout_sens(reference.x[k], reference.u[k], ts / nsub, nsub, **params)
        phi, gam = a @ phi, a @ gam
        gam[:, k * p : (k + 1) * p] += b
        s_x[(k + 1) * n : (k + 2) * n], s_u[(k + 1) * n : (k + 2) * n] = phi, gam
    return top, s_x, s_u


def assemble(step, lifted: LiftedLaw) -> np.ndarray:
    """The learning operator ``[[P_x, P_u], [-G S_x, R - G S_u]]`` of a lifted step (or its
    :func:`operator_parts`) under a lifted law."""
    top, s_x, s_u = (step.post, step.s_x, step.s_u) if hasattr(step, "post") else step
    return np.vstack([top, np.hstack([-lifted.gain @ s_x, lifted.retain - lifted.gain @ s_u])])


def _assemble(parts, g):
    """The operator of eq. 6.4's lifted gain ``g`` (shape (M n_u, (M + 1) n_x)), ``R = I``."""
    return assemble(parts, LiftedLaw(np.eye(parts[2].shape[1]), g))


def input_block_radii(op: np.ndarray, n_x: int, p: int) -> list[float]:
    """Spectral radius of the input-error block restricted to each input's samples.

    Parameters
    ----------
    op : ndarray, shape (n_x + M p, n_x + M p)
        A learning operator (:func:`learning_operator`).
    n_x : int
        States (the leading rows and columns, left out).
    p : int
        Inputs, interleaved per sample.

    Returns
    -------
    list of float, length p
        One radius per input (for the compass gait: ankle, hip).
    """
    block = op[n_x:, n_x:]
    out = []
    for j in range(p):
        idx = np.arange(j, block.shape[0], p)
        out.append(spectral_radius(block[np.ix_(idx, idx)]))
    return out


def design_gains(
    model: WalkerModel,
    reference: WalkerReference,
    params: dict | None = None,
    mass_margin: float = 0.15,
    start=(THESIS_KP_PD, THESIS_KD_PD),
    iterations: int = 4000,
):
    """PD-ILC gains minimising the learning operator's worst spectral radius over mass errors.

    The gains minimise the worst spectral radius of the learning operator over the nominal
    model and the models with both masses ``(1 +- mass_margin)`` (the robustness margin).
    Nelder-Mead over the 16 entries of ``Kp`` and ``Kd``, started from the ``start`` gains
    (default: section 6.3's) scaled by 0.1.

    Parameters
    ----------
    model
        The compass gait (``n_x = 4``, ``n_u = 2``).
    reference : WalkerReference
        ``M`` samples.
    params : dict, optional
        The nominal model parameters.
    mass_margin : float
        The relative mass error the gains must tolerate.
    start : (ndarray, ndarray), shapes (2, 4) and (2, 4)
        ``(kp, kd)`` to start from (scaled by 0.1).
    iterations : int
        The optimiser's iteration and evaluation limit.

    Returns
    -------
    kp, kd : ndarray, shape (2, 4)
    worst_radius : float
        The largest spectral radius over the three models.
    nominal_radius : float
        The nominal model's spectral radius.

    Raises
    ------
    WalkerFell
        If the reference step falls for one of the models.
    InputError
        If a parameter is invalid.
    """
    from scipy.optimize import minimize

    params = dict(params or {})
    masses = {name: float(params.get(name, model.defaults[name])) for name in ("m", "m_h")}
    variants = [params] + [
        dict(params, **{name: value * s for name, value in masses.items()})
        for s in (1 - mass_margin, 1 + mass_margin)
    ]
    parts = [operator_parts(model, reference, v) for v in variants]

    def lift(theta):
        law = PDModified(theta[:8].reshape(2, 4), theta[8:].reshape(2, 4))
        return law.lifted(dims(), reference.samples).gain

    def worst(theta):
        g = lift(theta)
        return max(spectral_radius(_assemble(pt, g)) for pt in parts)

    theta0 = np.concatenate([0.1 * start[0].ravel(), 0.1 * start[1].ravel()])
    res = minimize(
        worst,
        theta0,
        method="Nelder-Mead",
        options={"maxiter": iterations, "maxfev": iterations, "xatol": 1e-7, "fatol": 1e-10},
    )
    kp, kd = res.x[:8].reshape(2, 4), res.x[8:].reshape(2, 4)
    return kp, kd, float(res.fun), spectral_radius(_assemble(parts[0], lift(res.x)))
