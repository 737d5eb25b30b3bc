"""``ilc bench``: the thin entry to the top-level :mod:`benchmarks` (not runtime)."""

from __future__ import annotations

import argparse
import textwrap

from ilc.cli.argtypes import add_subcommand
from ilc.core.jsonio import dumps
from ilc.errors import InputError

NAME = "bench"
SUMMARY = "time compiled code against the baselines a user would write"
ORDER = 120


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc bench`` to the subparsers ``sub``."""
    p = add_subcommand(
        sub,
        NAME,
        SUMMARY,
        epilog=textwrap.fill("benchmark names (--only): " + bench_names(), 78),
    )
    p.add_argument("--json", action="store_true", help='print JSON: {"benchmarks": [...]}')
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for smoke tests)")
    p.add_argument(
        "--only",
        action="append",
        metavar="NAME",
        help="run only this group or entry (repeatable; names below; default: all)",
    )
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    """``ilc bench``: compiled code timed against the baselines, as a table or JSON."""
    from benchmarks import suite as bench

    for name in args.only or ():
        try:
            bench.group_of(name)
        except InputError:
            raise InputError(f"unknown benchmark {name!r}; {bench_names()}") from None
    results = bench.run(
        quick=args.quick, only=args.only, log=(lambda s: None) if args.json else print
    )
    if args.json:
        print(dumps({"benchmarks": results}, indent=2))
    else:
        print(bench.format_table(results))
    return 0


def bench_names() -> str:
    """The names ``ilc bench --only`` takes: its groups, and the entries' names or stems."""
    from benchmarks.suite import BENCHMARKS, ENTRY_GROUPS

    stems = ", ".join(f"{stem}*" for stem, _ in ENTRY_GROUPS if stem not in BENCHMARKS)
    return (
        f"choose a group ({', '.join(BENCHMARKS)}) or an entry, whose name starts with a "
        f"group's or with one of: {stems} (e.g. dynamics_batch, walk_100)"
    )
