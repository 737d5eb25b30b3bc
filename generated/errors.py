"""The loader's input error, shared with the runtime (``ilc.errors.InputError`` is this class).

Bad arguments to a generated function (a wrong shape, a non-real dtype, an unknown or
out-of-range parameter) raise :class:`InputError`, a ``ValueError``, so that the command line
can tell bad input (one line, exit status 2) from a bug (a traceback).
"""


class InputError(ValueError):
    """Bad input: reported to a command-line user in one line, with exit status 2."""
