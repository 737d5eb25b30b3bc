"""What the fuzz tests share: a sandbox, an in-process ``ilc`` run with a time guard, the
user's files that must survive, and the strict-xfail table of known failures.

A run happens in its own temporary working folder, with ``HOME`` pointing at a temporary
folder too, so nothing a run writes can land in the repository or the user's home. The
library cache (``ILC_CACHE_DIR``) stays the shared one: the compiled models are not rebuilt.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import sys
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from known_failures import KNOWN

from ilc.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]
USER_TEXT = b"a user's file\n"


class Overran(BaseException):
    """Raised by the time guard: the run was still computing when its time was up."""


@dataclass
class Run:
    """One finished (or stopped) ``ilc`` run."""

    argv: list
    status: object = None
    out: str = ""
    err: str = ""
    overran: bool = False
    crash: str = ""  # the traceback of an exception that escaped main()
    lines: list = field(default_factory=list)

    @property
    def crash_line(self) -> str:
        """The traceback's last line (the exception), or ``""``."""
        text = self.crash.strip().splitlines()
        return text[-1] if text else ""


def _alarm(signum, frame):
    raise Overran


def run_cli(argv: list, seconds: float = 4.0) -> Run:
    """``ilc ARGV`` in-process with stdout and stderr captured, stopped after ``seconds``."""
    run = Run(list(argv))
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                run.status = cli_main.main(list(argv))
            except SystemExit as exc:  # argparse
                run.status = exc.code
    except Overran:
        run.overran = True
    except BaseException:  # noqa: BLE001 - a bug: keep its traceback for the report
        run.crash = traceback.format_exc()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    run.out, run.err = out.getvalue(), err.getvalue()
    run.lines = [line for line in run.err.splitlines() if line.strip()]
    return run


_PARSER = []


@contextlib.contextmanager
def cached_parser():
    """``main`` builds the parser on every call (15-100 ms); the fuzz runs thousands: reuse
    one per process."""
    if not _PARSER:
        _PARSER.append(cli_main.build_parser())
    parser = _PARSER[0]
    original = cli_main.build_parser
    cli_main.build_parser = lambda: parser
    try:
        yield parser
    finally:
        cli_main.build_parser = original


def serial_local_executor(fn, blob, settings, points, todo, workers, started):
    """The local sweep executor without its process pool (a spawned pool costs ~2 s per
    sweep): the same point calls, one after the other, in this process."""
    from ilc.sweep import executors

    if started:
        started(1)
    while todo:
        i = todo.popleft()
        yield executors._outcome(i, *executors.call_point(fn, settings, points[i]))


@contextlib.contextmanager
def fast_sweeps():
    """Sweeps run their points in-process (see :func:`serial_local_executor`)."""
    from ilc.sweep import executors

    original = getattr(executors, "_local", None)
    if original is None:  # renamed: fall back to the real pool (slower, still correct)
        yield
        return
    executors._local = serial_local_executor
    try:
        yield
    finally:
        executors._local = original


def fresh_caches() -> None:
    """Empty the runtime's per-process caches (``functools.lru_cache``), so that an
    in-process run reads its files as a new ``ilc`` process would."""
    for name, module in list(sys.modules.items()):
        if not (name == "ilc" or name.startswith("ilc.")) or module is None:
            continue
        for value in list(vars(module).values()):
            if callable(getattr(value, "cache_clear", None)):
                value.cache_clear()


def snapshot(root: Path, skip=("__pycache__",)) -> dict:
    """``{relative path: bytes or None (a folder)}`` of everything under ``root``."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d not in skip]
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_file():
                out[rel] = p.read_bytes()
            else:
                out[rel] = None
    return out


def repo_state() -> dict:
    """Size and mtime of every file of the repository outside .git, caches and the tests
    (which a developer may be editing while the suite runs): a run must change none."""
    state = {}
    skip = {".git", "__pycache__", ".pytest_cache", ".ruff_cache", ".venv", "out"}
    for dirpath, dirnames, filenames in os.walk(ROOT):
        if Path(dirpath) == ROOT:
            dirnames[:] = [d for d in dirnames if d != "tests"]
        dirnames[:] = [d for d in dirnames if d not in skip and not d.endswith(".egg-info")]
        for name in filenames:
            p = Path(dirpath) / name
            with contextlib.suppress(OSError):
                st = p.stat()
                state[str(p)] = (st.st_size, st.st_mtime_ns)
    return state


def changed(before: dict, after: dict) -> list:
    """The keys added, removed or changed between two snapshots."""
    return sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))


def mark_known(request, case: str) -> None:
    """Make ``case`` a strict xfail if the table lists it: a fixed case fails until it is
    removed from :data:`known_failures.KNOWN`."""
    if case in KNOWN:
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"{case}: {KNOWN[case]}"))


def printable(text: str) -> str:
    """``text`` with surrogates escaped (a non-UTF-8 path cannot be reported as is)."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def describe(run: Run) -> str:
    """A failure message: the command, status and what was printed on stderr."""
    shown = " ".join(repr(a) if (" " in a or not a) else a for a in map(str, run.argv))
    head = f"ilc {shown}\n  status={run.status!r} overran={run.overran}"
    if run.crash:
        return printable(f"{head}\n  crash: {run.crash_line}\n{run.crash}")
    return printable(f"{head}\n  stderr:\n{run.err[-2000:]}")


def isolated_env(monkeypatch, home: Path) -> None:
    """``HOME`` in the sandbox; the compiled libraries stay in the shared cache."""
    from generated import _build

    monkeypatch.setenv("ILC_CACHE_DIR", str(_build.cache_dir()))
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setenv("MPLBACKEND", "Agg")


def python() -> str:
    """The interpreter running the tests (for the subprocess kill tests)."""
    return sys.executable
