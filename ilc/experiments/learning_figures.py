"""Where :func:`walker_learning_figures` used to live; it is now in
:mod:`ilc.experiments.learning.figures` (kept until ``ilc walk-learn`` imports it from there).

It loads on first use, so that discovering the experiments stays cheap.
"""

from __future__ import annotations

from typing import Any


def walker_learning_figures(*args: Any, **kwargs: Any) -> list[str]:
    """:func:`ilc.experiments.learning.figures.walker_learning_figures`, imported on first use."""
    from ilc.experiments.learning.figures import walker_learning_figures as figures

    return figures(*args, **kwargs)
