"""What every command does with its output: figure folders, figures, the ``--animate`` GIF of
the walking commands, the closing lines, a reader that closed the pipe early, and an
interrupt while printing (:func:`interrupts_deferred`).

A figure or an animation that fails never loses the printed result: the failure is returned,
printed after the result, and ends the command with exit status 2 (:func:`finish`).
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

from ilc.core import paths
from ilc.errors import InputError

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


def plot_dir(args):
    """The checked ``--plot-dir`` folder, or ``None`` when none was asked for."""
    return None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")


def write_figures(out: dict, make: Callable[[], list]) -> str | None:
    """``out["figures"] = make()``; a failure is returned, not raised, so that the computed
    result is still printed."""
    try:
        out["figures"] = [str(p) for p in make()]
    except (InputError, OSError) as exc:
        out["figures"] = []
        return str(exc)
    return None


def animation_path(args):
    """The checked ``--animate`` path (a writable ``.gif``), or ``None``; before computing."""
    if args.animate is None:
        return None
    path = paths.output_file(args.animate, "--animate")
    if path.suffix.lower() != ".gif":
        raise InputError(f"--animate must name a .gif file, got {args.animate!r}")
    try:
        from ilc.plots import animation  # noqa: F401
    except ImportError as exc:
        raise InputError(
            f"--animate needs ilc.plots.animation, which cannot be loaded: {exc}"
        ) from None
    return path


def write_animation(out, model: WalkerModel, walk, params, path, title):
    """``out["animation"]`` = the GIF of ``walk``; a failure is returned (as for figures)."""
    from ilc.plots import animation

    if not walk.steps:
        out["animation"] = None
        return f"--animate: no completed step to animate, {path} not written"
    try:
        written = animation.animate_walk(model, walk, params, path, title=title)
    except (InputError, OSError) as exc:
        out["animation"] = None
        return str(exc)
    out["animation"] = str(written)
    return None


def join_errors(*errors: str | None) -> str | None:
    """The failures that happened, joined by ``; ``, or ``None``."""
    return "; ".join(e for e in errors if e) or None


def finish(command: str, out: dict, figure_error: str | None, as_json: bool) -> int | None:
    """Say which figures were written (in JSON they are listed already); exit 2 if one failed."""
    if not as_json:
        for f in out.get("figures", []) + [out.get("animation")] * bool(out.get("animation")):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc {command}: error: {figure_error}", file=sys.stderr)
        return 2
    return None


def quiet_broken_pipe() -> int:
    """A reader that closed the pipe early (``ilc ... | head``) is not an error: exit 0.

    Standard output is pointed at ``os.devnull`` so that the interpreter's final flush does
    not fail again.
    """
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[Callable[[], bool]]:
    """Within the block SIGINT and SIGTERM only set a flag; yields the function that reads it.

    A command that prints its result runs the printing here, checks the flag between
    records and, once set, closes its output validly (the records so far) and exits 130. The
    handlers before the block come back after it. Outside the main thread (where signals
    cannot be caught) the flag never rises.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return
    caught: list[int] = []

    def note(signum, frame):
        caught.append(signum)

    previous = {sig: signal.signal(sig, note) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield lambda: bool(caught)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
