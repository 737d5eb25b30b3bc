"""Compatibility: the walk-learn result moved to :mod:`ilc.walker.run.result`."""

from ilc.walker.run.result import WalkLearnResult

__all__ = ["WalkLearnResult"]
