"""Compatibility: the walk-learn settings moved to :mod:`ilc.walker.run.spec` (constants) and
:mod:`ilc.walker.run.setup` (simulated masses, memory estimate).

``CONTINUATION_SLOPE_DEG`` is chapter 6's start of the slope continuation; a walker now
declares its own (``model.learning.continuation_slope_deg``,
:meth:`ilc.walker.run.spec.WalkLearnSpec.start_slope`), and no run reads this constant.
"""

from ilc.walker.run.jobs import check_arguments, reference_and_gains
from ilc.walker.run.setup import memory_estimate, true_params
from ilc.walker.run.spec import (
    CHECKPOINT_EVERY,
    CONTINUATION_STEPS,
    DIVERGENCE_RADIUS,
    GAINS,
    METHODS,
)

CONTINUATION_SLOPE_DEG = -3.0  # chapter 6's (thesis studies); models declare their own

__all__ = [
    "CHECKPOINT_EVERY",
    "CONTINUATION_SLOPE_DEG",
    "CONTINUATION_STEPS",
    "DIVERGENCE_RADIUS",
    "GAINS",
    "METHODS",
    "check_arguments",
    "memory_estimate",
    "reference_and_gains",
    "true_params",
]
