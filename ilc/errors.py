"""The exceptions of the runtime, in one place.

:class:`InputError` is bad input from a caller: a wrong value, an unusable path, a request
that would not fit in memory. It subclasses ``ValueError`` so that library users can catch it
the usual way; the command line turns it (and only it) into one line on stderr and exit
status 2. Messages name the library's parameters (``kd``), not command-line flags.
"""

from __future__ import annotations

# One class for the loader and the runtime, so that one ``except InputError`` covers both.
from generated.errors import InputError

__all__ = ["InputError", "OutputPathError", "MemoryBudgetError", "WalkerFell"]


class OutputPathError(InputError):
    """An output path that cannot be written, or whose writing could destroy a user's files."""


class MemoryBudgetError(InputError):
    """A request whose estimated memory exceeds the allowed budget."""


class WalkerFell(RuntimeError):
    """A step ended in a fall; ``fall`` (:class:`ilc.sim.hybrid.Fall`) says where, when, why.

    Raised inside the simulator and caught by whatever runs steps: a walk stops there, a
    learning run records the fall. Not an input error: the numbers were valid.
    """

    def __init__(self, fall):
        super().__init__(str(fall))
        self.fall = fall
