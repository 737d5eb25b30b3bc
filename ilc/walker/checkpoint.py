"""Checkpoints of long runs: a small state file plus an append-only history sidecar.

A checkpoint ``F`` is two files:

* ``F`` itself, small JSON written atomically (temp file, fsync, ``os.replace``) and guarded by
  a SHA-256 checksum: the learning state (``k``, ``x0``, ``u``, ``n_prev``; floats written with
  ``repr``, which round-trips exactly), the run's settings, and what of the history it covers
  (rows, chunks, bytes, and a chained SHA-256 of the chunks, so its size is constant);
* ``F.history``, the per-step history as raw little-endian float64 rows, appended in chunks
  (one per save), each behind a header with its length and checksum
  (:mod:`ilc.walker.history_file`).

Each save appends only the rows since the previous save (linear, not quadratic, in the run
length) and then replaces ``F``. ``F`` is the authority: a history tail it does not list (a
kill between the append and the state write, or a torn append) is ignored on load and cut
off by the next save. So a run killed part-way and resumed ends bit for bit where an
uninterrupted run would. Loading refuses, with :class:`CheckpointError`, a file that is not
a checkpoint, is corrupt or truncated, has a malformed state, or comes from other settings.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import signal
import tempfile
import threading
from numbers import Integral, Real
from pathlib import Path
from typing import Any

import numpy as np

from ilc.core.resources import check_budget, check_file_budget
from ilc.errors import InputError, OutputPathError
from ilc.walker import history_file
from ilc.walker.history_file import HistoryError, history_path

FORMAT = 2


class CheckpointError(InputError):
    """A checkpoint that cannot be used: corrupt, truncated, malformed, or from a different run."""


class CheckpointWriteError(CheckpointError, OutputPathError):
    """A checkpoint that could not be written (disk full, permissions, ...)."""


def _digest(payload: str) -> str:
    return hashlib.sha256(payload.encode()).hexdigest()


def _canonical(settings: dict[str, Any]) -> Any:
    return json.loads(json.dumps(settings, sort_keys=True))


@contextlib.contextmanager
def _signals_deferred():
    """Hold SIGINT/SIGTERM until the block ends, so that a second Ctrl-C cannot cut a save short.

    The Python handlers are swapped for a recorder and the first signal caught is re-delivered
    to the original handler afterwards (a thread mask would not do: a process-wide signal goes
    to any thread that does not block it, such as a BLAS worker).
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # only the main thread may set handlers (and only it receives them)
        return
    caught = []
    old = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        handler = signal.getsignal(sig)
        if handler not in (signal.SIG_IGN, None):
            old[sig] = signal.signal(sig, lambda signum, frame: caught.append((signum, frame)))
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        if caught:
            signum, frame = caught[0]
            if callable(old[signum]):
                old[signum](signum, frame)  # e.g. raises KeyboardInterrupt
            else:  # SIG_DFL: let the default action happen now
                signal.raise_signal(signum)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # not supported everywhere (Windows); the rename is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


# -- reading and validating -------------------------------------------------------------------


def _fail(path: Path, what: str) -> CheckpointError:
    return CheckpointError(
        f"checkpoint {path}: {what}; delete it (and {history_path(path).name}) to start afresh"
    )


def _is_int(v) -> bool:
    return isinstance(v, Integral) and not isinstance(v, bool)


def _finite_number(v) -> bool:
    if not isinstance(v, Real) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:  # a huge JSON integer
        return False


def _float_array(path: Path, name: str, value, shape: tuple[int, ...] | None) -> np.ndarray:
    """``value`` as a finite float array of ``shape``, or :class:`CheckpointError`."""
    if not isinstance(value, list):
        raise _fail(path, f"state.{name} must be a list of numbers, got {type(value).__name__}")
    try:
        arr = np.array(value, dtype=object)
    except ValueError:  # ragged nesting
        raise _fail(path, f"state.{name} is not a rectangular array of numbers") from None
    if shape is not None and arr.shape != tuple(shape):
        raise _fail(path, f"state.{name} has shape {arr.shape}, expected {tuple(shape)}")
    if not all(_finite_number(v) for v in arr.ravel()):
        raise _fail(path, f"state.{name} must hold finite numbers only")
    return np.array(arr.ravel().tolist(), dtype=float).reshape(arr.shape)


def _read_outer(path: Path, max_memory: int | None = None) -> dict[str, Any]:
    """The checksummed payload of ``path`` as a dict (format, settings, state); a file too
    large to parse within ``max_memory`` is refused by its size, unread."""
    check_file_budget(path, f"checkpoint {path}", max_memory)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or type(exc).__name__
        raise _fail(path, f"unreadable ({reason})") from None
    try:
        outer = json.loads(text)
    except ValueError:
        raise _fail(path, "unreadable (not JSON; truncated?)") from None
    if not isinstance(outer, dict) or set(outer) != {"sha256", "payload"}:
        raise _fail(
            path, "is not a checkpoint (expected a JSON object with exactly 'sha256' and 'payload')"
        )
    if not isinstance(outer["payload"], str) or not isinstance(outer["sha256"], str):
        raise _fail(path, "is not a checkpoint ('sha256' and 'payload' must be strings)")
    if _digest(outer["payload"]) != outer["sha256"]:
        raise _fail(path, "is corrupt (checksum mismatch)")
    try:
        inner = json.loads(outer["payload"])
    except ValueError:
        raise _fail(path, "is corrupt (the payload is not JSON)") from None
    if not isinstance(inner, dict):
        raise _fail(path, f"is malformed (the payload is a {type(inner).__name__}, not an object)")
    missing = [key for key in ("format", "settings", "state") if key not in inner]
    if missing:
        raise _fail(path, f"is malformed (no {', '.join(repr(m) for m in missing)} in the payload)")
    if inner["format"] != FORMAT:
        raise _fail(path, f"has format {inner['format']!r}, expected {FORMAT}")
    if not isinstance(inner["settings"], dict) or not isinstance(inner["state"], dict):
        raise _fail(path, "is malformed ('settings' and 'state' must be objects)")
    return inner


def load(
    path,
    settings: dict[str, Any],
    shapes: dict[str, tuple[int, ...]] | None = None,
    width: int | None = None,
    max_memory: int | None = None,
) -> dict[str, Any] | None:
    """The saved state, or ``None`` if there is no checkpoint yet.

    Parameters
    ----------
    path : str or Path
        The checkpoint (its history is ``<path>.history``).
    settings : dict
        The settings of the run about to resume; the checkpoint's must be equal.
    shapes : dict, optional
        Expected shapes of the state's arrays, e.g. ``{"x0": (4,), "u": (8, 2)}``.
    width : int, optional
        Expected number of float64 columns of a history row.
    max_memory : int, optional
        The memory budget the history's rows must fit (default: half the available memory);
        the history file must also hold the bytes its entry claims. Both are checked before
        the rows are allocated.

    Returns
    -------
    dict or None
        ``{"k", "x0", "u", "n_prev", "history"}``: ``x0`` and ``u`` float arrays, ``history``
        a ``(k, width)`` float array of the first ``k`` rows.

    Raises
    ------
    CheckpointError
        One line naming the file and what is wrong with it.
    MemoryBudgetError
        If the history's rows would not fit ``max_memory``.
    """
    path = Path(path)
    shapes = shapes or {}
    if not path.exists():
        _check_stale_history(path)
        return None
    inner = _read_outer(path, max_memory)
    if inner["settings"] != _canonical(settings):
        raise CheckpointError(
            f"checkpoint {path} belongs to a run with other settings; use another file"
        )
    state = inner["state"]
    expected = {"k", "x0", "u", "n_prev", "history"}
    if set(state) != expected:
        raise _fail(
            path, f"state must have exactly the keys {sorted(expected)}, got {sorted(state)}"
        )
    k, n_prev = state["k"], state["n_prev"]
    if not _is_int(k) or k < 0:
        raise _fail(path, f"state.k must be a non-negative integer, got {k!r}")
    m = shapes.get("u", (None,))[0]
    if not _is_int(n_prev) or n_prev < 0 or (m is not None and n_prev > m):
        top = "M" if m is None else m
        raise _fail(path, f"state.n_prev must be an integer in [0, {top}], got {n_prev!r}")
    out = {"k": int(k), "n_prev": int(n_prev)}
    for name in ("x0", "u"):
        out[name] = _float_array(path, name, state[name], shapes.get(name))
    hist = _history_entry(path, state["history"], width)
    if hist["rows"] != k:
        raise _fail(path, f"state.history covers {hist['rows']} rows but state.k is {k}")
    check_budget(
        8.0 * hist["rows"] * hist["width"],
        f"checkpoint {path}, whose history claims {hist['rows']} rows,",
        max_memory,
        hint="is the file damaged? use another file or remove it",
    )
    try:
        out["history"] = history_file.read(history_path(path), hist)
    except HistoryError as exc:
        raise _fail(path, str(exc)) from None
    return out


def _history_entry(path: Path, hist, width: int | None) -> dict[str, Any]:
    """``state.history`` validated (:func:`ilc.walker.history_file.validate_entry`)."""
    try:
        return history_file.validate_entry(hist, width)
    except HistoryError as exc:
        raise _fail(path, str(exc)) from None


def _check_stale_history(path: Path) -> None:
    """Without a state file the history sidecar will be overwritten: refuse a foreign file."""
    side = history_path(path)
    if side.is_dir():
        raise _fail(path, f"{side} is a folder, not a history file")
    if history_file.is_foreign(side):
        raise CheckpointError(
            f"checkpoint {path}: {side} exists and is not a checkpoint "
            f"history; move it or use another checkpoint name"
        )


# -- writing ------------------------------------------------------------------------------------


def save(path, state: dict[str, Any], settings: dict[str, Any]) -> None:
    """Checkpoint ``state`` (``k``, ``x0``, ``u``, ``n_prev``, ``history`` with >= ``k`` rows).

    Appends the history rows not yet in ``<path>.history`` as one chunk (after cutting off any
    tail the state file does not list), fsyncs it, then replaces ``path`` atomically. SIGINT
    and SIGTERM are held during the save, so an interrupt lands before or after it, never
    inside. Raises :class:`CheckpointWriteError` (one line) if the files cannot be written;
    the previous checkpoint then stays valid.
    """
    path = Path(path)
    k = int(state["k"])
    hist = np.asarray(state["history"], dtype=float)[:k]
    with _signals_deferred():
        try:
            _save(path, k, state, hist, settings)
        except OSError as exc:
            raise CheckpointWriteError(
                f"cannot write checkpoint {path} at step {k}: {exc.strerror or exc}"
            ) from None


def _save(path: Path, k: int, state, hist: np.ndarray, settings) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    width = int(hist.shape[1])
    if path.exists():  # the state file on disk says what of the history is committed
        entry = dict(_history_entry(path, _read_outer(path)["state"]["history"], width))
    else:
        entry = history_file.empty_entry(width)
    if entry["rows"] > k:
        raise CheckpointError(
            f"checkpoint {path} already holds {entry['rows']} steps, more than this run's {k}"
        )
    entry = history_file.append(history_path(path), entry, hist[entry["rows"] : k])
    small = {
        "k": k,
        "x0": np.asarray(state["x0"], dtype=float).tolist(),
        "u": np.asarray(state["u"], dtype=float).tolist(),
        "n_prev": int(state["n_prev"]),
        "history": entry,
    }
    payload = json.dumps({"format": FORMAT, "settings": settings, "state": small}, sort_keys=True)
    _write_atomic(path, json.dumps({"sha256": _digest(payload), "payload": payload}))
