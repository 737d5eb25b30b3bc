"""Compatibility: the walk-learn job moved to :mod:`ilc.walker.run.jobs`.

Kept so that ``from ilc.walker.job import run, Interrupted, true_params`` keeps working; new
code imports from :mod:`ilc.walker.run`.
"""

from ilc.walker.run.jobs import (
    CONTINUATION_STEPS,
    METHODS,
    Interrupted,
    WalkLearnResult,
    WalkLearnSpec,
    check_arguments,
    memory_estimate,
    reference_and_gains,
    run,
    run_spec,
    true_params,
)

__all__ = [
    "CONTINUATION_STEPS",
    "METHODS",
    "Interrupted",
    "WalkLearnResult",
    "WalkLearnSpec",
    "check_arguments",
    "memory_estimate",
    "reference_and_gains",
    "run",
    "run_spec",
    "true_params",
]
