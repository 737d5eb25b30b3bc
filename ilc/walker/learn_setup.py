"""Compatibility: a run's preparation moved to :mod:`ilc.walker.run.setup`, its choices into
:class:`ilc.walker.run.spec.WalkLearnSpec` (``LearnChoices`` is that class).
"""

from ilc.walker.run.setup import (
    DESIGN_MASS_MARGIN,
    LearnSetup,
    choose_reference,
    feedback_gain,
    mass_scaled,
    prepare,
    terrain_of,
)
from ilc.walker.run.spec import WalkLearnSpec

LearnChoices = WalkLearnSpec

__all__ = [
    "DESIGN_MASS_MARGIN",
    "LearnChoices",
    "LearnSetup",
    "WalkLearnSpec",
    "choose_reference",
    "feedback_gain",
    "mass_scaled",
    "prepare",
    "terrain_of",
]
