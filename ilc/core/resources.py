"""Memory budgets: estimate what a request needs before allocating it.

The budget is a fraction (:data:`DEFAULT_FRACTION`) of the memory this machine has
available, unless the caller gives ``max_bytes`` (the command line's ``--max-memory``).
A request over budget raises :class:`~ilc.errors.MemoryBudgetError` with the estimate and the
limit, instead of a ``MemoryError`` traceback part-way through.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import re
from collections.abc import Iterator

from ilc.errors import InputError, MemoryBudgetError

DEFAULT_FRACTION = 0.5
#: The largest budget a caller may give (1 EiB): more is no limit, and beyond ``2**63`` it
#: would not fit the integers the budget is compared in.
MAX_SIZE = 1024**6
#: How the user raises the limit, when the caller does not say (:func:`limit_named`).
_LIMIT_NAME: contextvars.ContextVar[str] = contextvars.ContextVar(
    "limit_name", default="max_memory"
)
_UNITS = {
    "": 1,
    "b": 1,
    "k": 1024,
    "kb": 1024,
    "kib": 1024,
    "m": 1024**2,
    "mb": 1024**2,
    "mib": 1024**2,
    "g": 1024**3,
    "gb": 1024**3,
    "gib": 1024**3,
    "t": 1024**4,
    "tb": 1024**4,
    "tib": 1024**4,
}


def available_bytes() -> int:
    """Memory available to this process: ``MemAvailable`` (Linux), else total physical memory."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def default_budget() -> int:
    """The default memory budget in bytes: :data:`DEFAULT_FRACTION` of :func:`available_bytes`."""
    return int(DEFAULT_FRACTION * available_bytes())


def parse_size(text: str, name: str = "max_memory") -> int:
    """``"4G"``, ``"512MiB"``, ``"1e9"`` -> bytes; ``name`` is what the messages call it.

    Sizes from one byte to :data:`MAX_SIZE` are accepted; ``1e400``, ``inf`` and ``nan`` are
    refused like any other word that is not a size.
    """
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([a-zA-Z]*)\s*", str(text))
    if not m or m.group(2).lower() not in _UNITS:
        raise InputError(f"{name} must be a size such as 4G or 512M, got {text!r}")
    value = float(m.group(1)) * _UNITS[m.group(2).lower()]
    if not value >= 1:
        raise InputError(f"{name} must be positive, got {text!r}")
    if not value <= MAX_SIZE:
        raise InputError(f"{name} must be at most {human(MAX_SIZE)}, got {text!r}")
    return int(value)


def human(nbytes: float) -> str:
    """A byte count in binary units, e.g. ``human(3 * 1024**2) == "3.0 MiB"``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(nbytes) < 1024 or unit == "PiB":
            return f"{nbytes:.1f} {unit}" if unit != "B" else f"{int(nbytes)} B"
        nbytes /= 1024
    return f"{nbytes:.1f} PiB"


def check_budget(
    estimate_bytes: float,
    what: str,
    max_bytes: int | None = None,
    hint: str = "",
    limit_name: str | None = None,
) -> None:
    """Refuse ``what`` if it needs more than ``max_bytes`` (default: :func:`default_budget`).

    ``limit_name`` is how the caller's user raises the limit (``--max-memory`` on the
    command line); default: the name :func:`limit_named` set, else ``max_memory`` (the
    keyword of the Python API).
    """
    limit_name = limit_name or _LIMIT_NAME.get()
    limit = default_budget() if max_bytes is None else int(max_bytes)
    if estimate_bytes > limit:
        extra = f"; {hint}" if hint else ""
        raise MemoryBudgetError(
            f"{what} needs about {human(estimate_bytes)} of memory, over the limit of "
            f"{human(limit)} (raise it with {limit_name}){extra}"
        )


@contextlib.contextmanager
def limit_named(name: str) -> Iterator[None]:
    """Within this block, memory refusals say the limit is raised with ``name``.

    The command line wraps a command in ``limit_named("--max-memory")`` so that every check
    below it, in whatever layer, names the flag rather than the API's keyword.
    """
    token = _LIMIT_NAME.set(name)
    try:
        yield
    finally:
        _LIMIT_NAME.reset(token)


#: Bytes that reading a JSON file of one byte holds at its peak (the text, then the parsed
#: numbers and lists: an 840 MB gait file took 3.9 GB).
JSON_READ_FACTOR = 5.0


def check_file_budget(
    path, what: str, max_bytes: int | None = None, factor: float = JSON_READ_FACTOR
) -> None:
    """Refuse to read ``path`` (``what`` names it) if ``factor`` times its size is over the
    budget: by its size on disk, before a byte is read. A missing file passes (its reader
    says so)."""
    try:
        size = os.stat(path).st_size
    except OSError:
        return
    check_budget(
        factor * size, f"reading {what} ({human(size)})", max_bytes, hint="is it the right file?"
    )
