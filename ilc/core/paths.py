"""Output paths checked before any computation starts, and files replaced atomically.

Every command that writes files calls one of the checks first, so that a bad path fails in
one line before minutes of work, not in a traceback after them. Paths are
:class:`pathlib.Path` throughout; an empty path is always refused (it would otherwise mean the
current folder, or ``/`` once joined as text), and so are names that are not valid UTF-8
(they could not be printed or stored) and symbolic-link loops. Permission bits do not tell
the whole story (``/sys``, ``/proc``, read-only mounts, root), so every check also creates and
removes a temporary file in the folder that will be written (:func:`probe_writable`).
:func:`replace_atomic` writes a file so that a kill or a power cut leaves either the old file
or the new one, never a torn one.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from ilc.errors import OutputPathError

PathLike = str | os.PathLike


def _as_path(path: PathLike, what: str) -> Path:
    """``path`` as a :class:`~pathlib.Path` (``~`` expanded), refusing an empty one, one that
    is not valid UTF-8 and a symbolic-link loop."""
    if path is None or (isinstance(path, str) and not path.strip()):
        raise OutputPathError(f"{what} must be a non-empty path")
    text = os.fsdecode(path)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        shown = text.encode("utf-8", "surrogateescape").decode("ascii", "backslashreplace")
        raise OutputPathError(
            f"{what} '{shown}' is not valid UTF-8; choose a name that is"
        ) from None
    p = Path(text).expanduser()
    try:
        os.stat(p)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputPathError(f"{what} {p} is a loop of symbolic links") from None
    return p


def output_path(path: PathLike, what: str = "output path") -> Path:
    """``path`` checked as an output name only: non-empty, valid UTF-8, not a link loop.

    For checks of their own (sweep stores) that still want these refusals.
    """
    return _as_path(path, what)


def probe_writable(folder: Path, what: str, target: Path) -> None:
    """Create and remove a temporary file in ``folder``, where ``target`` will be written.

    Raises
    ------
    OutputPathError
        If the file cannot be created (what permission bits do not show: ``/sys``,
        ``/proc``, a read-only mount, a full quota).
    """
    try:
        fd, tmp = tempfile.mkstemp(prefix=".ilc-probe-", dir=folder)
    except OSError as exc:
        raise OutputPathError(
            f"{what} {target}: cannot write in folder {folder}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_creatable(path: Path, what: str) -> None:
    """``path`` does not exist yet: its nearest existing ancestor must be a writable folder."""
    anc = _nearest_existing(path)
    if not anc.is_dir():
        raise OutputPathError(f"{what} {path}: {anc} is a file, not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputPathError(f"{what} {path}: folder {anc} is not writable")
    probe_writable(anc, what, path)


def output_dir(path: PathLike, what: str = "output folder") -> Path:
    """A folder that figures or reports may be written into (created later, when writing).

    Raises :class:`~ilc.errors.OutputPathError` if ``path`` is empty, is a file, or cannot
    be created or written. Nothing is left here (a probe file is created and removed).
    """
    p = _as_path(path, what)
    if p.exists():
        if not p.is_dir():
            raise OutputPathError(f"{what} {p} is a file, not a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise OutputPathError(f"{what} {p} is not writable")
        probe_writable(p, what, p)
    else:
        _check_creatable(p, what)
    return p


def output_file(path: PathLike, what: str = "output file") -> Path:
    """A file that may be (re)written: not empty, not a folder, its folder writable.

    A path that ends with a separator names a folder and is refused, so that ``newdir/``
    never becomes a file called ``newdir``.
    """
    p = _as_path(path, what)
    text = os.fspath(path)
    if text.endswith(("/", os.sep)) or p.is_dir():
        raise OutputPathError(f"{what} {text!r} names a folder; give a file name")
    if p.exists():
        if not os.access(p, os.W_OK):
            raise OutputPathError(f"{what} {p} is not writable")
        if not os.access(p.parent, os.W_OK | os.X_OK):
            raise OutputPathError(f"{what} {p}: folder {p.parent} is not writable")
        if os.path.ismount(p):
            raise OutputPathError(f"{what} {p} is a mount point; it cannot be replaced")
        probe_writable(p.parent, what, p)
    else:
        _check_creatable(p, what)
    return p


def ensure_dir(path: Path, what: str = "output folder") -> Path:
    """Create ``path`` (and parents); OS errors become :class:`~ilc.errors.OutputPathError`."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputPathError(f"cannot create {what} {path}: {exc.strerror or exc}") from None
    return path


def fsync_dir(folder: PathLike) -> None:
    """Flush ``folder``'s entries to disk (after a rename in it, so that the rename lasts).

    Silently nothing where folders cannot be opened (Windows): the rename is atomic anyway.
    """
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def replace_atomic(
    path: PathLike,
    write: Callable[[str], object],
    suffix: str = "",
    mode: int | None = None,
) -> Path:
    """Replace the file ``path`` atomically by what ``write`` writes.

    ``write(tmp)`` writes a temporary file ``tmp`` (a str) beside ``path``; it is flushed to
    disk (``fsync``), renamed over ``path`` (:func:`os.replace`), and the folder is flushed
    too. Readers see the old file or the new one, never a torn one; if ``write`` or the rename
    fails, the temporary file is removed and ``path`` is untouched.

    Parameters
    ----------
    path : str or PathLike
        The file to write (its folder must exist).
    write : callable
        ``write(tmp)`` writes the new content to the file named ``tmp``.
    suffix : str
        The end of the temporary file's name (``.{name}.XXXX{suffix}``), so that orphans of
        a killed writer can be found.
    mode : int, optional
        The new file's permission bits (default: the temporary file's, owner read/write).

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        if mode is not None:
            os.chmod(tmp, mode)
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(path.parent)
    return path
