"""Gait optimisation: periodic gaits of any walker by direct collocation through its impacts.

:func:`optimise_gait` builds a Hermite-Simpson NLP over every phase of the walker's cycle
from the generated CasADi functions (:mod:`ilc.gait.collocation`) and solves it with IPOPT;
the result (:class:`GaitResult`) is replayed through the hybrid simulator and can be saved
and reloaded as the reference of walking ILC.
"""

from ilc.gait.optimise import GaitInfeasible, continuation, optimise_gait, replay_error
from ilc.gait.result import GaitResult
from ilc.gait.targets import COSTS, GaitOptions, GaitTargets

__all__ = [
    "COSTS",
    "GaitInfeasible",
    "GaitOptions",
    "GaitResult",
    "GaitTargets",
    "continuation",
    "optimise_gait",
    "replay_error",
]
