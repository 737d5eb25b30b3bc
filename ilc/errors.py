"""The exceptions of the runtime, in one place.

:class:`InputError` is bad input from a caller: a wrong value, an unusable path, a request
that would not fit in memory. It subclasses ``ValueError`` so that library users can catch it
the usual way; the command line turns it (and only it) into one line on stderr and exit
status 2. Messages name the library's parameters (``kd``), not command-line flags.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: reported to a command-line user in one line, with exit status 2."""


class OutputPathError(InputError):
    """An output path that cannot be written, or whose writing could destroy a user's files."""


class MemoryBudgetError(InputError):
    """A request whose estimated memory exceeds the allowed budget."""
