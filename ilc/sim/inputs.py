"""What drives a walker during one step: the inputs the hybrid simulator understands.

Each input has a ``sample_time`` (``None``: one value held over the whole step) and gives
the value of sample ``k`` from the state at the start of that sample. Integration between
samples stays in compiled code; Python is visited once per sample.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ilc.core.validation import positive_finite
from ilc.errors import InputError


class StepInput:
    """Base class: passive (zero input, no impulse)."""

    sample_time: float | None = None

    def __init__(self, n_u: int = 2):
        self.n_u = n_u

    def impulse(self) -> np.ndarray | None:
        """Angular impulse (N m s) applied at the start of the step, or ``None``."""
        return None

    def sample(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """Input held over sample ``k`` (from time ``t``, state ``x``)."""
        return np.zeros(self.n_u)

    def sample_jacobian(self, k: int, t: float, x: np.ndarray) -> np.ndarray | None:
        """``d sample / d x`` for feedback inputs.

        ``None``: the sample does not depend on ``x``.
        """
        return None


class Passive(StepInput):
    """No torque at all (thesis section 3.3)."""


class Impulse(StepInput):
    """An angular impulse ``tau`` (N m s) at the start of the step, passive afterwards.

    It changes the velocities instantly by ``M(q)^-1 B tau`` (generated ``velocity_impulse``).
    This is our reading of the "impulsive torque" of thesis section 6.1 (docs/conventions.md).
    """

    def __init__(self, tau):
        tau = np.asarray(tau, dtype=float)
        super().__init__(tau.size)
        self.tau = tau

    def impulse(self) -> np.ndarray:
        """The impulse ``tau``, shape ``(n_u,)`` (N m s)."""
        return self.tau


def _check_sample_time(ts) -> float:
    return positive_finite(ts, "sample time")


class ZeroOrderHold(StepInput):
    """Torque samples ``u[k]`` held over ``[k Ts, (k + 1) Ts)``.

    After the last sample the input is zero (``after="zero"``) or the last sample is held
    (``after="hold"``).
    """

    def __init__(self, samples, sample_time: float, after: str = "zero"):
        samples = np.atleast_2d(np.asarray(samples, dtype=float))
        super().__init__(samples.shape[1])
        if after not in ("zero", "hold"):
            raise InputError(f"after must be 'zero' or 'hold', got {after!r}")
        self.samples, self.sample_time, self.after = samples, _check_sample_time(sample_time), after

    def sample(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """Sample ``k``, shape ``(n_u,)``; past the last, zero or the last held."""
        if k < len(self.samples):
            return self.samples[k]
        return self.samples[-1] if self.after == "hold" else np.zeros(self.n_u)


class PiecewiseConstant(StepInput):
    """Torque samples ``u[k]`` held over ``[t_k, t_{k+1})`` for increasing ``breakpoints``
    ``t_0 = 0 < t_1 < ... < t_K`` (``K`` samples of their own lengths: the intervals of a
    collocated gait, whose phases have different interval lengths). After ``t_K`` the last
    sample is held (``after="hold"``) or the input is zero.

    Parameters
    ----------
    breakpoints : array_like, shape (K + 1,)
    samples : array_like, shape (K, n_u)
    """

    def __init__(self, breakpoints, samples, after: str = "hold"):
        samples = np.atleast_2d(np.asarray(samples, dtype=float))
        breaks = np.asarray(breakpoints, dtype=float).ravel()
        super().__init__(samples.shape[1])
        if breaks.size != len(samples) + 1 or breaks[0] != 0.0 or np.any(np.diff(breaks) <= 0):
            raise InputError(
                "breakpoints must start at 0, increase, and number one more than the samples"
            )
        if after not in ("zero", "hold"):
            raise InputError(f"after must be 'zero' or 'hold', got {after!r}")
        self.breakpoints, self.samples, self.after = breaks, samples, after

    def sample(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """Sample ``k``, shape ``(n_u,)``; past the last, the last held or zero."""
        if k < len(self.samples):
            return self.samples[k]
        return self.samples[-1] if self.after == "hold" else np.zeros(self.n_u)

    def sample_end(self, k: int, chunk: float) -> float:
        """The end time of sample ``k`` (``chunk`` seconds per segment past the last one)."""
        if k + 1 < self.breakpoints.size:
            return float(self.breakpoints[k + 1])
        return float(self.breakpoints[-1] + (k + 2 - self.breakpoints.size) * chunk)


class SampledFeedback(StepInput):
    """A feedback law ``u = law(k, t, x)`` evaluated once per sample and held (ZOH).

    ``jacobian(k, t, x)`` (optional) returns ``du/dx``; it is needed only for sensitivities.
    """

    def __init__(
        self, law: Callable, sample_time: float, n_u: int = 2, jacobian: Callable | None = None
    ):
        super().__init__(n_u)
        self.law, self.jacobian, self.sample_time = law, jacobian, _check_sample_time(sample_time)

    def sample(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """``law(k, t, x)``, shape ``(n_u,)``."""
        return np.asarray(self.law(k, t, x), dtype=float)

    def sample_jacobian(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """``jacobian(k, t, x)``, shape ``(n_u, n_x)``.

        Raises
        ------
        InputError
            When the law was given no ``jacobian``.
        """
        if self.jacobian is None:
            raise InputError("sensitivities through a feedback law need its jacobian(k, t, x)")
        return np.asarray(self.jacobian(k, t, x), dtype=float)
