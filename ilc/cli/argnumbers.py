"""Numeric argument types of the ``ilc`` command line: counts, numbers, sizes and lists.

Each type turns a command-line word into a value or raises ``ArgumentTypeError``, which
argparse reports as ``ilc CMD: error: argument --flag: ...`` with exit status 2. No word
escapes as another exception: values that overflow (``1e400``, a count of 20 digits), that
are not finite (``nan``, ``inf``), negative where a count is meant, or written in non-ASCII
digits are refused here, so that no later ``int()``, ``deque(maxlen=)`` or allocation fails
on them (``tests/cli/test_flags_hostile.py`` drives every type with such words).
"""

from __future__ import annotations

import argparse
import math
import re

from ilc.core.resources import parse_size
from ilc.errors import InputError

#: The largest count a flag accepts: what an index, ``range`` or ``deque(maxlen=)`` can hold.
MAX_COUNT = 2**63 - 1
_DIGITS = re.compile(r"[0-9]+")


def _count(text: str) -> int | None:
    """``text`` as an ``int`` in ``[0, MAX_COUNT]`` written in ASCII digits, else ``None``."""
    word = str(text).strip()
    if not _DIGITS.fullmatch(word) or len(word) > 19:
        return None
    value = int(word)
    return value if value <= MAX_COUNT and str(value) == word else None


def memory_size(text: str) -> int:
    """``4G``, ``512M``, ``1e9`` -> bytes."""
    try:
        return parse_size(text, "")
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).strip()) from None


def keep_spec(text: str) -> int | None:
    """``all`` -> ``None``; ``last:N`` -> ``N``."""
    if text == "all":
        return None
    head, _, tail = text.partition(":")
    n = _count(tail)
    if head == "last" and n is not None and n >= 1:
        return n
    raise argparse.ArgumentTypeError(
        f"must be 'all' or 'last:N' with 1 <= N <= {MAX_COUNT}, got {text!r}"
    )


def positive_int(text: str) -> int:
    """A positive integer written as one (``1e3`` and ``2.5`` are refused), at most
    :data:`MAX_COUNT`."""
    value = _count(text)
    if value is None or value < 1:
        raise argparse.ArgumentTypeError(
            f"must be a positive integer (at most {MAX_COUNT}), got {text!r}"
        )
    return value


def nonnegative_int(text: str) -> int:
    """A non-negative integer written as one, at most :data:`MAX_COUNT`."""
    value = _count(text)
    if value is None:
        raise argparse.ArgumentTypeError(
            f"must be a non-negative integer (at most {MAX_COUNT}), got {text!r}"
        )
    return value


def finite_float(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except (ValueError, OverflowError):
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number, zero or above."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number above zero."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return value


def duration(text: str) -> float:
    """A time in seconds: a finite number above zero, or the word ``inf`` (no limit)."""
    if str(text).strip().lower() == "inf":
        return math.inf
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive seconds or inf, got {text!r}")
    return value


def tolerance(text: str) -> float:
    """An integration tolerance: a number in ``[1e-14, 1e-2]``."""
    value = finite_float(text)
    if not 1e-14 <= value <= 1e-2:
        raise argparse.ArgumentTypeError(
            f"a tolerance must lie in [1e-14, 1e-2] (double precision cannot deliver less), "
            f"got {text!r}"
        )
    return value


def _numbers(text: str) -> list[float] | None:
    """Comma-separated numbers, or ``None`` when a word is not one."""
    try:
        return [float(v) for v in str(text).split(",")]
    except (ValueError, OverflowError):
        return None


def state_vector(text: str) -> list[float]:
    """``q1,q2,dq1,dq2`` (one number per state of the model) -> finite floats; the count is
    checked against the model by the job."""
    values = _numbers(text)
    if values is None:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers, one per state (q1,q2,dq1,dq2), got {text!r}"
        )
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def param_assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` -> ``(NAME, VALUE)``, a finite number (checked against the model later)."""
    name, sep, value = text.partition("=")
    number = _numbers(value) if "," not in value else None
    if not sep or not name.strip() or not number or not math.isfinite(number[0]):
        raise argparse.ArgumentTypeError(f"must be NAME=VALUE with a finite number, got {text!r}")
    return name.strip(), number[0]


def gain_list(text: str) -> list[float]:
    """``a`` or ``a,b``: a gain row (one entry per output)."""
    values = _numbers(text)
    if values is None:
        raise argparse.ArgumentTypeError(f"must be comma-separated numbers, got {text!r}")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def feedback_gains(text: str):
    """``none``, ``lqr`` or ``KP,KD`` (two finite numbers >= 0)."""
    text = str(text).strip().lower()
    if text in ("none", "lqr"):
        return text
    values = _numbers(text)
    if values is None or len(values) != 2:
        raise argparse.ArgumentTypeError(f"expected none, lqr or KP,KD (two numbers), got {text!r}")
    if not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"KP and KD must be finite and >= 0, got {text!r}")
    return (values[0], values[1])


def feedback_fade(text: str):
    """``none`` or ``HOLD,FADE`` (steps at full strength, then steps to fade to zero)."""
    text = str(text).strip().lower()
    if text == "none":
        return None
    parts = text.split(",")
    hold, fade = (_count(v) for v in parts) if len(parts) == 2 else (None, None)
    if hold is None or fade is None:
        raise argparse.ArgumentTypeError(
            f"expected none or HOLD,FADE (two whole numbers of steps), got {text!r}"
        )
    if fade < 1:
        raise argparse.ArgumentTypeError(f"HOLD must be >= 0 and FADE >= 1, got {text!r}")
    return (hold, fade)
