"""How much a sweep may ask of this machine: worker processes and rows in memory.

Both are checked before any work, against the cores (:func:`check_workers`) and the memory
budget of :mod:`ilc.core.resources` (``--max-memory`` on the command line). The estimates:
a worker process about :data:`WORKER_BYTES` (the interpreter, numpy, a model and its run, as
measured for a walker's point), a finished row about :data:`ROW_BYTES` (its dict, the Parquet
rewrite's copy of it, and its journal line read back on a resume).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ilc.core.resources import check_budget
from ilc.errors import InputError

MAX_WORKERS_PER_CORE = 4
WORKER_BYTES = 256 * 1024**2
ROW_BYTES = 8 * 1024  # a resume of 40000 widest rows peaks at 7.2 KB a row (VmHWM)


def check_workers(
    workers: Any, name: str = "workers", max_bytes: int | None = None, limit_name: str = ""
) -> int:
    """``workers`` as a count of worker processes this machine can run.

    The limit is ``MAX_WORKERS_PER_CORE * os.cpu_count()``: a point is computation, so
    processes beyond the cores only share them; a few times more is allowed (points that wait,
    a container whose CPU count under-reports), more is a typo. Each process is estimated at
    :data:`WORKER_BYTES` and all of them must fit the memory budget
    (:func:`ilc.core.resources.check_budget`, ``max_bytes``, raised with ``limit_name``).

    Raises
    ------
    InputError
        Naming ``name``: not a positive integer, too many for the cores, or for the memory.
    """
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"{name} must be a positive integer, got {workers!r}")
    cores = os.cpu_count() or 1
    if workers > MAX_WORKERS_PER_CORE * cores:
        raise InputError(
            f"{name} {workers} is more than {MAX_WORKERS_PER_CORE} per core on this machine "
            f"({cores} cores, at most {MAX_WORKERS_PER_CORE * cores})"
        )
    check_budget(
        int(workers) * WORKER_BYTES,
        f"{name} {workers} (about {WORKER_BYTES // 1024**2} MiB per worker process)",
        max_bytes,
        limit_name=limit_name or "max_memory",
    )
    return int(workers)


def check_memory(
    points: int, workers: int, max_bytes: int | None = None, what: str = "a sweep of", **names
) -> None:
    """Refuse a sweep whose rows and worker processes would not fit in memory.

    A sweep holds every finished row (about :data:`ROW_BYTES` each, with the Parquet rewrite's
    copy and the journal read on resume), and each worker process about
    :data:`WORKER_BYTES`. ``names`` may give ``limit_name`` (the flag
    that raises the budget) for the message.
    """
    need = points * ROW_BYTES + workers * WORKER_BYTES
    check_budget(need, f"{what} {points} points with {workers} workers", max_bytes, **names)
