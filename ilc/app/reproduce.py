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
Results are deterministic: no timings or paths go into ``results.json``.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import re
import secrets
import shutil
import socket
import stat
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

from ilc import __version__
from ilc.app import report
from ilc.core.paths import ensure_dir, output_dir
from ilc.errors import OutputPathError
from ilc.experiments import EXPERIMENTS
from ilc.experiments.records import record

try:
    import fcntl
except ImportError:  # not POSIX: no lock; concurrent runs may then race
    fcntl = None

MARKER = ".ilc-report.json"  # written last into a finished report
TMP_MARKER = ".ilc-report-tmp"  # written first into a build folder: {"pid", "host"}
PROGRAM, KIND = "ilc-walking", "reproduce-report"
_PKG_DIR = Path(__file__).resolve().parents[1]  # the ilc package


def _progress(
    i: int, n: int, name: str, stream=sys.stderr, done: Optional[float] = None, failed: bool = False
) -> None:
    filled = int(30 * (i + (1 if done is not None else 0)) / n)
    bar = "#" * filled + "." * (30 - filled)
    status = "running" if done is None else ("FAILED" if failed else f"done in {done:.1f} s")
    stream.write(f"[reproduce] [{bar}] {i + 1}/{n} {name}: {status}\n")
    stream.flush()


def run(out_dir, quick: bool = False, experiments=EXPERIMENTS, stream=sys.stderr) -> List[Dict]:
    """Run ``experiments`` and write their report to ``out_dir``, replacing an earlier one.

    Parameters
    ----------
    out_dir : str or os.PathLike
        The report folder. It must be new, empty, or an earlier report of this program.
    quick : bool
        Fewer trials and steps.
    experiments : tuple of str
        Module names under :mod:`ilc.experiments`, each with ``run(fig_dir, quick)``.
    stream : file-like
        Where progress lines go.

    Returns
    -------
    list of dict
        One record per reproduced quantity, each with its ``"experiment"``.

    Raises
    ------
    OutputPathError
        ``out_dir`` is unusable or not safe to replace (raised before any experiment runs),
        or the report cannot be written; an old report is then left in place.
    """
    out = _check_target(out_dir)  # every check runs before the first experiment
    try:
        ensure_dir(out.parent, "folder")
        with _locked(out):
            _remove_stale(out, stream)
            _check_replaceable(out)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    except OSError as exc:
        raise _os_error(exc, out) from None
    old = None
    try:
        # First thing: mark the build folder as ours and alive, for the stale-leftover cleanup.
        _write_json(tmp / TMP_MARKER, {"pid": os.getpid(), "host": socket.gethostname()})
        records, durations = _run_experiments(tmp / "figures", quick, experiments, stream)
        _write_report(tmp, records, quick, durations)
        with _locked(out):
            _check_replaceable(out)  # it may have changed while we computed
            old = _swap(tmp, out)
            with contextlib.suppress(OSError):  # harmless if left: a report may hold it
                (out / TMP_MARKER).unlink()
    except BaseException as exc:
        if tmp.exists():
            _remove_tree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise _os_error(exc, out) from None
        raise
    if old is not None:
        try:
            _remove_tree(old)
        except OSError as exc:  # the new report is in place; the next start retries
            stream.write(
                f"[reproduce] warning: could not remove the old report {old}: "
                f"{exc.strerror or exc}\n"
            )
    return records


def _run_experiments(
    fig_dir: Path, quick: bool, experiments, stream
) -> Tuple[List[Dict], Dict[str, float]]:
    fig_dir.mkdir()
    records: List[Dict] = []
    durations: Dict[str, float] = {}
    for i, name in enumerate(experiments):
        _progress(i, len(experiments), name, stream)
        t0 = time.perf_counter()
        failed = False
        try:
            module = importlib.import_module(f"ilc.experiments.{name}")
            recs = module.run(fig_dir, quick=quick)
        except Exception as exc:  # an experiment's failure is a result, not the end of the report
            failed = True
            tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
            recs = [
                record(
                    f"experiment {name}",
                    name.replace("chapter", "ch. "),
                    None,
                    None,
                    None,
                    False,
                    f"failed: {tb}",
                )
            ]
        durations[name] = time.perf_counter() - t0
        for r in recs:
            r["experiment"] = name
        records += recs
        _progress(i, len(experiments), name, stream, durations[name], failed)
    return records, durations


def _write_report(tmp: Path, records: List[Dict], quick: bool, durations: Dict[str, float]) -> None:
    fig_dir = tmp / "figures"
    (tmp / "results.json").write_text(report.results_json(records))
    (tmp / "report.md").write_text(report.markdown(records, fig_dir, quick, durations))
    (tmp / "report.html").write_text(report.html_page(records, fig_dir, quick, durations))
    written = sorted(p for p in _listing(tmp) if p not in (MARKER, TMP_MARKER))
    _write_json(
        tmp / MARKER,
        {
            "program": PROGRAM,
            "version": __version__,
            "kind": KIND,
            "entries": sorted({p.split("/")[0] for p in written}),
            "files": written,
        },
    )


def _write_json(path: Path, data: Dict) -> None:
    with open(path, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())  # a marker must never be half-written


def _os_error(exc: OSError, out: Path) -> OutputPathError:
    where = f" ({exc.filename})" if exc.filename else ""
    return OutputPathError(
        f"cannot write the report {out}: {exc.strerror or exc}{where}; "
        "any earlier report there is unchanged"
    )


# --- which folders may be replaced -------------------------------------------------------


def _check_target(out_dir) -> Path:
    """The resolved report folder, after every check that needs no lock; nothing is created."""
    if out_dir is None or not str(out_dir).strip():
        output_dir(out_dir, "report folder")  # raises: an empty path
    out = Path(out_dir).expanduser().resolve()
    why = _never_replaced(out)
    if why:
        raise OutputPathError(
            f"refusing to use {out} as the report folder: {why}; "
            f"give a new folder instead, e.g. {out / 'ilc-report'}"
        )
    if out.is_dir():
        output_dir(out.parent, "folder")  # the old report itself is replaced, not written into
    else:
        output_dir(out, "report folder")  # a file, or not creatable
    return out


def _never_replaced(out: Path) -> Optional[str]:
    """Why ``out`` must never be replaced, even if it holds a marker; ``None`` if it may be."""
    cwd, home = Path.cwd().resolve(), Path.home().resolve()
    if out == out.parent:
        return "it is the root folder"
    if out == cwd:
        return "it is the current folder"
    if cwd.is_relative_to(out):
        return f"it contains the current folder {cwd}"
    if out == home:
        return "it is the home folder"
    if _PKG_DIR.is_relative_to(out) or out.is_relative_to(_PKG_DIR):
        return f"it holds the installed ilc package {_PKG_DIR}"
    for name in ("pyproject.toml", ".git"):
        if (out / name).exists():
            return f"it holds a project ({name})"
    return None


def _check_replaceable(out: Path) -> None:
    """Raise unless ``out`` is missing, an empty folder, or an earlier report and nothing more.

    Call it locked: a concurrent run's replacement would otherwise show a half-swapped state.
    """
    try:
        _check_contents(out)
    except OSError as exc:
        raise OutputPathError(f"cannot read {out}: {exc.strerror or exc}") from None


def _check_contents(out: Path) -> None:
    if not out.exists() and not out.is_symlink():
        return
    if not out.is_dir():
        raise OutputPathError(f"report folder {out} is a file, not a folder")
    if not any(out.iterdir()):
        return
    marker = _read_marker(out)
    if marker is None:
        raise OutputPathError(
            f"{out} exists and is not an earlier report (no valid {MARKER}): "
            "replacing it would delete its files; choose a new or empty folder"
        )
    extra = sorted(set(_listing(out)) - set(marker["files"]) - {MARKER, TMP_MARKER})
    if extra:
        raise OutputPathError(
            f"{out} is an earlier report but also holds {out / extra[0]}, "
            "which this program did not write: move it out or choose another "
            "folder"
        )


def _read_marker(folder: Path) -> Optional[Dict]:
    """The report marker of ``folder`` if it is valid, else ``None``."""
    try:
        data = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return None
    ok = (
        isinstance(data, dict)
        and data.get("program") == PROGRAM
        and data.get("kind") == KIND
        and isinstance(data.get("files"), list)
        and all(isinstance(p, str) for p in data["files"])
    )
    return data if ok else None


def _listing(folder: Path) -> List[str]:
    """Every file and folder under ``folder``, as relative POSIX paths (links not followed)."""
    found = []
    for dirpath, dirnames, filenames in os.walk(folder, onerror=_raise):
        rel = Path(dirpath).relative_to(folder)
        found += [(rel / n).as_posix() for n in dirnames + filenames]
    return found


def _raise(exc: OSError) -> None:
    raise exc


# --- replacing, locking and cleaning up --------------------------------------------------


def _swap(new: Path, target: Path) -> Optional[Path]:
    """Put ``new`` at ``target``; an old ``target`` is moved aside and returned (call locked)."""
    old = None
    if target.exists() or target.is_symlink():
        # pid in the name: the next start can tell a dead owner's leftover from a live removal
        old = target.with_name(f".{target.name}.old-{os.getpid()}-{secrets.token_hex(4)}")
        os.rename(target, old)
    try:
        os.rename(new, target)
    except OSError:
        if old is not None:
            os.rename(old, target)  # put the old report back
        raise
    return old


@contextlib.contextmanager
def _locked(target: Path) -> Iterator[None]:
    """Hold the lock file ``.DIR.lock`` beside ``target``; it is removed again on release."""
    if fcntl is None:
        yield
        return
    lock = target.with_name(f".{target.name}.lock")
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            # The holder before us may have unlinked the file: then our lock guards nothing.
            st, now = os.fstat(fd), _stat_or_none(lock)
            if now is not None and (now.st_dev, now.st_ino) == (st.st_dev, st.st_ino):
                break
        except BaseException:
            os.close(fd)
            raise
        os.close(fd)
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)  # while still locked, so waiters notice and retry
        os.close(fd)


def _stat_or_none(path: Path):
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None


def _remove_stale(out: Path, stream) -> None:
    """Remove ``.DIR.tmp-*`` and ``.DIR.old-*`` left by killed runs (call locked)."""
    pattern = re.compile(rf"\.{re.escape(out.name)}\.(tmp-.+|old-(\d+)-.+)\Z")
    for p in out.parent.iterdir():
        m = pattern.match(p.name)
        if not m or p.is_symlink() or not p.is_dir():
            continue
        if m.group(2) is not None:  # old report: ours if it carries our marker
            ours = _read_marker(p) is not None or _read_tmp_marker(p) is not None
            dead = ours and not _alive(int(m.group(2)), socket.gethostname())
        else:  # build folder: ours if it carries the in-progress marker
            owner = _read_tmp_marker(p)
            dead = owner is not None and not _alive(owner["pid"], owner["host"])
        if dead:
            try:
                _remove_tree(p)
                stream.write(f"[reproduce] removed {p}, left by a run that was killed\n")
            except OSError as exc:
                stream.write(f"[reproduce] warning: could not remove {p}: {exc.strerror}\n")


def _read_tmp_marker(folder: Path) -> Optional[Dict]:
    try:
        data = json.loads((folder / TMP_MARKER).read_text())
    except (OSError, ValueError):
        return None
    ok = isinstance(data, dict) and isinstance(data.get("pid"), int)
    return data if ok and isinstance(data.get("host"), str) else None


def _alive(pid: int, host: str) -> bool:
    """Whether process ``pid`` may still run; one on another host is assumed alive."""
    if host != socket.gethostname():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. another user's process
        return True
    return True


def _remove_tree(path: Path, ignore_errors: bool = False) -> None:
    """Delete a folder this program wrote, read-only parts too; its markers go last.

    Removing the markers last keeps a removal that is killed midway recognisable as ours.
    """
    try:
        _make_writable(path)
        for child in path.iterdir():
            if child.name in (MARKER, TMP_MARKER):
                continue
            if child.is_dir() and not child.is_symlink():
                shutil.rmtree(child)
            else:
                child.unlink()
        for name in (MARKER, TMP_MARKER):
            with contextlib.suppress(FileNotFoundError):
                (path / name).unlink()
        path.rmdir()
    except FileNotFoundError:
        pass
    except OSError:
        if not ignore_errors:
            raise


def _make_writable(folder: Path) -> None:
    """Give the owner rwx on ``folder`` and its sub-folders (unlinking needs only those)."""
    mode = stat.S_IMODE(os.lstat(folder).st_mode)
    if mode & stat.S_IRWXU != stat.S_IRWXU:
        os.chmod(folder, mode | stat.S_IRWXU)
    for entry in os.scandir(folder):
        if entry.is_dir(follow_symlinks=False):
            _make_writable(Path(entry.path))
