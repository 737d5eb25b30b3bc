"""Rows read back from a sweep's journal or Parquet file, checked before a resume uses them.

A row must be a JSON object whose ``point`` is an integer index of the sweep (``0`` to
``points - 1``), given once, with a known ``status``. A row that is not is damage (an edit, a
disk fault, another program's write): the resume is refused in one line naming the file, the
line or row, what is wrong and what to do, before any point runs, and nothing is rewritten, so
the rows before the damage are kept.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ilc.errors import InputError

REMEDY_FILE = "move or remove it to run the sweep again, or choose another output"
REMEDY_JOURNAL = (
    "fix or delete that line (the lines before it are intact), or move the journal away "
    "to start those points again"
)
ROW_STATUSES = ("ok", "fell", "diverged", "error")


def point_count(settings: Any) -> int | None:
    """The number of points a sweep's settings declare (``None`` if they do not)."""
    total = settings.get("points") if isinstance(settings, dict) else None
    return total if isinstance(total, int) and not isinstance(total, bool) else None


def check_row(row: Any, total: int | None) -> int:
    """The point index of a row read back from a journal or a sweep file.

    Parameters
    ----------
    row : any
        The decoded row.
    total : int or None
        The sweep's number of points (its indices are ``0 .. total - 1``), if known.

    Returns
    -------
    int
        ``row["point"]``.

    Raises
    ------
    ValueError
        Saying what is wrong: not an object, a ``point`` that is not an integer or is out of
        the sweep's range, a missing or unknown ``status``.
    """
    if not isinstance(row, dict):
        raise ValueError(f"a row is a JSON object, got {type(row).__name__}")
    point = row.get("point")
    if isinstance(point, bool) or not isinstance(point, int):
        raise ValueError(f"'point' must be an integer index, got {json.dumps(point)[:40]}")
    if point < 0 or (total is not None and point >= total):
        span = f"0 to {total - 1}" if total is not None else "0 or more"
        raise ValueError(f"point {point} is outside the sweep's points ({span})")
    status = row.get("status")
    if status not in ROW_STATUSES:
        shown = "missing" if "status" not in row else json.dumps(status)[:40]
        raise ValueError(f"status {shown} is not one of {', '.join(ROW_STATUSES)}")
    return point


def one_line(exc: BaseException, limit: int = 200) -> str:
    """An exception's message on one line, at most ``limit`` characters."""
    return " ".join(str(exc).split())[:limit] or type(exc).__name__


def journal_rows(path: Path, lines: list[bytes], total: int | None) -> dict[int, dict]:
    """The rows of a journal's complete lines after its head (line 2 on), by point."""
    rows: dict[int, dict] = {}
    for number, line in enumerate(lines, start=2):
        try:
            row = json.loads(line)
            point = check_row(row, total)
            if point in rows:
                raise ValueError(f"point {point} appears twice")
        except (ValueError, TypeError, RecursionError) as exc:
            why = "not JSON" if isinstance(exc, json.JSONDecodeError) else str(exc)
            raise InputError(
                f"sweep journal {path} is corrupt at line {number} ({why}); {REMEDY_JOURNAL}"
            ) from None
        rows[point] = row
    return rows


def table_rows(path: Path, table: list[dict], encoded: list[str], total: int | None) -> dict:
    """The rows of a sweep file's table by point, its JSON-text columns ``encoded`` decoded."""
    rows: dict[int, dict] = {}
    for number, row in enumerate(table, start=1):
        try:
            for name in encoded:
                if row.get(name) is not None:
                    row[name] = json.loads(row[name])
            point = check_row(row, total)
            if point in rows:
                raise ValueError(f"point {point} appears twice")
        except (ValueError, TypeError, RecursionError) as exc:
            raise InputError(
                f"sweep file {path} is damaged at row {number}: {exc}; {REMEDY_FILE}"
            ) from None
        rows[point] = row
    return rows
