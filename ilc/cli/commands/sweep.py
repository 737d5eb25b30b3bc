"""``ilc sweep gains|walk-gains|uncertainty``: many independent runs, streamed to Parquet.

The parser and handler are :mod:`ilc.cli.commands_sweep`'s (through
:func:`ilc.cli.sweep_parsers.add_sweep_parser`).
"""

from __future__ import annotations

import argparse

from ilc.cli.sweep_parsers import add_sweep_parser

NAME = "sweep"
SUMMARY = "many independent runs on local processes or a Dask cluster, streamed to Parquet"
ORDER = 50


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc sweep`` and its kinds to the subparsers ``sub``."""
    p = add_sweep_parser(sub, NAME)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc sweep KIND``: see :func:`ilc.cli.commands_sweep.cmd_sweep`."""
    from ilc.cli.commands_sweep import cmd_sweep

    return cmd_sweep(args)
