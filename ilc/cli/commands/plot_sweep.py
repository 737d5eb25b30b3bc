"""``ilc plot-sweep``: the figure of a sweep's results file, computing nothing."""

from __future__ import annotations

import argparse

from ilc.cli.argtypes import add_subcommand, nonempty_path

NAME = "plot-sweep"
SUMMARY = "heat map or scatter plot of a sweep's results"
ORDER = 60


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc plot-sweep`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY)
    p.add_argument("file", type=nonempty_path, help="a results file of ilc sweep")
    p.add_argument("--out", type=nonempty_path, required=True, help="the figure (.png)")
    p.add_argument("--x", type=column, help="the x column (default: the first coordinate)")
    p.add_argument("--y", type=column, help="the y column (default: the second coordinate)")
    p.add_argument("--z", type=column, help="the colour column (default by kind)")
    p.set_defaults(func=run)
    return p


def column(text: str) -> str:
    """A column's name: not empty (which one a sweep has is checked against its file)."""
    if not str(text).strip():
        raise argparse.ArgumentTypeError(f"must name a column of the sweep, got {text!r}")
    return text


def run(args: argparse.Namespace) -> int:
    """``ilc plot-sweep FILE --out PNG``: the figure of a finished (or partial) sweep."""
    from ilc.core.paths import output_path
    from ilc.plots.sweep import figure_path, plot_sweep
    from ilc.sweep.store import read_sweep

    output_path(args.file, "sweep file")  # a name read is as checked as one written: UTF-8, no loop
    out = figure_path(args.out, args.file, "--out")  # before reading: nothing is drawn
    settings, table = read_sweep(args.file)
    path = plot_sweep(settings, table.to_pylist(), out, args.x, args.y, args.z, args.file)
    print(f"wrote {path}")
    return 0
