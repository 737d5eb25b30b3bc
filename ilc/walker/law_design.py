"""Update laws designed for any walker on its lifted step: robust over masses and feedback.

A design sees a list of lifted steps (:class:`~ilc.walker.lifted_step.LiftedStep`): the
nominal model's, then the variants the law must also tolerate (masses ``1 +- margin``). It
minimises the worst predicted rate (:meth:`~ilc.walker.walker_law.WalkerLaw.rate`) over them.
A fading feedback gets one design per feedback scale (:mod:`ilc.walker.learn_setup`).

* Gain laws (``d``, ``pd``, ``pdm``, ``pi``, and ``q-filter`` around any of them): per-joint gains,
  ``K = diag(theta) K0`` for each of the law's gain matrices, with ``K0 = pinv(CB)`` the
  inverse of the mean one-sample response ``dx(i+1)/du(i)`` (so each input's gain is a scale
  on its own joint's error), by Nelder-Mead over the ``theta`` (``n_u`` per gain matrix).
* ``norm-optimal``: the lifted plant and the weight ``R`` (:func:`design_norm_optimal`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ilc.errors import InputError
from ilc.learn.laws import make_law
from ilc.walker.lifted_step import LiftedStep
from ilc.walker.walker_law import WalkerLaw, design_norm_optimal

WALKER_LAWS = ("d", "pd", "pdm", "pi", "q-filter", "norm-optimal")
# Each gain law's gain matrices, the one multiplying e(i+1) first (it starts larger).
_GAIN_NAMES = {
    "d": ("kd",),
    "pd": ("kd", "kp"),
    "pdm": ("kp", "kd"),
    "pi": ("kp", "ki"),
}
Q_FILTER_INNERS = ("d", "pd", "pdm", "pi")
Q_FILTER_INNER = "pdm"  # the default: eq. 6.4 inside the filter


@dataclass
class Design:
    """A designed law and what it predicts.

    Attributes
    ----------
    law : WalkerLaw
    worst_rate : float
        The largest predicted per-step rate over the design's lifted steps.
    nominal_rate : float
        The nominal model's (``steps[0]``).
    gains : dict
        The gain matrices (lists, shape (n_u, n_x)) or the norm-optimal weights.
    """

    law: WalkerLaw
    worst_rate: float
    nominal_rate: float
    gains: dict


def check_law(name: str) -> str:
    """The law's name, or a one-line InputError listing the walker's laws."""
    name = str(name).lower()
    if name not in WALKER_LAWS:
        raise InputError(f"unknown walking law {name!r}; choose one of {', '.join(WALKER_LAWS)}")
    return name


def gain_law(name: str, gains: dict, inner: str = Q_FILTER_INNER):
    """The :class:`~ilc.learn.laws.UpdateLaw` ``name`` with gain matrices ``gains``
    (``q-filter``: the zero-phase filter around the law ``inner``)."""
    if name == "q-filter":
        return make_law("q-filter", inner=inner, **gains)
    return make_law(name, **gains)


def design_law(
    name: str,
    steps: Sequence[LiftedStep],
    iterations: int = 300,
    plant: str = "trial",
    bases: Sequence[LiftedStep] = (),
    inner: str = Q_FILTER_INNER,
) -> Design:
    """The law ``name`` designed on ``steps`` (nominal first; see the module docstring);
    ``bases``: other steps a norm-optimal law may be built on; ``inner``: the law a
    ``q-filter`` wraps.

    Raises
    ------
    InputError
        For an unknown law.
    """
    name = check_law(name)
    if name == "norm-optimal":
        law, worst, nominal = design_norm_optimal(steps, bases=bases)
        weights = {"q_weight": law.law.q_weight, "r_weight": law.law.r_weight, "plant": law.plant}
        return Design(law, worst, nominal, weights)
    if name == "q-filter" and inner not in Q_FILTER_INNERS:
        raise InputError(
            f"unknown inner law {inner!r} for q-filter; choose one of {', '.join(Q_FILTER_INNERS)}"
        )
    return _design_gains(name, list(steps), iterations, plant, inner)


def _design_gains(
    name: str, steps: List[LiftedStep], iterations: int, plant: str, inner: str
) -> Design:
    from scipy.optimize import minimize

    nominal = steps[0]
    base = np.linalg.pinv(nominal.markov())  # (n_u, n_x)
    names = _GAIN_NAMES[inner if name == "q-filter" else name]
    p = base.shape[0]

    def gains_of(theta):
        return {g: theta[i * p : (i + 1) * p, None] * base for i, g in enumerate(names)}

    def law_of(theta):
        return WalkerLaw(gain_law(name, gains_of(theta), inner), nominal, plant)

    def worst(theta):
        law = law_of(theta)
        rate = max(law.rate(s) for s in steps)
        return rate if np.isfinite(rate) else 1e9

    theta0 = np.concatenate([np.full(p, 0.5 if i == 0 else 0.05) for i in range(len(names))])
    res = minimize(
        worst,
        theta0,
        method="Nelder-Mead",
        options={"maxiter": iterations, "maxfev": iterations, "xatol": 1e-6, "fatol": 1e-9},
    )
    law = law_of(res.x)
    gains = {g: m.tolist() for g, m in gains_of(res.x).items()}
    if name == "q-filter":
        gains["inner"] = inner
    return Design(law, float(res.fun), law.rate(nominal), gains)
