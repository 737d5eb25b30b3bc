"""Running a sweep's points in parallel: local processes, or a Dask cluster.

``local`` runs the points in a :class:`concurrent.futures.ProcessPoolExecutor` of spawned
processes (spawn, not fork: the parent may hold threads, such as a Dask client's or a BLAS
pool's). ``dask`` submits them to a :mod:`dask.distributed` cluster: an existing one given its
scheduler's address, or a :class:`distributed.LocalCluster` of one-threaded worker processes
started (and closed) here.

Either way a point runs in :func:`call_point`, which times it and turns an exception into one
line of text, so a failing point is a result, not the end of the sweep. Points are submitted a
few per worker at a time: an interrupt stops the submitting at once, and a sweep of a million
points holds a few futures, not a million. A worker process that dies (a crash in compiled
code, the out-of-memory killer) costs only its point: with ``local`` the points that were
running are run again one at a time, and the one that kills its worker alone is recorded as
an error; Dask does the same (``distributed.scheduler.allowed-failures``). Workers exit when
the sweep's process dies, however it dies: a killed sweep leaves no processes behind.
"""

from __future__ import annotations

import collections
import contextlib
import math
import multiprocessing
import os
import pickle
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import numpy as np

from ilc.errors import InputError
from ilc.sweep.capacity import check_workers
from ilc.sweep.dask_cluster import WORKER_WAIT_S

EXECUTORS = ("local", "dask")
STATUSES = ("ok", "fell", "diverged", "error")
RESERVED = ("point", "status", "error", "wall_time_s")  # columns no point or result may name
IN_FLIGHT_PER_WORKER = 2
ORPHAN_POLL_S = 1.0
DIED = "WorkerDied: the worker process died running this point (crash or out of memory?)"

Outcome = tuple[int, dict[str, Any] | str, float]  # (point, result or error text, s)


def error_text(exc: BaseException) -> str:
    """``TypeName: message`` on one line (at most 1000 characters)."""
    message = " ".join(str(exc).split())
    text = f"{type(exc).__name__}: {message}" if message else type(exc).__name__
    return text[:1000]


def _plain(name: str, value: Any) -> Any:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, tuple):
        value = list(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, list):
        items = [v.item() if isinstance(v, np.generic) else v for v in value]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
            return items
    raise TypeError(
        f"result field {name!r} is a {type(value).__name__}; a point's results must be "
        "numbers, booleans, strings, None or flat lists of numbers"
    )


def clean_result(result: Any, point: dict[str, Any]) -> dict[str, Any]:
    """A point function's result checked and made plain (numpy values become Python ones),
    with its ``status`` (default ``ok``) and ``error`` text (default empty)."""
    if not isinstance(result, dict):
        raise TypeError(f"a point function must return a dict, got {type(result).__name__}")
    out = {}
    for name, value in result.items():
        if not isinstance(name, str) or name in ("point", "wall_time_s") or name in point:
            raise ValueError(f"result field {name!r} clashes with a column of the sweep")
        out[name] = _plain(name, value)
    status = out.setdefault("status", "ok")
    if status not in STATUSES[:3]:
        raise ValueError(f"a point's status must be ok, fell or diverged, got {status!r}")
    if not isinstance(out.setdefault("error", ""), str):
        raise TypeError("a point's error field must be text")
    return out


def call_point(fn: Callable, settings: dict, point: dict) -> tuple[dict | None, str, float]:
    """``fn(settings, point)`` in a worker: ``(result, "", seconds)`` or, if it raised,
    ``(None, "TypeName: message", seconds)``."""
    start = time.perf_counter()
    try:
        result, error = clean_result(fn(settings, point), point), ""
    except Exception as exc:  # a point's failure is its result, not the sweep's end
        result, error = None, error_text(exc)
    return result, error, time.perf_counter() - start


def _outcome(i: int, result: dict | None, error: str, wall: float) -> Outcome:
    return i, (error if result is None else result), wall


def _load(blob: bytes) -> str:
    """Unpickle the point function in a worker: empty text, or why it cannot be loaded."""
    try:
        pickle.loads(blob)
    except Exception as exc:
        return error_text(exc)
    return ""


def _orphan_watch(parent: int) -> None:
    while True:
        time.sleep(ORPHAN_POLL_S)
        if os.getppid() != parent:
            os._exit(1)


def _worker_setup(parent: int) -> None:
    """In each local worker: leave Ctrl-C to the parent (it reaches the whole process group;
    the parent stops us), and exit when the parent dies (a killed sweep leaves no workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != parent:  # killed while we started
        os._exit(1)
    threading.Thread(target=_orphan_watch, args=(parent,), daemon=True).start()


def check_executor(
    executor: str, workers: int | None, scheduler: str | None
) -> tuple[str, int | None]:
    """Validate the execution choices; returns the executor and the worker count (``None``
    for a cluster joined through its scheduler). Raises :class:`InputError`."""
    from ilc.sweep.dask_cluster import check_address

    if executor not in EXECUTORS:
        raise InputError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if scheduler is not None:
        if executor != "dask":
            raise InputError("a scheduler address needs executor 'dask'")
        check_address(scheduler)
        if workers is not None:
            raise InputError(
                "workers applies to local processes and a LocalCluster, not to a "
                "cluster joined through its scheduler"
            )
        return executor, None
    if workers is None:
        return executor, os.cpu_count() or 1
    return executor, check_workers(workers)


def function_blob(fn: Callable) -> bytes:
    """``fn`` pickled, as workers receive it; :class:`InputError` if it cannot be."""
    try:
        return pickle.dumps(fn)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise InputError(
            f"the point function {fn!r} cannot be sent to workers (it must be a top-level "
            f"function of an importable module): {error_text(exc)}"
        ) from None


def _check_loads(why: str, fn: Callable) -> None:
    if why:
        name = f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', fn)}"
        raise InputError(f"the point function {name} cannot be loaded in a worker: {why}")


def run_points(
    fn: Callable,
    settings: dict,
    points: Sequence[dict],
    executor: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    done=(),
    started: Callable[[int], None] | None = None,
    worker_wait: float = WORKER_WAIT_S,
    notify: Callable[[str], None] | None = None,
) -> Iterator[Outcome]:
    """Run ``fn(settings, point)`` for the points not in ``done``, in parallel.

    Parameters
    ----------
    fn : callable
        A top-level function of an importable module (workers import it by name), returning
        a dict of numbers, booleans, strings or flat lists of numbers.
    settings : dict
        Passed to every call.
    points : list of dict
        The points; their indices identify them.
    executor : {"local", "dask"}
    workers : int, optional
        Worker processes (``local`` or a LocalCluster); default ``os.cpu_count()``.
    scheduler : str, optional
        ``dask`` only: the address of a running scheduler to join, ``tcp://HOST:PORT``.
    done : set of int
        Indices not to run.
    started : callable, optional
        ``started(slots)`` once the workers are up, with the number of points they run at once.
    worker_wait : float
        ``dask``: seconds a cluster may have no worker before the run ends with
        :class:`ilc.sweep.dask_cluster.ClusterLost` (``math.inf``: wait for ever).
    notify : callable, optional
        ``dask``: ``notify(text)`` when the cluster loses or regains all its workers.

    Yields
    ------
    (int, dict or str, float)
        In completion order: the point's index; its cleaned result (with ``status`` and
        ``error``) or, if it raised, the error text ``TypeName: message``; its run time in
        seconds (``nan`` if its worker died).

    Raises
    ------
    InputError
        For bad choices, an unreachable scheduler, or a function the workers cannot load.
    ClusterLost
        ``dask``: the scheduler went away, or no worker came for ``worker_wait`` seconds.
    """
    executor, workers = check_executor(executor, workers, scheduler)
    done = set(done)
    todo = collections.deque(i for i in range(len(points)) if i not in done)
    if not todo:
        return
    workers = None if workers is None else min(workers, len(todo))  # no idle processes
    blob = function_blob(fn)
    if executor == "local":
        yield from _local(fn, blob, settings, points, todo, workers, started)
    else:
        yield from _dask(
            fn, blob, settings, points, todo, workers, scheduler, started, worker_wait, notify
        )


def _pool(workers: int) -> ProcessPoolExecutor:
    context = multiprocessing.get_context("spawn")
    return ProcessPoolExecutor(
        workers, mp_context=context, initializer=_worker_setup, initargs=(os.getpid(),)
    )


def _stop(pool: ProcessPoolExecutor, running: dict, clean: bool) -> None:
    """Shut the pool down; after an interrupt or an error, kill its busy workers first."""
    for future in running:
        future.cancel()
    if not clean:
        # Python < 3.14 has no public way to stop a worker in the middle of a task.
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            if process.is_alive():
                process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


#: Each worker process runs one point at a time on one core: its BLAS and our batch threads
#: use one thread (as Dask's nanny sets for its workers), so N workers are N cores.
SINGLE_THREADED = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "ILC_THREADS")


@contextlib.contextmanager
def _single_threaded_children():
    """Spawned children inherit ``os.environ``: set the variables (unless the user did) for
    as long as the pool may start processes, then restore the parent's own."""
    saved = {name: os.environ.get(name) for name in SINGLE_THREADED}
    for name, value in saved.items():
        if value is None:
            os.environ[name] = "1"
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)


def _local(fn, blob, settings, points, todo, workers, started) -> Iterator[Outcome]:
    with _single_threaded_children():
        yield from _local_pool(fn, blob, settings, points, todo, workers, started)


def _local_pool(fn, blob, settings, points, todo, workers, started) -> Iterator[Outcome]:
    pool = _pool(workers)
    running: dict[Any, tuple[int, bool]] = {}  # future -> (point, run alone)
    alone: collections.deque = collections.deque()  # points to run again one at a time
    clean = False
    try:
        try:
            _check_loads(pool.submit(_load, blob).result(), fn)
        except BrokenProcessPool:
            raise InputError(
                "the local worker processes died on start-up (a script that runs a sweep "
                "needs `if __name__ == '__main__':`, as spawned processes import it)"
            ) from None
        if started:
            started(workers)
        while todo or alone or running:
            source, cap = (alone, 1) if alone else (todo, IN_FLIGHT_PER_WORKER * workers)
            broken: list[tuple[int, bool]] = []
            try:
                while source and len(running) < cap:
                    future = pool.submit(call_point, fn, settings, points[source[0]])
                    running[future] = (source.popleft(), source is alone)
            except BrokenProcessPool:  # a worker died since the last wait
                broken.append((source.popleft(), source is alone))
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                i, isolated = running.pop(future)
                try:
                    yield _outcome(i, *future.result())
                except BrokenProcessPool:
                    broken.append((i, isolated))
            if broken:  # every other running point failed with it: collect, restart the pool
                broken += [running.pop(f) for f in list(running)]
                for i, isolated in sorted(broken):
                    if isolated:
                        yield i, DIED, math.nan
                    else:
                        alone.append(i)
                _stop(pool, running, clean=False)
                pool = _pool(workers)
        clean = True
    finally:
        _stop(pool, running, clean)


def _dask(fn, blob, settings, points, todo, workers, scheduler, started, worker_wait, notify):
    import distributed  # a second to import: only for dask sweeps

    from ilc.sweep import dask_cluster as dc

    cluster = client = None
    try:
        if scheduler is None:
            cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True
            )
            client = distributed.Client(cluster, set_as_default=False)
            scheduler = cluster.scheduler_address
        else:
            client = dc.connect(distributed, scheduler, worker_wait)
        _check_loads(client.submit(_load, blob, pure=False).result(), fn)
        from ilc.sweep.model_shipment import ship

        ship(client, settings)  # a user's model file, to workers that lack it
        watch = dc.WorkerWatch(client, scheduler, worker_wait, notify)
        if started:
            started(watch.slots)

        def submit(i):
            return client.submit(call_point, fn, settings, points[i], pure=False)

        def outcome(future, i):
            return dc.result_of(future, i, distributed.KilledWorker, scheduler, DIED)

        yield from dc.collect(client, submit, todo, watch, outcome, IN_FLIGHT_PER_WORKER)
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close(timeout=dc.CLOSE_TIMEOUT_S)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()
