"""The events that the compiled walking loop reports (``ilc_walk_segment`` in ``_support.c``).

The numbers are the C loop's ``*event`` codes; the CasADi fallback (``_backends.py``) and
the simulator (``ilc.sim``) use these names, so the three stay in step through this enum.
"""

from __future__ import annotations

from enum import IntEnum


class WalkEvent(IntEnum):
    """Why a walking segment stopped."""

    NONE = 0  #: no event within the requested steps
    HEEL_STRIKE = 1  #: guard fell from > 0 to <= 0, the swing foot ahead at both ends
    #: In ``ilc_walk_phase``: an armed event of the phase fired (which one is returned beside
    #: it). An alias of ``HEEL_STRIKE`` (the same code), so it prints as ``HEEL_STRIKE``.
    PHASE_EVENT = 1
    HIP_TOO_LOW = 2  #: the hip height fell below ``min_hip``
    STANCE_LEG_HORIZONTAL = 3  #: the hip reached the ground line
    NON_FINITE_STATE = 4  #: the integration produced a non-finite state

    @property
    def fall_reason(self) -> str:
        """The fall reason of a falling event (``hip_too_low``, ...)."""
        if self in (WalkEvent.NONE, WalkEvent.HEEL_STRIKE):
            raise ValueError(f"{self.name} is not a fall")
        return self.name.lower()
