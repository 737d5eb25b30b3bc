"""A sweep from start to end: check, resume, run the missing points, store their rows.

:func:`run_sweep` opens the sweep file (refusing a bad path or another sweep's file before any
work), skips the points a previous run of the same sweep finished, runs the others
(:func:`ilc.sweep.executors.run_points`) and journals each row as it arrives
(:class:`ilc.sweep.store.SweepStore`). A row is the point's index, its coordinates, its result
fields, then ``status``, ``error`` and ``wall_time_s``.

What identifies a sweep is its kind, its settings and its points; how it runs (executor,
workers, scheduler) does not, so a sweep started on a laptop may be finished on a cluster.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from typing import Any

from ilc.errors import InputError
from ilc.sweep.capacity import check_memory
from ilc.sweep.dask_cluster import ClusterLost
from ilc.sweep.executors import (
    RESERVED,
    STATUSES,
    WORKER_WAIT_S,
    check_executor,
    function_blob,
    run_points,
)
from ilc.sweep.readback import REMEDY_FILE
from ilc.sweep.store import SweepStore, canonical

Progress = Callable[[int, int, int, float], None]


@dataclasses.dataclass
class SweepResult:
    """What a sweep did. ``done`` counts every row in the file (``skipped`` of them from an
    earlier run), ``failed`` those with status ``error``; ``workers`` is the number of points
    run at once (``None`` for a joined cluster with nothing left to run)."""

    kind: str
    out: str
    points: int
    done: int
    failed: int
    skipped: int
    statuses: dict[str, int]
    wall_time_s: float
    executor: str
    workers: int | None

    def to_json(self) -> dict[str, Any]:
        """The result as a JSON-ready dict, in field order."""
        return dataclasses.asdict(self)


def check_points(points: Sequence[dict[str, Any]]) -> Sequence[dict[str, Any]]:
    """The points, checked one at a time: dicts with the same coordinate names, each a finite
    number, none named like a column of the sweep (``point``, ``status``, ``error``,
    ``wall_time_s``). A sequence (such as :class:`ilc.sweep.grid.LazyPoints`) is returned as
    it is, never copied; anything else is made a list."""
    if not isinstance(points, Sequence):
        points = list(points)
    if len(points) == 0:
        raise InputError("a sweep needs at least one point")
    first = points[0]
    names = list(first) if isinstance(first, dict) else []
    clash = [n for n in names if n in RESERVED]
    if clash:
        raise InputError(f"a coordinate may not be named {clash[0]!r}: it is a column of the sweep")
    for index, point in enumerate(points):
        if not isinstance(point, dict) or list(point) != names:
            raise InputError(f"point {index} must be a dict of the coordinates {names}")
        for name, value in point.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"point {index}: {name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise InputError(f"point {index}: {name} must be finite, got {value!r}")
    return points


def points_digest(points: Sequence[dict]) -> str:
    """SHA-256 of the points as one compact JSON list, hashed a point at a time (the digest
    of ``json.dumps(list(points), separators=(",", ":"))``, without building that text)."""
    digest = hashlib.sha256(b"[")
    for index, point in enumerate(points):
        text = json.dumps(point, allow_nan=False, separators=(",", ":"))
        digest.update((b"," if index else b"") + text.encode())
    digest.update(b"]")
    return digest.hexdigest()


def sweep_settings(kind: str, settings: dict[str, Any], points: Sequence[dict]) -> dict[str, Any]:
    """The stored identity of a sweep: ``kind``, the settings, the number of points and a
    SHA-256 of them (so a file of other points is refused even if the settings agree)."""
    if not isinstance(kind, str) or not kind:
        raise InputError(f"a sweep's kind must be a non-empty string, got {kind!r}")
    ours = ("kind", "points", "points_sha256")
    taken = [
        key for key in ours if key in settings and not (key == "kind" and settings[key] == kind)
    ]
    if taken:
        raise InputError(
            f"sweep settings may not hold the key {taken[0]!r}: it is set by the sweep"
        )
    digest = points_digest(points)
    return canonical({**settings, "kind": kind, "points": len(points), "points_sha256": digest})


def _row(i: int, point: dict, outcome: dict | str, wall: float) -> dict[str, Any]:
    fields = dict(outcome) if isinstance(outcome, dict) else {"status": "error", "error": outcome}
    status, error = fields.pop("status"), fields.pop("error")
    return {"point": i, **point, **fields, "status": status, "error": error, "wall_time_s": wall}


def run_sweep(
    kind: str,
    settings: dict[str, Any],
    points: Sequence[dict[str, Any]],
    fn: Callable,
    out,
    executor: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    flush_every: float = 5.0,
    max_memory: int | None = None,
    worker_wait: float = WORKER_WAIT_S,
    notify: Callable[[str], None] | None = None,
) -> SweepResult:
    """Run a sweep (or finish one killed or interrupted), streaming its rows to ``out``.

    Parameters
    ----------
    kind : str
        What the sweep is (``"gains"``, ...), part of its identity.
    settings : dict
        JSON settings defining the sweep, passed to every ``fn(settings, point)`` call.
    points : list of dict
        The points, ``{coordinate: number}``, all with the same coordinates.
    fn : callable
        ``fn(settings, point) -> dict``, a top-level function of an importable module; a
        result may set ``status`` to ``fell`` or ``diverged`` (default ``ok``) and ``error``.
    out : str or Path
        The Parquet file, in an existing folder; ``out.journal.jsonl`` beside it while running.
    executor, workers, scheduler
        How to run (:func:`ilc.sweep.executors.run_points`).
    progress : callable, optional
        ``progress(done, failed, total, rate_per_s)`` at the start and after every point:
        rows so far (resumed ones included), rows with status ``error``, the number of
        points, and this run's points per second.
    flush_every : float
        Seconds between rewrites of ``out``.
    max_memory : int, optional
        Bytes the sweep may hold (default :func:`ilc.core.resources.default_budget`): its rows
        (:func:`check_memory`) and its worker processes.
    worker_wait, notify
        ``dask``: how long a cluster may have no worker, and where to say it has none
        (:func:`ilc.sweep.executors.run_points`).

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        Before any work, for bad arguments, a bad output path, another sweep's file, a
        damaged journal or file (naming its line or row), or a sweep over the memory budget.
    ClusterLost
        ``dask``: the cluster stopped running points; the message says where the finished
        rows are kept and that the same call resumes.
    KeyboardInterrupt
        Re-raised after the workers are stopped and ``out`` holds every finished row; the
        journal stays, and the same call resumes the sweep.
    """
    start = time.monotonic()
    executor, workers = check_executor(executor, workers, scheduler)
    points = check_points(points)
    check_memory(len(points), workers or 0, max_memory)
    function_blob(fn)
    store = SweepStore.open(out, sweep_settings(kind, settings, points), flush_every)
    try:
        _check_resumed(store, points)
    except InputError:
        store.release()
        raise
    total, skipped = len(points), len(store)
    slots: list[int] = []
    try:
        failed = sum(row["status"] == "error" for row in store.rows())
        if progress:
            progress(skipped, failed, total, 0.0)
        outcomes = run_points(
            fn, settings, points, executor, workers, scheduler, store.done, slots.append,
            worker_wait, notify,
        )  # fmt: skip
        with contextlib.closing(outcomes):  # stops the workers however the loop ends
            for i, outcome, wall in outcomes:
                row = _row(i, points[i], outcome, wall)
                store.add(row)
                failed += row["status"] == "error"
                if progress:
                    rate = (len(store) - skipped) / (time.monotonic() - start)
                    progress(len(store), failed, total, rate)
    except ClusterLost as exc:
        with contextlib.suppress(Exception):  # the journal keeps the rows if this fails
            store.close(complete=False)
        raise ClusterLost(
            f"{exc}; the {len(store)} finished rows are kept in {store.journal}: "
            "run the same command again to resume"
        ) from None
    except BaseException:
        with contextlib.suppress(Exception):  # the journal keeps the rows if this fails
            store.close(complete=False)
        raise
    store.close(complete=len(store) == total)
    return _summary(kind, store, total, skipped, start, executor, slots[0] if slots else workers)


def _check_resumed(store: SweepStore, points: Sequence[dict]) -> None:
    """Refuse rows read back whose coordinates are not their points' (an edited row)."""
    for row in store.rows():
        i = row["point"]
        for name, value in points[i].items():
            if row.get(name) != value:
                raise InputError(
                    f"{store.path} (or its journal) is damaged: the row of point {i} has "
                    f"{name} = {row.get(name)!r}, the sweep's point {i} has {value!r}; "
                    f"{REMEDY_FILE}"
                )


def _summary(kind, store, total: int, skipped: int, start: float, executor, workers):
    """The :class:`SweepResult` of a sweep whose rows are in the closed ``store``."""
    counts = dict.fromkeys(STATUSES, 0)
    for row in store.rows():
        counts[row["status"]] += 1
    return SweepResult(
        kind=kind,
        out=str(store.path),
        points=total,
        done=len(store),
        failed=counts["error"],
        skipped=skipped,
        statuses=counts,
        wall_time_s=time.monotonic() - start,
        executor=executor,
        workers=workers,
    )
