"""Argument types of the ``ilc`` command line, and a parser whose errors take one line.

Each type turns a command-line word into a value or raises ``ArgumentTypeError``, which
argparse reports as ``ilc CMD: error: argument --flag: ...`` with exit status 2.
"""

from __future__ import annotations

import argparse
import math
from typing import List, Optional

from ilc.core.resources import parse_size
from ilc.errors import InputError


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``ilc walk: error: ...``) and exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def nonempty_path(text: str) -> str:
    """A path that is not empty (an empty one would mean ``.`` or, once joined, ``/``)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must be a non-empty path")
    return text


def memory_size(text: str) -> int:
    """``4G``, ``512M``, ``1e9`` -> bytes."""
    try:
        return parse_size(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("max_memory", "must be")) from None


def keep_spec(text: str) -> Optional[int]:
    """``all`` -> ``None``; ``last:N`` -> ``N``."""
    if text == "all":
        return None
    head, _, tail = text.partition(":")
    if head == "last" and tail.isdigit() and int(tail) >= 1:
        return int(tail)
    raise argparse.ArgumentTypeError(f"must be 'all' or 'last:N' with N >= 1, got {text!r}")


def positive_int(text: str) -> int:
    """A positive integer written as one (``1e3`` and ``2.5`` are refused)."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < 1 or str(value) != text.strip():
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def finite_float(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def state_vector(text: str) -> List[float]:
    """``q1,q2,dq1,dq2`` -> four finite floats."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be 4 comma-separated numbers q1,q2,dq1,dq2, got {text!r}"
        ) from None
    if len(values) != 4:
        raise argparse.ArgumentTypeError(
            f"must have 4 entries q1,q2,dq1,dq2, got {len(values)} in {text!r}"
        )
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def gain_list(text: str) -> List[float]:
    """``a`` or ``a,b``: a gain row (one entry per output)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values
