"""Compatibility: the pd branch of the walk-learn job moved to :mod:`ilc.walker.run.pd`."""

from ilc.walker.run.pd import Interrupted, checkpoint_settings, reference_digest, run_pd

__all__ = ["Interrupted", "checkpoint_settings", "reference_digest", "run_pd"]
