"""``ilc plot-sweep``: the figure of a sweep's results file, computing nothing.

The parser and handler are :mod:`ilc.cli.commands_sweep`'s (through
:func:`ilc.cli.sweep_parsers.add_sweep_parser`).
"""

from __future__ import annotations

import argparse

from ilc.cli.sweep_parsers import add_sweep_parser

NAME = "plot-sweep"
SUMMARY = "heat map or scatter plot of a sweep's results"
ORDER = 60


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc plot-sweep`` to the subparsers ``sub``."""
    p = add_sweep_parser(sub, NAME)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc plot-sweep FILE --out PNG``: see :func:`ilc.cli.commands_sweep.cmd_plot_sweep`."""
    from ilc.cli.commands_sweep import cmd_plot_sweep

    return cmd_plot_sweep(args)
