"""Compatibility: how a whole-step run fills its record moved to :mod:`ilc.walker.run.record`."""

from ilc.walker.run.record import (
    FEEDBACK_SHARE_STEPS,
    integrator_record,
    learned_result,
    reference_energy,
)

__all__ = ["FEEDBACK_SHARE_STEPS", "integrator_record", "learned_result", "reference_energy"]
