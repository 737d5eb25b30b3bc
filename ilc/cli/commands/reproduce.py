"""``ilc reproduce``: the main job, every thesis experiment with its report."""

from __future__ import annotations

import argparse

from ilc.cli.argtypes import add_subcommand, nonempty_path
from ilc.core import paths
from ilc.experiments.records import Record, as_records

NAME = "reproduce"
SUMMARY = "the main job: every thesis experiment of chapters 3-6, with a report"
ORDER = 100


def add_arguments(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``ilc reproduce`` to the subparsers ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``ilc`` subparsers.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser, bound to :func:`run`.
    """
    p = add_subcommand(sub, NAME, SUMMARY)
    p.add_argument(
        "--out",
        type=nonempty_path,
        required=True,
        help=(
            "output folder: new, empty, or an earlier report of this program (replaced atomically)"
        ),
    )
    p.add_argument("--quick", action="store_true", help="fewer trials and steps (under a minute)")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc reproduce``: every thesis experiment of chapters 3-6, with a report.

    Prints the headline (:func:`ilc.report.report.headline`, when the report has one), the
    report's paths and every failed check.

    Parameters
    ----------
    args : argparse.Namespace
        ``out`` and ``quick``.

    Returns
    -------
    int
        0 if every record is ``ok``, else 1.
    """
    from ilc.report import report as report
    from ilc.report import reproduce

    out_dir = paths.output_dir(args.out, "--out")
    records = as_records(reproduce.run(out_dir, quick=args.quick))
    ok = sum(r.ok for r in records)
    headline = getattr(report, "headline", None)
    files = f"{out_dir / 'report.html'}, {out_dir / 'report.md'}, {out_dir / 'results.json'}"
    if headline is not None:
        print(headline(records))
        print(f"report: {files}")
    else:
        print(f"{ok} of {len(records)} results reproduced; report: {files}")
    for r in records:
        if r.failed:
            print(
                f"  FAILED [{r.section}] {r.quantity}: {r.reproduced} ({check_what(r) or r.note})"
            )
    return 0 if ok == len(records) else 1


def check_what(record: Record) -> str:
    """What the record's check checked (empty without a check)."""
    return record.check.what if record.check is not None else ""


def status_tag(record: Record) -> str:
    """``[match]``, ``[differs]``, ``[observed]``, or ``[FAILED]`` for a failed check; records
    without a ``status`` (older ones) fall back to ``[ok]`` / ``[FAIL]``."""
    if record.failed:
        return "[FAILED]" if record.status is not None else "[FAIL]"
    return f"[{record.status or 'ok'}]"
