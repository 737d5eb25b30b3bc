"""Compatibility: the d-impulse branch of the walk-learn job moved to
:mod:`ilc.walker.run.impulse`."""

from ilc.walker.run.impulse import CONVERGED_TAIL, run_impulse

__all__ = ["CONVERGED_TAIL", "run_impulse"]
