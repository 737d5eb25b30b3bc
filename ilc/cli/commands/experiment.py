"""``ilc experiment``: one experiment's studies, their figures and results.

The names it takes are the registered experiments (:mod:`ilc.experiments.registry`), in
report order: a new experiment module is a new name here too.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from ilc.cli.argtypes import add_subcommand, nonempty_path
from ilc.cli.commands.reproduce import check_what, status_tag
from ilc.core import paths
from ilc.core.jsonio import dumps
from ilc.experiments import registry
from ilc.experiments.records import Record

NAME = "experiment"
SUMMARY = "run one chapter's thesis experiments: figures and results"
ORDER = 110


def add_arguments(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``ilc experiment`` to the subparsers ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``ilc`` subparsers.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser, bound to :func:`run`.
    """
    names = registry.names()
    p = add_subcommand(sub, NAME, SUMMARY)
    p.add_argument("name", choices=names, help=f"the chapter: {', '.join(names)}")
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


def run(args: argparse.Namespace) -> int:
    """``ilc experiment``: one chapter's thesis experiments, their figures and results.

    Without ``--plot-dir`` the figures are drawn in a temporary folder that is removed
    afterwards; with it, every file written there is listed ("wrote F"; in JSON, "figures").

    Parameters
    ----------
    args : argparse.Namespace
        ``name``, ``plot_dir``, ``quick`` and ``json``.

    Returns
    -------
    int
        0 if every record is ``ok``, else 1.
    """
    plot_dir = None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")
    if plot_dir is None:
        with tempfile.TemporaryDirectory(prefix="ilc-experiment-") as tmp:
            records = registry.run(args.name, Path(tmp), quick=args.quick)
        written = None
    else:
        before = _file_times(plot_dir)
        paths.ensure_dir(plot_dir, "--plot-dir")
        records = registry.run(args.name, plot_dir, quick=args.quick)
        written = [str(f) for f, t in _file_times(plot_dir).items() if before.get(f) != t]
    if args.json:
        out = {"experiment": args.name, "results": [r.to_json() for r in records]}
        if written is not None:
            out["figures"] = written
        print(dumps(out, indent=2))
    else:
        _print_text(records, written)
    return 0 if all(r.ok for r in records) else 1


def _print_text(records: list[Record], written: list[str] | None) -> None:
    """One line per record, then the files written (or that none were kept)."""
    for r in records:
        thesis = "-" if r.thesis is None else r.thesis
        failed = f" -- check failed: {check_what(r)}" if check_what(r) and r.failed else ""
        print(
            f"{status_tag(r)} {r.section:>6}  {r.quantity}: "
            f"{r.reproduced} (thesis: {thesis}){failed}"
        )
    for f in written or ():
        print(f"wrote {f}")
    if written is None:
        print("figures not kept (drawn in a temporary folder; give --plot-dir to keep them)")


def _file_times(folder: Path) -> dict[Path, tuple[int, int]]:
    """``{path: (mtime_ns, size)}`` of the files under ``folder`` (none if it is missing)."""
    root = Path(folder)
    if not root.is_dir():
        return {}
    return {
        f: (f.stat().st_mtime_ns, f.stat().st_size) for f in sorted(root.rglob("*")) if f.is_file()
    }
