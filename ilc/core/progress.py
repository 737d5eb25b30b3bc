"""Progress bars for long runs, on stderr.

On a terminal the bar is redrawn in place at most ten times a second; in a log (not a TTY)
a line is written every 10 % or every ``every_s`` seconds, whichever comes first, so a long
run in CI or under ``nohup`` still shows that it is alive.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO


def progress_bar(
    label: str, stream: TextIO | None = None, every_s: float = 5.0
) -> Callable[..., None]:
    """``show(done, total, note="")``: draw ``[label] [####....] done/total  note``.

    Parameters
    ----------
    label : str
        Shown in brackets at the start of the line.
    stream : file, optional
        Where to write (default: ``sys.stderr`` at the time of the call).
    every_s : float
        Off a terminal, the longest time between two lines.
    """
    stream = sys.stderr if stream is None else stream
    tty = getattr(stream, "isatty", lambda: False)()
    last = {"tenth": -1, "t": 0.0}

    def show(done: int, total: int, note: str = "") -> None:
        now, tenth = time.monotonic(), 10 * done // max(total, 1)
        due = (now - last["t"] >= (0.1 if tty else every_s)) or (not tty and tenth != last["tenth"])
        if not due and done != total:
            return
        last.update(tenth=tenth, t=now)
        filled = 30 * done // max(total, 1)
        line = f"[{label}] [{'#' * filled}{'.' * (30 - filled)}] {done}/{total}"
        if note:
            line += f"  {note}"
        stream.write(("\r" + line + ("\n" if done == total else "")) if tty else line + "\n")
        stream.flush()

    return show
