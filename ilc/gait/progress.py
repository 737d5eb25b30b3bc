"""IPOPT's progress during a long solve: iteration, objective and infeasibility, on a stream.

A solve of thousands of intervals runs for minutes; :func:`iteration_reporter` gives the
:meth:`casadi.Opti.callback` that writes a line such as
``[optimise-gait] IPOPT iteration 40: objective 39.61, infeasibility 2.3e-05`` once the
solve has run ``after_s`` seconds, then at most every ``every_s`` seconds, so a short solve
stays silent and a long one shows that it is alive.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TextIO

import numpy as np

AFTER_S = 2.0  # silent for solves shorter than this
EVERY_S = 2.0  # at most one line per this many seconds


def infeasibility(g, lbg, ubg) -> float:
    """The largest constraint violation ``max(lbg - g, g - ubg, 0)``."""
    g, lbg, ubg = (np.asarray(v, dtype=float).ravel() for v in (g, lbg, ubg))
    return float(max(np.max(lbg - g, initial=0.0), np.max(g - ubg, initial=0.0)))


def iteration_reporter(
    opti,
    stream: TextIO,
    label: str = "optimise-gait",
    after_s: float | None = None,
    every_s: float | None = None,
) -> Callable[[int], None]:
    """The callback ``report(i)`` for ``opti.callback``: one throttled line per call.

    Parameters
    ----------
    opti : casadi.Opti
        The problem being solved (its current iterate is read through ``opti.debug``).
    stream : file
        Where the lines go (stderr: stdout stays the command's output).
    label : str
        Shown in brackets at the start of each line.
    after_s, every_s : float, optional
        Silent before ``after_s`` seconds; then at most one line per ``every_s`` seconds
        (defaults :data:`AFTER_S`, :data:`EVERY_S`, read at each call).
    """
    start = time.monotonic()
    last = {"t": -float("inf")}

    def report(i: int) -> None:
        now = time.monotonic()
        first = AFTER_S if after_s is None else after_s
        gap = EVERY_S if every_s is None else every_s
        if now - start < first or now - last["t"] < gap:
            return
        last["t"] = now
        value = opti.debug.value
        obj = float(np.asarray(value(opti.f)).ravel()[0])
        viol = infeasibility(value(opti.g), value(opti.lbg), value(opti.ubg))
        stream.write(
            f"[{label}] IPOPT iteration {i}: objective {obj:.6g}, infeasibility {viol:.2e}\n"
        )
        stream.flush()

    return report
