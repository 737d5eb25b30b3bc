"""The append-only history sidecar of a checkpoint (:mod:`ilc.walker.checkpoint`).

A checkpoint ``F`` keeps its per-step history in ``F.history``: raw little-endian float64
rows, appended in chunks (one per save), each behind a header (:data:`HEADER`: magic, rows,
width, SHA-256 of the chunk's data). The state file ``F`` lists what of it is committed in
an *entry* ``{"rows", "width", "chunks", "bytes", "chain"}``, where ``chain`` is a SHA-256
chained over the chunks' digests, so the entry's size does not grow with the run.

Problems are raised as :class:`HistoryError`, whose message completes
``"checkpoint F: ..."``; the checkpoint module turns them into its own errors.
"""

from __future__ import annotations

import hashlib
import os
import struct
from numbers import Integral
from pathlib import Path
from typing import Any

import numpy as np

MAGIC = b"ILCHIST2"
HEADER = struct.Struct("<8sQQ32s")  # magic, rows, width, sha256 of the chunk's data
DTYPE = np.dtype("<f8")
ZERO_CHAIN = "0" * 64
ENTRY_KEYS = frozenset({"rows", "width", "chunks", "bytes", "chain"})


class HistoryError(Exception):
    """What is wrong with a history entry or file (completes ``"checkpoint F: ..."``)."""


def history_path(path) -> Path:
    """The history sidecar of checkpoint ``path``: ``<path>.history``."""
    path = Path(path)
    return path.with_name(path.name + ".history")


def chain(previous: str, chunk_sha: bytes) -> str:
    """Digest of the history prefix: each chunk's SHA-256 chained onto the previous digest."""
    return hashlib.sha256(bytes.fromhex(previous) + chunk_sha).hexdigest()


def empty_entry(width: int) -> dict[str, Any]:
    """The entry of a history with no rows yet."""
    return {"rows": 0, "width": width, "chunks": 0, "bytes": 0, "chain": ZERO_CHAIN}


def _is_int(v) -> bool:
    return isinstance(v, Integral) and not isinstance(v, bool)


def validate_entry(hist, width: int | None) -> dict[str, Any]:
    """Validate ``state.history`` (``rows``, ``width``, ``chunks``, ``bytes``, ``chain``).

    Its size does not grow with the run (one chained digest, not a table of chunks), so each
    save stays cheap however long the run.
    """
    if not isinstance(hist, dict) or set(hist) != ENTRY_KEYS:
        raise HistoryError(
            f"state.history must be an object with exactly the keys {sorted(ENTRY_KEYS)}"
        )
    counts = ("rows", "width", "chunks", "bytes")
    if not all(_is_int(hist[key]) and hist[key] >= 0 for key in counts) or hist["width"] < 1:
        raise HistoryError(
            "state.history.rows, .chunks and .bytes must be non-negative integers, "
            ".width a positive one"
        )
    if width is not None and hist["width"] != width:
        raise HistoryError(f"state.history.width is {hist['width']}, expected {width}")
    digest = hist["chain"]
    if not (
        isinstance(digest, str) and len(digest) == 64 and set(digest) <= set("0123456789abcdef")
    ):
        raise HistoryError("state.history.chain must be a SHA-256 hex digest")
    expected = hist["chunks"] * HEADER.size + hist["rows"] * hist["width"] * DTYPE.itemsize
    if hist["bytes"] != expected or (hist["rows"] == 0) != (hist["chunks"] == 0):
        raise HistoryError("state.history is inconsistent (its rows, chunks and bytes disagree)")
    return hist


def read(side: Path, hist: dict[str, Any]) -> np.ndarray:
    """Exactly the rows of history file ``side`` that ``hist`` covers; a tail is ignored.

    A file smaller than ``hist["bytes"]`` is refused without allocating the rows (an entry
    edited to claim 1e15 rows allocates nothing), and no chunk is read beyond the file's end.
    """
    width = hist["width"]
    if not hist["rows"]:
        return np.empty((0, width), dtype=float)
    try:
        fh = open(side, "rb")
    except OSError as exc:
        raise HistoryError(
            f"its history file {side} cannot be read ({exc.strerror or exc})"
        ) from None
    done, digest = 0, ZERO_CHAIN
    truncated = f"its history file {side} is truncated (chunk {{}} of {hist['chunks']})"
    with fh:
        size = os.fstat(fh.fileno()).st_size
        # Rows are allocated only if the file can hold what the entry claims; otherwise the
        # chunks are still checked, to say where the file ends.
        out = np.empty((hist["rows"], width), dtype=float) if size >= hist["bytes"] else None
        for i in range(hist["chunks"]):
            head = fh.read(HEADER.size)
            if len(head) < HEADER.size:
                raise HistoryError(truncated.format(i))
            magic, n, w, sha = HEADER.unpack(head)
            if magic != MAGIC or w != width or not 0 < n <= hist["rows"] - done:
                raise HistoryError(f"its history file {side} is corrupt (chunk {i} header)")
            if n * width * DTYPE.itemsize > size - fh.tell():  # before read() allocates it
                raise HistoryError(truncated.format(i))
            data = fh.read(n * width * DTYPE.itemsize)
            if hashlib.sha256(data).digest() != sha:
                raise HistoryError(f"its history file {side} is corrupt (chunk {i} checksum)")
            if out is not None:
                out[done : done + n] = np.frombuffer(data, dtype=DTYPE).reshape(n, width)
            done, digest = done + n, chain(digest, sha)
    if out is None or done != hist["rows"] or digest != hist["chain"]:
        raise HistoryError(f"its history file {side} is corrupt (it does not match the state)")
    return out


def is_foreign(side: Path) -> bool:
    """Whether ``side`` is a non-empty file that is not a history file (never overwrite it)."""
    if not side.exists() or not side.stat().st_size:
        return False
    with open(side, "rb") as fh:
        return fh.read(len(MAGIC)) != MAGIC


def append(side: Path, entry: dict[str, Any], rows: np.ndarray) -> dict[str, Any]:
    """Append ``rows`` to ``side`` as one chunk after the committed ``entry``; the new entry.

    A tail beyond ``entry["bytes"]`` (not committed) is cut off first; the file is fsynced,
    also when there is nothing to append. ``OSError`` propagates.
    """
    entry = dict(entry)
    new = np.ascontiguousarray(rows, dtype=DTYPE)
    with open(side, "r+b" if side.exists() else "wb") as fh:
        fh.truncate(entry["bytes"])  # drop a tail the state file does not list
        if len(new):
            data = new.tobytes()
            sha = hashlib.sha256(data).digest()
            fh.seek(entry["bytes"])
            fh.write(HEADER.pack(MAGIC, len(new), entry["width"], sha) + data)
            entry.update(
                rows=entry["rows"] + len(new),
                chunks=entry["chunks"] + 1,
                chain=chain(entry["chain"], sha),
                bytes=entry["bytes"] + HEADER.size + len(data),
            )
        fh.flush()
        os.fsync(fh.fileno())
    return entry
