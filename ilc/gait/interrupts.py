"""Interrupts during an IPOPT solve, which CasADi swallows, recorded and raised after it.

CasADi checks for signals between IPOPT's iterations; a ``KeyboardInterrupt`` raised there
(by ^C, or by the SIGTERM handler of :mod:`ilc.cli.main`) is caught inside CasADi, which
warns ``KeyboardInterruptException`` and returns ``NonIpopt_Exception_Thrown`` as if the
solve had merely failed. :func:`watch_interrupts` wraps the Python handlers of SIGINT and
SIGTERM during the solve so that the signal is recorded; :meth:`InterruptWatch.check` then
raises :class:`KeyboardInterrupt`, and the run ends as interrupted instead of writing an
unconverged gait or reporting a failure that did not happen.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

# What IPOPT returns when an exception (our interrupt) ended its solve from a callback.
INTERRUPTED_STATUSES = ("NonIpopt_Exception_Thrown", "User_Requested_Stop")
WATCHED = (signal.SIGINT, signal.SIGTERM)


class InterruptWatch:
    """The signal received while watching (``None`` if none)."""

    def __init__(self) -> None:
        self.received: int | None = None

    def check(self, status: str | None = None) -> None:
        """Raise :class:`KeyboardInterrupt` if a signal came while watching.

        Parameters
        ----------
        status : str, optional
            IPOPT's return status, named in the message.
        """
        if self.received is not None:
            name = signal.Signals(self.received).name
            raise KeyboardInterrupt(f"{name} received" + (f" (IPOPT: {status})" if status else ""))


def _wrapped(watch: InterruptWatch, previous):
    def handler(signum, frame):
        watch.received = signum
        previous(signum, frame)  # raises KeyboardInterrupt (^C, ilc's SIGTERM handler)

    return handler


@contextlib.contextmanager
def watch_interrupts() -> Iterator[InterruptWatch]:
    """Record SIGINT and SIGTERM while the block runs, each still handled as before.

    Only signals with a Python handler are watched (a default SIGTERM ends the process
    anyway, an ignored one is ignored); off the main thread nothing is watched, since
    signals are handled there and cannot reach a solve on another thread.
    """
    watch = InterruptWatch()
    if threading.current_thread() is not threading.main_thread():
        yield watch
        return
    previous = {}
    for sig in WATCHED:
        handler = signal.getsignal(sig)
        if callable(handler):
            previous[sig] = handler
            signal.signal(sig, _wrapped(watch, handler))
    try:
        yield watch
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
