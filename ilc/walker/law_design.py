"""Update laws designed for any walker on its lifted step: robust over masses and feedback.

A design sees a list of lifted steps (:class:`~ilc.walker.lifted_step.LiftedStep`): the
nominal model's, then the variants the law must also tolerate (masses ``1 +- margin``). It
minimises the worst predicted rate (:meth:`~ilc.walker.walker_law.WalkerLaw.rate`) over them.
A fading feedback gets one design per feedback scale (:mod:`ilc.walker.run.setup`).

Which laws a walker can learn with, and how each is designed, is what the law classes
declare (``walker_design`` and ``design_gains``, :mod:`ilc.learn.law_registry`):

* ``"gains"`` laws (``d``, ``pd``, ``pdm``, ``pi``), and ``"filter"`` laws (``q-filter``)
  around any of them: per-joint gains, ``K = diag(theta) K0`` for each of the law's gain
  matrices ``design_gains``, with ``K0 = pinv(CB)`` the inverse of the mean one-sample
  response ``dx(i+1)/du(i)`` (so each input's gain is a scale on its own joint's error), by
  Nelder-Mead over the ``theta`` (``n_u`` per gain matrix).
* ``"lifted-plant"`` laws (``norm-optimal``): the lifted plant and the weight ``R``
  (:func:`~ilc.walker.walker_law.design_norm_optimal`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError
from ilc.learn.law_registry import law_class, registered_laws
from ilc.learn.laws import make_law
from ilc.walker.lifted_step import LiftedStep
from ilc.walker.walker_law import WalkerLaw, design_norm_optimal

if TYPE_CHECKING:
    from ilc.learn.laws import UpdateLaw


def walker_laws() -> tuple[str, ...]:
    """The registered laws a walker can learn with: those that declare a ``walker_design``."""
    return tuple(name for name, cls in registered_laws().items() if cls.walker_design)


def gain_design_laws() -> tuple[str, ...]:
    """The laws designed by their gains, which a ``"filter"`` law (``q-filter``) may wrap."""
    return tuple(name for name, cls in registered_laws().items() if cls.walker_design == "gains")


# The shipped ones (the functions above also list laws registered later).
WALKER_LAWS = walker_laws()
Q_FILTER_INNERS = gain_design_laws()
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
    name, laws = str(name).lower(), walker_laws()
    if name not in laws:
        raise InputError(f"unknown walking law {name!r}; choose one of {', '.join(laws)}")
    return name


def gain_law(name: str, gains: dict, inner: str = Q_FILTER_INNER) -> UpdateLaw:
    """The :class:`~ilc.learn.laws.UpdateLaw` ``name`` with gain matrices ``gains`` (each
    shape (n_u, n_x)); a ``"filter"`` law (``q-filter``) wraps the law ``inner``."""
    if law_class(name).walker_design == "filter":
        return make_law(name, inner=inner, **gains)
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
    cls = law_class(name)
    if cls.walker_design == "lifted-plant":
        law, worst, nominal = design_norm_optimal(steps, bases=bases, law_class=cls)
        weights = {option: getattr(law.law, option) for option in cls.optional}
        return Design(law, worst, nominal, {**weights, "plant": law.plant})
    if cls.walker_design == "filter" and inner not in gain_design_laws():
        raise InputError(
            f"unknown inner law {inner!r} for {name}; choose one of {', '.join(gain_design_laws())}"
        )
    return _design_gains(name, list(steps), iterations, plant, inner)


def _design_gains(
    name: str, steps: list[LiftedStep], iterations: int, plant: str, inner: str
) -> Design:
    from scipy.optimize import minimize

    nominal = steps[0]
    base = np.linalg.pinv(nominal.markov())  # (n_u, n_x)
    filtered = law_class(name).walker_design == "filter"
    names = law_class(inner if filtered else name).design_gains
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
    if filtered:
        gains["inner"] = inner
    return Design(law, float(res.fun), law.rate(nominal), gains)
