"""Bounds on what a compiled call allocates, checked before numpy tries.

``generated`` sits below ``ilc``, so these are plain bounds on the machine, not ``ilc``'s
``--max-memory`` budget.
"""

from __future__ import annotations

import os

from .errors import InputError


def _physical_memory() -> int | None:
    """The machine's physical memory in bytes, or ``None`` where the OS does not say."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


def check_trajectory_bytes(nbytes: int, where: str) -> None:
    """Refuse a rollout whose arrays (trajectory and monitor values, ``nbytes`` in all) would
    take more than half the machine's memory: an :class:`InputError` naming ``n_steps``, not
    numpy's ``MemoryError`` after a failed allocation."""
    memory = _physical_memory()
    if memory is not None and nbytes > memory // 2:
        raise InputError(
            f"{where}: n_steps too large: its trajectory would take {nbytes / 2**30:.3g} GiB, "
            f"more than half of this machine's {memory / 2**30:.3g} GiB; roll out in segments"
        )
