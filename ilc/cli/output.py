"""What every command does with its output: figure folders, figures, the closing lines, and
a reader that closed the pipe early."""

from __future__ import annotations

import sys
from collections.abc import Callable

from ilc.core import paths
from ilc.errors import InputError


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
