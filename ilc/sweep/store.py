"""Where a sweep's rows go: an append-only journal, and a Parquet file rewritten from it.

A sweep writing ``OUT`` keeps two files while it runs:

* ``OUT.journal.jsonl``, one JSON line per finished point, each written in one call and
  fsynced. Its first line holds the sweep's settings (it is created whole, by an atomic
  rename, so it always has one). A kill can only tear the last line, which is ignored and cut
  off on resume. The journal is locked (``flock``) while a sweep writes it.
* ``OUT``, the Parquet file: every row so far, sorted by ``point``, with the settings as JSON
  under the metadata key ``ilc_sweep``. It is rewritten atomically (a temporary file in the
  same folder, fsync, ``os.replace``) every ``flush_every`` seconds and at the end.

A finished sweep removes its journal, leaving ``OUT`` alone. A sweep started again with the
same settings loads the rows of both files and skips their points; other settings are refused,
naming the first difference. Nothing is overwritten that is not a sweep file of this format.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from ilc.core.jsonio import finite_or_none
from ilc.core.paths import fsync_dir, output_path, probe_writable, replace_atomic
from ilc.errors import InputError, OutputPathError
from ilc.sweep.readback import REMEDY_FILE, journal_rows, one_line, point_count, table_rows

try:
    import fcntl
except ImportError:  # Windows: no lock, one writer per file is then the user's business
    fcntl = None

FORMAT = 1
META_KEY = b"ilc_sweep"
JOURNAL_KEY = "ilc_sweep_journal"
TAIL = ("status", "error", "wall_time_s")  # the last columns, after the point's own
_TMP_SUFFIX = ".sweep-tmp"
_UMASK = os.umask(0o022)  # read once (it can only be read by setting it), then restored
os.umask(_UMASK)


def journal_path(path) -> Path:
    """The journal of the sweep file ``path``: ``path`` + ``.journal.jsonl``."""
    path = Path(path)
    return path.with_name(path.name + ".journal.jsonl")


def canonical(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` as they read back from JSON (keys sorted, numpy values made plain)."""
    try:
        return json.loads(json.dumps(finite_or_none(settings), sort_keys=True, allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise InputError(f"sweep settings must be JSON: {exc}") from None


def difference(old: Any, new: Any, where: str = "") -> str | None:
    """The first difference between two JSON values, as ``"key: OLD in the file, NEW now"``."""
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            here = f"{where}.{key}" if where else key
            if key not in old or key not in new:
                return f"{here}: {'missing' if key not in old else 'set'} in the file"
            found = difference(old[key], new[key], here)
            if found:
                return found
        return None
    if old == new and type(old) is type(new):
        return None
    show = [json.dumps(v)[:60] for v in (old, new)]
    return f"{where or 'settings'}: {show[0]} in the file, {show[1]} now"


def _column(values: list[Any]) -> tuple[pa.Array, bool]:
    """One column, typed from its values: bool, int64, float64 (ints and floats), string, or a
    list of float64; all null: string. Anything else (mixed kinds) is stored as JSON text, and
    the second item says so."""
    kinds = {type(v) for v in values if v is not None}
    types = {
        frozenset(): pa.string(),
        frozenset({bool}): pa.bool_(),
        frozenset({int}): pa.int64(),
        frozenset({int, float}): pa.float64(),
        frozenset({float}): pa.float64(),
        frozenset({str}): pa.string(),
        frozenset({list}): pa.list_(pa.float64()),
    }
    kind = types.get(frozenset(kinds))
    if kind is not None:
        try:
            return pa.array(values, type=kind), False
        except (pa.ArrowInvalid, pa.ArrowTypeError, OverflowError, TypeError):
            pass
    return pa.array([None if v is None else json.dumps(v) for v in values], pa.string()), True


def rows_table(rows: list[dict[str, Any]], meta: dict[str, Any]) -> pa.Table:
    """The rows (sorted by point) as a table, with ``meta`` (and the names of any columns
    stored as JSON text, ``json_columns``) in its metadata.

    The columns are ``point``, the others in the order of their first non-null value (then
    any that are all null, by name), and ``status``, ``error``, ``wall_time_s``. Missing and
    null values are alike, so rows read back from the file give the same table as the rows
    first journalled.
    """
    names: dict[str, None] = {"point": None}
    for row in rows:
        names.update((k, None) for k, v in row.items() if v is not None and k not in TAIL)
    names.update(dict.fromkeys(sorted({k for r in rows for k in r} - set(names) - set(TAIL))))
    names.update((k, None) for k in TAIL)
    columns, as_json = {}, []
    for name in names:
        columns[name], encoded = _column([row.get(name) for row in rows])
        if encoded:
            as_json.append(name)
    meta = {**meta, "json_columns": as_json}
    metadata = {META_KEY: json.dumps(meta, sort_keys=True, allow_nan=False).encode()}
    return pa.table(columns).replace_schema_metadata(metadata)


def _file_rows(path: Path, meta: dict[str, Any]) -> dict[int, dict]:
    """The rows of a sweep file by point, with JSON-text columns decoded; a damaged file or
    row is refused in one line (:func:`ilc.sweep.readback.table_rows`)."""
    try:
        table = pq.read_table(path).to_pylist()
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise InputError(f"sweep file {path} is damaged ({one_line(exc)}); {REMEDY_FILE}") from None
    encoded = list(meta.get("json_columns", []))
    return table_rows(path, table, encoded, point_count(meta["settings"]))


def _meta(path: Path) -> dict[str, Any]:
    """The ``ilc_sweep`` metadata of ``path``, or :class:`OutputPathError` if it has none."""
    foreign = OutputPathError(
        f"{path} exists and is not a sweep file (or a damaged one); move it or choose "
        "another output name"
    )
    try:
        raw = (pq.read_schema(path).metadata or {}).get(META_KEY)
        meta = json.loads(raw) if raw is not None else None
    except (OSError, ValueError, pa.ArrowException):
        raise foreign from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT or "settings" not in meta:
        raise foreign
    return meta


def read_sweep(path) -> tuple[dict[str, Any], pa.Table]:
    """``(settings, table)`` of a sweep file: its stored settings, and one row per finished
    point sorted by ``point`` (``table.to_pylist()`` gives dicts; columns of mixed kinds are
    JSON text). A running or killed sweep's file holds the rows of its last rewrite. Raises
    :class:`InputError` if ``path`` is missing or not a sweep file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"sweep file {path} does not exist")
    meta = _meta(path)
    return meta["settings"], pq.read_table(path)


def check_output(path, what: str = "sweep output") -> Path:
    """``path`` as a sweep file that may be written: in an existing, writable folder, absent
    or a regular file (which :meth:`SweepStore.open` checks is a sweep). ``what`` names it in
    the messages (the command line passes ``--out``). Nothing is left behind."""
    text = os.fspath(path) if path is not None else ""
    if not text.strip():
        raise OutputPathError(f"{what}: the sweep's output must be a non-empty path")
    p = output_path(text, what).expanduser()  # non-UTF-8 names, link loops
    if text.endswith(("/", os.sep)) or p.is_dir():
        raise OutputPathError(f"{what} {text!r} names a folder; give a file name")
    folder = p.absolute().parent
    if not folder.is_dir():
        raise OutputPathError(f"{what} {p}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"{what} {p}: folder {folder} is not writable")
    probe_writable(folder, what, p)  # what the permission bits do not show
    for f in (p, journal_path(p)):
        if f.exists() and not f.is_file():
            raise OutputPathError(f"{what}: {f} exists and is not a regular file")
    return p


def _replace_atomic(path: Path, write) -> None:
    """``write(tmp)`` to a temporary file beside ``path``, fsync it, rename it to ``path``.

    Its permissions are a plain ``open()``'s (``0o666`` less the umask), not ``mkstemp``'s
    ``0600``; the temporary name ends in ``.sweep-tmp`` so that a killed rewrite's orphan is
    found and removed on the next open.
    """
    replace_atomic(path, write, suffix=_TMP_SUFFIX, mode=0o666 & ~_UMASK)


def _read_journal(path: Path, fd: int, settings: dict[str, Any]) -> tuple[dict[int, dict], int]:
    """The rows of the journal open as ``fd``, and the length of its intact lines."""
    with os.fdopen(os.dup(fd), "rb") as fh:
        data = fh.read()
    lines = data.split(b"\n")  # the last item is b"" or a line torn by a kill: ignored
    try:
        head = json.loads(lines[0]) if len(lines) > 1 else None
    except ValueError:
        head = None
    if not isinstance(head, dict) or head.get(JOURNAL_KEY) != FORMAT or "settings" not in head:
        raise OutputPathError(f"{path} exists and is not a sweep journal; move it or delete it")
    _check_settings(path, head["settings"], settings)
    rows = journal_rows(path, lines[1:-1], point_count(settings))
    return rows, sum(len(line) + 1 for line in lines[:-1])


def _check_settings(path: Path, stored: Any, settings: dict[str, Any]) -> None:
    found = difference(stored, settings)
    if found:
        raise InputError(f"{path} holds a sweep with other settings ({found}); use another file")


class SweepStore:
    """The rows of one sweep, journalled as they come and rewritten to Parquet now and then.

    Use :meth:`open`, then :meth:`add` per finished point and :meth:`close` at the end.
    """

    def __init__(
        self,
        path: Path,
        settings: dict[str, Any],
        fd: int,
        rows,
        flush_every: float,
        *,
        fresh: bool = False,
        dirty: bool = True,
        complete_on_disk: bool = False,
    ):
        self.path, self.settings = path, settings
        self.journal = journal_path(path)
        self.flush_every = float(flush_every)
        self._fd: int | None = fd
        self._rows: dict[int, dict] = rows
        self._fresh = fresh  # no files before this run: if it adds nothing, it leaves none
        self._dirty = dirty  # rows that the Parquet file lacks
        self._complete_on_disk = complete_on_disk
        self._next_flush = time.monotonic() + self.flush_every

    @classmethod
    def open(cls, path, settings: dict[str, Any], flush_every: float = 5.0) -> SweepStore:
        """Check ``path``, then load or start the sweep of these settings.

        Parameters
        ----------
        path : str or Path
            The Parquet file; its folder must exist.
        settings : dict
            JSON settings that define the sweep; a previous file must hold equal ones.
        flush_every : float
            Seconds between rewrites of the Parquet file (longer if rewrites are slow).

        Raises
        ------
        OutputPathError
            For a folder that does not exist, a folder or foreign file in the way.
        InputError
            For a sweep file or journal of other settings (naming the first difference), a
            corrupt journal, or a journal locked by a sweep running now.
        """
        path = check_output(path)
        settings = canonical(settings)
        rows: dict[int, dict] = {}
        meta = _meta(path) if path.exists() else None
        if meta is not None:
            _check_settings(path, meta["settings"], settings)
            rows.update(_file_rows(path, meta))
        journal = journal_path(path)
        fresh = meta is None and not journal.exists()
        if not journal.exists():
            head = json.dumps({JOURNAL_KEY: FORMAT, "settings": settings}, allow_nan=False)
            _replace_atomic(journal, lambda tmp: Path(tmp).write_text(head + "\n"))
        fd = os.open(journal, os.O_RDWR | os.O_APPEND)
        try:
            _lock(journal, fd)
            found, end = _read_journal(journal, fd, settings)
            os.ftruncate(fd, end)  # a torn last line would glue onto the next one
            dirty = meta is None or not set(found) <= set(rows)
            rows.update(found)
            for orphan in path.parent.glob(f".{path.name}.*{_TMP_SUFFIX}"):
                with contextlib.suppress(OSError):  # a rewrite cut short by a kill
                    orphan.unlink()
        except BaseException:
            os.close(fd)
            raise
        complete = bool(meta and meta.get("complete"))
        return cls(
            path,
            settings,
            fd,
            rows,
            flush_every,
            fresh=fresh,
            dirty=dirty,
            complete_on_disk=complete,
        )

    @property
    def done(self) -> set:
        """The indices of the points finished (in the journal or the file)."""
        return set(self._rows)

    def __len__(self) -> int:
        return len(self._rows)

    def rows(self) -> list[dict[str, Any]]:
        """The finished rows, sorted by ``point``."""
        return [self._rows[i] for i in sorted(self._rows)]

    def add(self, row: dict[str, Any]) -> None:
        """Journal one finished point (``row["point"]``, its index) and keep it; rewrite the
        Parquet file if the last rewrite is ``flush_every`` seconds old."""
        if self._fd is None:
            raise RuntimeError("the sweep store is closed")
        point = row.get("point")
        if isinstance(point, bool) or not isinstance(point, int) or point < 0:
            raise InputError(f"a sweep row needs a non-negative integer 'point', got {point!r}")
        if point in self._rows:
            raise InputError(f"point {point} is already in the sweep")
        line = json.dumps(row, separators=(",", ":")) + "\n"  # NaN/Infinity round-trip
        os.write(self._fd, line.encode())
        os.fsync(self._fd)
        self._rows[point] = row
        self._dirty = True
        if time.monotonic() >= self._next_flush:
            self.flush()

    def flush(self, complete: bool = False) -> None:
        """Rewrite the Parquet file with every row so far (if anything changed)."""
        if not (self._dirty or (complete and not self._complete_on_disk)):
            return
        start = time.monotonic()
        meta = {"format": FORMAT, "settings": self.settings, "complete": bool(complete)}
        table = rows_table(self.rows(), meta)
        _replace_atomic(self.path, lambda tmp: pq.write_table(table, tmp))
        self._dirty, self._complete_on_disk = False, bool(complete)
        spent = time.monotonic() - start  # big sweeps: rewrite at most a tenth of the time
        self._next_flush = time.monotonic() + max(self.flush_every, 10.0 * spent)

    def release(self) -> None:
        """Close the journal without writing anything (after a refusal to resume)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def close(self, complete: bool) -> None:
        """Rewrite the Parquet file a last time; if ``complete``, remove the journal.

        A sweep that created its files and added no row removes them (nothing to resume).
        """
        if self._fd is None:
            return
        try:
            if self._fresh and not self._rows and not complete:
                self.journal.unlink()
                return
            self.flush(complete=complete)
            if complete:
                self.journal.unlink()
                fsync_dir(self.path.parent)
        finally:
            os.close(self._fd)
            self._fd = None


def _lock(journal: Path, fd: int) -> None:
    """Lock the journal for this process; refuse if another sweep holds it or replaced it."""
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InputError(f"{journal} is in use by another running sweep") from None
    if os.fstat(fd).st_ino != os.stat(journal).st_ino:
        raise InputError(f"{journal} is in use by another running sweep")
