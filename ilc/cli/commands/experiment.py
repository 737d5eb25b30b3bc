"""``ilc experiment``: one chapter's thesis experiments, their figures and results."""

from __future__ import annotations

import argparse
from typing import Dict

from ilc.cli.argtypes import add_subcommand, nonempty_path
from ilc.cli.commands.reproduce import _check_what, _failed, _status_tag
from ilc.core import paths
from ilc.core.jsonio import dumps
from ilc.experiments import EXPERIMENTS

NAME = "experiment"
SUMMARY = "run one chapter's thesis experiments: figures and results"
ORDER = 110


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc experiment`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY)
    p.add_argument("name", choices=EXPERIMENTS, help=f"the chapter: {', '.join(EXPERIMENTS)}")
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="where the figures go, named after the thesis figures (default: they are drawn "
        "in a temporary folder that is removed afterwards)",
    )
    p.add_argument("--quick", action="store_true", help="fewer steps")
    p.add_argument("--json", action="store_true", help="print the result records as JSON")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """``ilc experiment``: one chapter's thesis experiments, their figures and results.

    Without ``--plot-dir`` the figures are drawn in a temporary folder that is removed
    afterwards; with it, every file written there is listed ("wrote F"; in JSON, "figures").
    """
    import importlib
    import tempfile
    from pathlib import Path

    plot_dir = None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")
    module = importlib.import_module(f"ilc.experiments.{args.name}")
    if plot_dir is None:
        with tempfile.TemporaryDirectory(prefix="ilc-experiment-") as tmp:
            records = module.run(Path(tmp), quick=args.quick)
        written = None
    else:
        before = _file_times(plot_dir)
        paths.ensure_dir(plot_dir, "--plot-dir")
        records = module.run(plot_dir, quick=args.quick)
        written = [str(f) for f, t in _file_times(plot_dir).items() if before.get(f) != t]
    if args.json:
        out = {"experiment": args.name, "results": records}
        if written is not None:
            out["figures"] = written
        print(dumps(out, indent=2))
    else:
        for r in records:
            thesis = "-" if r["thesis"] is None else r["thesis"]
            failed = f" -- check failed: {_check_what(r)}" if _check_what(r) and _failed(r) else ""
            print(
                f"{_status_tag(r)} {r['section']:>6}  {r['quantity']}: "
                f"{r['reproduced']} (thesis: {thesis}){failed}"
            )
        for f in written or ():
            print(f"wrote {f}")
        if written is None:
            print("figures not kept (drawn in a temporary folder; give --plot-dir to keep them)")
    return 0 if all(r["ok"] for r in records) else 1


def _file_times(folder) -> Dict:
    """``{path: (mtime_ns, size)}`` of the files under ``folder`` (none if it is missing)."""
    from pathlib import Path

    root = Path(folder)
    if not root.is_dir():
        return {}
    return {
        f: (f.stat().st_mtime_ns, f.stat().st_size) for f in sorted(root.rglob("*")) if f.is_file()
    }
