"""What a gait optimisation asks for: the targets of the gait and the settings of the NLP."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ilc.core.validation import int_at_least, positive_finite
from ilc.errors import InputError

COSTS = ("torque-squared", "cost-of-transport")


@dataclass(frozen=True)
class GaitTargets:
    """Either a step ``period`` (s) and ``step_length`` (m), or a mean ``speed`` (m/s).

    With a speed alone the period and step length are free, tied by ``length = speed *
    period``; ``period`` may be given too, to fix it.
    """

    period: float | None = None
    step_length: float | None = None
    speed: float | None = None

    def __post_init__(self):
        for name in ("period", "step_length", "speed"):
            value = getattr(self, name)
            if value is not None:
                positive_finite(value, f"the target {name}")
        if self.speed is None and (self.period is None or self.step_length is None):
            raise InputError("give a period and a step length, or a speed")
        if self.speed is not None and self.step_length is not None:
            raise InputError("give a speed or a step length, not both")

    def to_json(self) -> dict:
        """The targets as JSON-ready plain data (``None`` where not set)."""
        return {"period": self.period, "step_length": self.step_length, "speed": self.speed}


@dataclass(frozen=True)
class GaitOptions:
    """Settings of the collocation NLP.

    Parameters
    ----------
    intervals : int
        Hermite-Simpson intervals per phase (the torque is constant on each).
    cost : str
        ``"torque-squared"``: the integral of ``|u|^2 dt`` over the step, divided by the
        period; ``"cost-of-transport"``: positive mechanical work (summed over the inputs)
        over ``m g`` times the step length.
    friction : float
        Coefficient of the friction cone at the stance foot (the normal force is >= 0).
    clearance : float
        Least swing-foot height once the foot is ahead of the stance foot (m).
    torque_limit : float, optional
        Bound on every input's magnitude (N m).
    joint_limits : dict, optional
        ``{coordinate: (lower, upper)}`` (rad) held at every knot and midpoint, e.g.
        ``{"q5": (-1.5, 0.0)}`` for a knee that never hyperextends.
    max_iter, tol
        IPOPT's iteration limit and tolerance; ``converged`` also needs a constraint
        violation at most ``1e-8``.
    """

    intervals: int = 20
    cost: str = "torque-squared"
    friction: float = 0.8
    clearance: float = 0.0
    torque_limit: float | None = None
    joint_limits: dict[str, tuple[float, float]] | None = None
    max_iter: int = 1000
    tol: float = 1e-10

    def __post_init__(self):
        int_at_least(self.intervals, 2, "intervals")
        if self.cost not in COSTS:
            raise InputError(f"unknown cost {self.cost!r}; costs: {', '.join(COSTS)}")
        positive_finite(self.friction, "the friction coefficient")
        if not (math.isfinite(self.clearance) and self.clearance >= 0):
            raise InputError(f"clearance must be >= 0, got {self.clearance}")
        if self.torque_limit is not None:
            positive_finite(self.torque_limit, "the torque limit")
        for name, bounds in (self.joint_limits or {}).items():
            lo, hi = bounds
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(f"joint limits of {name}: need finite lower < upper, got {bounds}")
        int_at_least(self.max_iter, 1, "max_iter")
        positive_finite(self.tol, "tol")
