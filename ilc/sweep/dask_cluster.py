"""A sweep's points on a :mod:`dask.distributed` cluster, and the cluster's faults in one line.

The points are submitted a few per worker thread at a time and collected as they finish,
polling every :data:`POLL_S` seconds so that the state of the cluster is watched while it
computes:

- a scheduler address of another form than ``PROTOCOL://HOST:PORT`` is refused before
  anything is imported, and an unreachable one within :data:`CONNECT_TIMEOUT_S` seconds
  (:func:`check_address`, :func:`connect`);
- a scheduler that goes away (killed, its connection lost) ends the run with
  :class:`ClusterLost`, whose one line the caller completes with where the finished rows are
  kept and how to resume;
- a cluster without a worker is reported once (``notify``), and after ``worker_wait``
  seconds without one (default :data:`WORKER_WAIT_S`; ``math.inf`` waits for ever) ends the
  run with :class:`ClusterLost` too; workers that come back continue the run;
- an interrupt (SIGINT, SIGTERM) that lands while a point is being submitted is held until
  the submission is complete (:func:`deferred_interrupt`), so that no half-made future is left
  to fail in its finaliser.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import math
import re
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

from ilc.errors import InputError

PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")
CONNECT_TIMEOUT_S = 5.0
WORKER_WAIT_S = 120.0
POLL_S = 1.0
TICK_S = 0.05  # without completion callbacks: how often the futures are looked at
WORKERS_CHECK_S = 2.0
CLOSE_TIMEOUT_S = 5.0
#: What a future raises once its scheduler is gone (distributed's FutureCancelledError is a
#: concurrent.futures one; its event loop's is asyncio's, a BaseException).
CANCELLED = (asyncio.CancelledError, concurrent.futures.CancelledError)
_ADDRESS = re.compile(
    r"(?P<proto>[a-z]+)://(?P<host>\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.\-]+):(?P<port>\d{1,5})"
)


class ClusterLost(RuntimeError):
    """The cluster stopped running the sweep's points: its scheduler went away, or it had no
    worker for longer than the wait. The finished rows are kept; running again resumes."""


def check_address(scheduler: Any, name: str = "scheduler") -> str:
    """``scheduler`` if it is ``PROTOCOL://HOST:PORT`` (``tcp``, ``tls``, ``ws``, ``wss``,
    ``ucx``; a port in 1..65535) or ``inproc://...``; else :class:`InputError` naming
    ``name``."""
    text = scheduler if isinstance(scheduler, str) else ""
    if text.startswith("inproc://") and len(text) > len("inproc://"):
        return text
    match = _ADDRESS.fullmatch(text)
    if match is None or match["proto"] not in PROTOCOLS or not 1 <= int(match["port"]) <= 65535:
        raise InputError(
            f"{name} must be an address like tcp://HOST:PORT "
            f"({', '.join(PROTOCOLS)} or inproc), got {scheduler!r}"
        )
    return text


def probe(scheduler: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Open and close a TCP connection to the scheduler: one line at once if none listens."""
    match = _ADDRESS.fullmatch(scheduler)
    if match is None or match["proto"] == "ucx":
        return
    host = match["host"].strip("[]")
    try:
        socket.create_connection((host, int(match["port"])), timeout=timeout).close()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InputError(f"cannot reach the dask scheduler at {scheduler}: {why}") from None


def connect(distributed, scheduler: str, worker_wait: float = WORKER_WAIT_S):
    """A client of the scheduler, once it has a worker (waiting ``worker_wait`` seconds).

    Raises
    ------
    InputError
        If the address is malformed or nothing answers there within
        :data:`CONNECT_TIMEOUT_S` seconds.
    ClusterLost
        If no worker joins within ``worker_wait`` seconds.
    """
    check_address(scheduler)
    probe(scheduler, CONNECT_TIMEOUT_S)
    try:
        client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        why = " ".join(str(exc).split())[:200] or type(exc).__name__
        raise InputError(f"cannot reach the dask scheduler at {scheduler}: {why}") from None
    try:
        client.wait_for_workers(1, timeout=None if math.isinf(worker_wait) else worker_wait)
    except (TimeoutError, OSError):
        with contextlib.suppress(Exception):
            client.close(timeout=CLOSE_TIMEOUT_S)
        raise ClusterLost(
            f"no dask worker joined the scheduler at {scheduler} within {worker_wait:g} s"
        ) from None
    return client


@contextlib.contextmanager
def deferred_interrupt():
    """Hold SIGINT and SIGTERM for the block's duration, then deliver them as they would
    have been (a no-op outside the main thread, where signals cannot be caught)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        previous[signum] = signal.signal(signum, lambda s, _frame: caught.append(s))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        for signum in caught[:1]:
            signal.raise_signal(signum)


class WorkerWatch:
    """The cluster's worker threads, checked every :data:`WORKERS_CHECK_S` seconds.

    ``slots`` is the number of points to keep submitted for (at least one); :meth:`check`
    reports a cluster without workers through ``notify`` and raises :class:`ClusterLost`
    once it has had none for ``worker_wait`` seconds, or when the scheduler stops answering.
    """

    def __init__(self, client, scheduler: str, worker_wait: float, notify=None):
        self.client, self.scheduler = client, scheduler
        self.worker_wait, self.notify = float(worker_wait), notify
        self.slots, self._checked, self._since = 1, -math.inf, None
        self.check(force=True)

    def _threads(self) -> int:
        try:
            return sum(self.client.nthreads(callback_timeout=CONNECT_TIMEOUT_S).values())
        except (OSError, TimeoutError, *CANCELLED) as exc:
            raise ClusterLost(
                f"lost the dask scheduler at {self.scheduler} ({type(exc).__name__})"
            ) from None

    def check(self, force: bool = False) -> None:
        """Update ``slots``; act on a cluster without workers (see the class)."""
        now = time.monotonic()
        if not force and now - self._checked < WORKERS_CHECK_S:
            return
        self._checked, threads = now, self._threads()
        if threads:
            if self._since is not None and self.notify:
                self.notify(f"dask workers are back at {self.scheduler}; continuing")
            self.slots, self._since = threads, None
            return
        if self._since is None:
            self._since = now
            if self.notify:
                wait = "for ever" if math.isinf(self.worker_wait) else f"{self.worker_wait:g} s"
                self.notify(f"no dask workers at {self.scheduler}; waiting {wait} for one")
        elif now - self._since > self.worker_wait:
            raise ClusterLost(f"no dask workers at {self.scheduler} for {self.worker_wait:g} s")


def _finished(futures: list, ready: threading.Event) -> list:
    """The futures done (finished, failed or cancelled) within :data:`POLL_S` seconds; a
    future's completion sets ``ready``, which wakes the wait at once."""
    end = time.monotonic() + POLL_S
    while True:
        ready.clear()
        done = [f for f in futures if f.done()]
        if done or time.monotonic() > end:
            return done
        ready.wait(TICK_S)


def _on_done(future, ready: threading.Event) -> None:
    """Set ``ready`` when ``future`` completes (if it can say so)."""
    add = getattr(future, "add_done_callback", None)
    if add is not None:
        add(lambda _future: ready.set())


def collect(
    client,
    submit: Callable[[int], Any],
    todo,
    watch: WorkerWatch,
    outcome: Callable[[Any, int], tuple],
    in_flight: int,
) -> Iterator[tuple]:
    """Submit the points ``todo`` (a deque of indices) a few at a time and yield
    ``outcome(future, i)`` for each as it finishes; cancel what runs when stopped.

    ``submit(i)`` makes point ``i``'s future (a :class:`distributed.Future`).
    """
    running: dict[Any, tuple[Any, int]] = {}
    ready = threading.Event()
    try:
        while todo or running:
            while todo and len(running) < in_flight * watch.slots:
                with deferred_interrupt():
                    future = submit(todo[0])
                    running[future.key] = (future, todo.popleft())
                _on_done(future, ready)
            for future in _finished([f for f, _ in running.values()], ready):
                _, i = running.pop(future.key)
                yield outcome(future, i)
            watch.check()
    finally:
        if running:
            with contextlib.suppress(Exception):
                client.cancel([f for f, _ in running.values()])


def result_of(future, i: int, killed_worker: type, scheduler: str, died: str) -> tuple:
    """``(i, result or error text, seconds)`` of a finished future.

    A point whose worker was killed is its error ``died``; a future cancelled because the
    scheduler went away raises :class:`ClusterLost`.
    """
    try:
        result, error, wall = future.result()
    except killed_worker:
        return i, died, math.nan
    except (*CANCELLED, OSError) as exc:
        raise ClusterLost(
            f"the dask scheduler at {scheduler} went away ({type(exc).__name__})"
        ) from None
    return i, (error if result is None else result), wall
