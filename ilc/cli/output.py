"""What every command does with its output: figure folders, figures, and the closing lines."""

from __future__ import annotations

import sys
from typing import Callable, Dict, List, Optional

from ilc.core import paths
from ilc.errors import InputError


def plot_dir(args):
    """The checked ``--plot-dir`` folder, or ``None`` when none was asked for."""
    return None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")


def write_figures(out: Dict, make: Callable[[], List]) -> Optional[str]:
    """``out["figures"] = make()``; a failure is returned, not raised, so that the computed
    result is still printed."""
    try:
        out["figures"] = [str(p) for p in make()]
    except (InputError, OSError) as exc:
        out["figures"] = []
        return str(exc)
    return None


def finish(command: str, out: Dict, figure_error: Optional[str], as_json: bool) -> Optional[int]:
    """Say which figures were written (in JSON they are listed already); exit 2 if one failed."""
    if not as_json:
        for f in out.get("figures", []) + [out.get("animation")] * bool(out.get("animation")):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc {command}: error: {figure_error}", file=sys.stderr)
        return 2
    return None
