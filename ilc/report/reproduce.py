"""``ilc reproduce --out DIR [--quick]``: every thesis experiment of chapters 3-6, one report.

Output: ``DIR/figures/*.png`` (named after the thesis figures), ``DIR/results.json`` (one
record per reproduced quantity), ``DIR/report.md``, a self-contained ``DIR/report.html`` and
the marker ``DIR/.ilc-report.json`` that lists what this program wrote.

Everything is written into a temporary folder ``.DIR.tmp-*`` beside ``DIR`` and renamed into
place at the end, so a crash never leaves a half-written report. An existing ``DIR`` is
replaced only if it is empty or provably an earlier report (a valid marker, and nothing the
marker does not list); the current folder, home, ``/``, ancestors of the current folder and
folders holding a project are never replaced. These checks run before any experiment. The
check-and-replace step holds a lock file ``.DIR.lock`` so that concurrent runs do not race.
Leftovers of killed runs (``.DIR.tmp-*``, ``.DIR.old-*`` carrying our markers, with a dead
owner) are removed at the next start.

An experiment that raises is recorded as failed, with its error, and the others still run.
SIGINT or SIGTERM at any moment (also inside IPOPT or another library that swallows it)
ends the run with :class:`KeyboardInterrupt` before the swap: the build folder is removed
and an earlier report is left as it was.
Results are deterministic: no timings or paths go into ``results.json``.

This module is the job (running the experiments, writing the report); the folder safety
(markers, lock, replacement, leftovers) lives in :mod:`ilc.report.folder`.
"""

from __future__ import annotations

import contextlib
import os
import socket
import sys
import tempfile
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

from ilc import __version__
from ilc.core.paths import ensure_dir
from ilc.experiments import registry
from ilc.experiments.records import Record, record
from ilc.gait.interrupts import watch_interrupts
from ilc.report import report as report
from ilc.report.folder import (
    KIND,
    MARKER,
    PROGRAM,
    TMP_MARKER,
    check_replaceable,
    check_target,
    listing,
    locked,
    os_error,
    remove_stale,
    remove_tree,
    swap,
    write_json,
)


def _progress(
    i: int,
    n: int,
    name: str,
    stream: TextIO = sys.stderr,
    done: float | None = None,
    failed: bool = False,
) -> None:
    filled = int(30 * (i + (1 if done is not None else 0)) / n)
    bar = "#" * filled + "." * (30 - filled)
    status = "running" if done is None else ("FAILED" if failed else f"done in {done:.1f} s")
    stream.write(f"[reproduce] [{bar}] {i + 1}/{n} {name}: {status}\n")
    stream.flush()


def run(
    out_dir: str | os.PathLike,
    quick: bool = False,
    experiments: Sequence[str] | None = None,
    stream: TextIO = sys.stderr,
) -> list[Record]:
    """Run ``experiments`` and write their report to ``out_dir``, replacing an earlier one.

    Parameters
    ----------
    out_dir : str or os.PathLike
        The report folder. It must be new, empty, or an earlier report of this program.
    quick : bool
        Fewer trials and steps.
    experiments : sequence of str or None
        The experiments to run, by name (see :func:`ilc.experiments.registry.run`); ``None``:
        every registered one, in report order. The report shows every registered section
        either way.
    stream : file-like
        Where progress lines go.

    Returns
    -------
    list of Record
        One record per reproduced quantity, each with its ``experiment``.

    Raises
    ------
    OutputPathError
        ``out_dir`` is unusable or not safe to replace (raised before any experiment runs),
        or the report cannot be written; an old report is then left in place.
    """
    if experiments is None:
        experiments = registry.names()
    out = check_target(out_dir)  # every check runs before the first experiment
    try:
        ensure_dir(out.parent, "folder")
        with locked(out):
            remove_stale(out, stream)
            check_replaceable(out)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    except OSError as exc:
        raise os_error(exc, out) from None
    old = None
    try:
        # First thing: mark the build folder as ours and alive, for the stale-leftover cleanup.
        write_json(tmp / TMP_MARKER, {"pid": os.getpid(), "host": socket.gethostname()})
        with watch_interrupts() as interrupts:  # also one a library swallowed
            records, durations = _run_experiments(tmp / "figures", quick, experiments, stream)
            _write_report(tmp, records, quick, durations)
            interrupts.check()  # an interrupted run never replaces a report
        with locked(out):
            check_replaceable(out)  # it may have changed while we computed
            old = swap(tmp, out)
            with contextlib.suppress(OSError):  # harmless if left: a report may hold it
                (out / TMP_MARKER).unlink()
    except BaseException as exc:
        if tmp.exists():
            remove_tree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise os_error(exc, out) from None
        raise
    if old is not None:
        try:
            remove_tree(old)
        except OSError as exc:  # the new report is in place; the next start retries
            stream.write(
                f"[reproduce] warning: could not remove the old report {old}: "
                f"{exc.strerror or exc}\n"
            )
    return records


def _failure(name: str, exc: Exception) -> Record:
    """The record of an experiment that raised: a failed check, with its error."""
    tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
    return record(
        f"experiment {name}",
        name.replace("chapter", "ch. "),
        None,
        None,
        check=False,
        what="the experiment runs to the end without an error",
        note=f"failed: {tb}",
    )


def _run_experiments(
    fig_dir: Path, quick: bool, experiments: Sequence[str], stream: TextIO
) -> tuple[list[Record], dict[str, float]]:
    fig_dir.mkdir()
    records: list[Record] = []
    durations: dict[str, float] = {}
    for i, name in enumerate(experiments):
        _progress(i, len(experiments), name, stream)
        t0 = time.perf_counter()
        failed = False
        try:
            recs = registry.run(name, fig_dir, quick=quick)
        except Exception as exc:  # an experiment's failure is a result, not the end of the report
            failed = True
            recs = [_failure(name, exc)]
        durations[name] = time.perf_counter() - t0
        records += [r.in_experiment(name) for r in recs]
        _progress(i, len(experiments), name, stream, durations[name], failed)
    return records, durations


def _write_report(
    tmp: Path, records: Sequence[Record], quick: bool, durations: dict[str, float]
) -> None:
    fig_dir = tmp / "figures"
    (tmp / "results.json").write_text(report.results_json(records))
    (tmp / "report.md").write_text(report.markdown(records, fig_dir, quick, durations))
    (tmp / "report.html").write_text(report.html_page(records, fig_dir, quick, durations))
    written = sorted(p for p in listing(tmp) if p not in (MARKER, TMP_MARKER))
    write_json(
        tmp / MARKER,
        {
            "program": PROGRAM,
            "version": __version__,
            "kind": KIND,
            "entries": sorted({p.split("/")[0] for p in written}),
            "files": written,
        },
    )
