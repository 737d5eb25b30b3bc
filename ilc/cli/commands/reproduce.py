"""``ilc reproduce``: the main job, every thesis experiment with its report."""

from __future__ import annotations

import argparse
from typing import Dict

from ilc.cli.argtypes import add_subcommand, nonempty_path
from ilc.core import paths

NAME = "reproduce"
SUMMARY = "the main job: every thesis experiment of chapters 3-6, with a report"
ORDER = 100


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc reproduce`` to the subparsers ``sub``."""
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


def run(args) -> int:
    """``ilc reproduce``: every thesis experiment of chapters 3-6, with a report.

    Prints the headline (:func:`ilc.report.report.headline`, when the report has one), the
    report's paths and every failed check.
    """
    from ilc.report import report as report
    from ilc.report.reproduce import run

    out_dir = paths.output_dir(args.out, "--out")
    records = run(out_dir, quick=args.quick)
    ok = sum(r["ok"] for r in records)
    headline = getattr(report, "headline", None)
    files = f"{out_dir / 'report.html'}, {out_dir / 'report.md'}, {out_dir / 'results.json'}"
    if headline is not None:
        print(headline(records))
        print(f"report: {files}")
    else:
        print(f"{ok} of {len(records)} results reproduced; report: {files}")
    for r in records:
        if _failed(r):
            print(
                f"  FAILED [{r['section']}] {r['quantity']}: {r['reproduced']} "
                f"({_check_what(r) or r.get('note', '')})"
            )
    return 0 if ok == len(records) else 1


def _failed(record: Dict) -> bool:
    """A failed check, or (records without checks) a result that is not ``ok``."""
    check = record.get("check")
    if isinstance(check, dict) and "passed" in check:
        return not check["passed"]
    return not record["ok"]


def _check_what(record: Dict) -> str:
    check = record.get("check")
    return str(check.get("what") or "") if isinstance(check, dict) else ""


def _status_tag(record: Dict) -> str:
    """``[match]``, ``[differs]``, ``[observed]``, or ``[FAILED]`` for a failed check; records
    without a ``status`` fall back to ``[ok]`` / ``[FAIL]``."""
    if _failed(record):
        return "[FAILED]" if "status" in record else "[FAIL]"
    return f"[{record.get('status') or 'ok'}]"
