"""The report folder's safety: which folders may be replaced (never the current folder, home,
``/``, their ancestors or a project; otherwise only an empty folder or an earlier report whose
marker lists everything in it), the markers, the lock file ``.DIR.lock``, swapping a finished
build into place, and removing leftovers of killed runs.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import socket
import stat
from collections.abc import Iterator
from pathlib import Path
from typing import TextIO

from ilc.core.paths import output_dir, output_path
from ilc.errors import OutputPathError

try:
    import fcntl
except ImportError:  # not POSIX: no lock; concurrent runs may then race
    fcntl = None

MARKER = ".ilc-report.json"  # written last into a finished report
TMP_MARKER = ".ilc-report-tmp"  # written first into a build folder: {"pid", "host"}
PROGRAM, KIND = "ilc-walking", "reproduce-report"
_PKG_DIR = Path(__file__).resolve().parents[1]  # the ilc package


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path``, synced to disk."""
    with open(path, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())  # a marker must never be half-written


def os_error(exc: OSError, out: Path) -> OutputPathError:
    """The user-facing error for an ``OSError`` while writing the report ``out``."""
    where = f" ({exc.filename})" if exc.filename else ""
    return OutputPathError(
        f"cannot write the report {out}: {exc.strerror or exc}{where}; "
        "any earlier report there is unchanged"
    )


# --- which folders may be replaced -------------------------------------------------------


def check_target(out_dir: str | os.PathLike | None) -> Path:
    """The resolved report folder, after every check that needs no lock; nothing is created."""
    if out_dir is None or not str(out_dir).strip():
        output_dir(out_dir, "report folder")  # raises: an empty path
    try:  # not UTF-8, a symbolic-link loop: one line
        out = output_path(out_dir, "report folder").resolve()
    except (OSError, RuntimeError) as exc:
        raise OutputPathError(f"report folder {out_dir}: cannot resolve it ({exc})") from None
    why = _never_replaced(out)
    if why:
        raise OutputPathError(
            f"refusing to use {out} as the report folder: {why}; "
            f"give a new folder instead, e.g. {out / 'ilc-report'}"
        )
    if out.exists() and os.path.ismount(out):
        raise OutputPathError(f"report folder {out} is a mount point; it cannot be replaced")
    if out.is_dir():
        output_dir(out.parent, "folder")  # the old report itself is replaced, not written into
    else:
        output_dir(out, "report folder")  # a file, or not creatable
    return out


def _never_replaced(out: Path) -> str | None:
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


def check_replaceable(out: Path) -> None:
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
    extra = sorted(set(listing(out)) - set(marker["files"]) - {MARKER, TMP_MARKER})
    if extra:
        raise OutputPathError(
            f"{out} is an earlier report but also holds {out / extra[0]}, "
            "which this program did not write: move it out or choose another "
            "folder"
        )


def _read_marker(folder: Path) -> dict | None:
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


def listing(folder: Path) -> list[str]:
    """Every file and folder under ``folder``, as relative POSIX paths (links not followed)."""
    found = []
    for dirpath, dirnames, filenames in os.walk(folder, onerror=_raise):
        rel = Path(dirpath).relative_to(folder)
        found += [(rel / n).as_posix() for n in dirnames + filenames]
    return found


def _raise(exc: OSError) -> None:
    raise exc


# --- replacing, locking and cleaning up --------------------------------------------------


def swap(new: Path, target: Path) -> Path | None:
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


LOCK_TEXT = f"{PROGRAM} report lock\n"  # what our lock files hold: only these are removed


@contextlib.contextmanager
def locked(target: Path) -> Iterator[None]:
    """Hold the lock file ``.DIR.lock`` beside ``target``.

    A lock file this program created (it holds :data:`LOCK_TEXT`) is removed on release; a
    file of that name with anything else in it is someone else's: it is locked (``flock``
    leaves its contents alone) but never removed.
    """
    if fcntl is None:
        yield
        return
    lock = target.with_name(f".{target.name}.lock")
    while True:
        fd = _open_lock(lock)
        if fd is None:
            continue  # removed between our look and our open: try again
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
            if _is_our_lock(fd):
                os.unlink(lock)  # while still locked, so waiters notice and retry
        os.close(fd)


def _open_lock(lock: Path) -> int | None:
    """A descriptor of ``lock``: created holding :data:`LOCK_TEXT`, or the existing file."""
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        try:
            return os.open(lock, os.O_RDONLY)
        except FileNotFoundError:
            return None
    try:
        os.write(fd, LOCK_TEXT.encode())
    except BaseException:
        os.close(fd)
        with contextlib.suppress(OSError):
            os.unlink(lock)
        raise
    return fd


def _is_our_lock(fd: int) -> bool:
    """Whether the locked file holds exactly :data:`LOCK_TEXT` (one this program made)."""
    data = os.pread(fd, len(LOCK_TEXT) + 1, 0)
    return data == LOCK_TEXT.encode()


def _stat_or_none(path: Path) -> os.stat_result | None:
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None


def remove_stale(out: Path, stream: TextIO) -> None:
    """Remove ``.DIR.tmp-*`` and ``.DIR.old-*`` left by killed runs (call locked).

    Only what is provably ours goes: a build folder with our in-progress marker, or an old
    report whose marker lists everything in it. Anything else is kept, with a warning.
    """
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
            _remove_leftover(p, stream, old=m.group(2) is not None)


def _foreign_entries(folder: Path) -> list[str]:
    """What ``folder`` holds beyond what its report marker lists (all of it without one)."""
    marker = _read_marker(folder)
    listed = set(marker["files"]) if marker is not None else set()
    return sorted(set(listing(folder)) - listed - {MARKER, TMP_MARKER})


def _remove_leftover(p: Path, stream: TextIO, old: bool) -> None:
    """Remove the leftover ``p``; an old report holding files it does not list is kept."""
    try:
        extra = _foreign_entries(p) if old and _read_marker(p) is not None else []
        if extra:
            stream.write(
                f"[reproduce] warning: kept {p}, left by a run that was killed: it also "
                f"holds {p / extra[0]}, which this program did not write\n"
            )
            return
        remove_tree(p)
        stream.write(f"[reproduce] removed {p}, left by a run that was killed\n")
    except OSError as exc:
        stream.write(f"[reproduce] warning: could not remove {p}: {exc.strerror}\n")


def _read_tmp_marker(folder: Path) -> dict | None:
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


def remove_tree(path: Path, ignore_errors: bool = False) -> None:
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
