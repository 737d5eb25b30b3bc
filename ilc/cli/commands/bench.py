"""``ilc bench``: the thin entry to the top-level :mod:`benchmarks` (not runtime).

The options, the run and the names ``--only`` takes are :mod:`benchmarks.cli`'s, shared with
``python -m benchmarks``. Building the parser reads the group names from
:mod:`benchmarks.registry` without importing a benchmark.
"""

from __future__ import annotations

import argparse

from benchmarks import cli as benchmarks_cli
from ilc.cli.argtypes import add_subcommand

NAME = "bench"
SUMMARY = benchmarks_cli.SUMMARY
ORDER = 120


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc bench`` to the subparsers ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``ilc`` parser's subparsers.

    Returns
    -------
    argparse.ArgumentParser
        The ``bench`` subparser, bound to :func:`run`.
    """
    p = add_subcommand(sub, NAME, SUMMARY, epilog=benchmarks_cli.epilog())
    benchmarks_cli.add_options(p)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc bench``: compiled code timed against the baselines, as a table or JSON.

    Returns
    -------
    int
        The exit status, 0; bad ``--only`` names raise :class:`~ilc.errors.InputError`.
    """
    return benchmarks_cli.run(args)
