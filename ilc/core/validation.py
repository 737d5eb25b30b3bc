"""Argument checks shared by every layer: one message style, one exception type.

Each check returns the value converted (``int`` or ``float``) or raises
:class:`~ilc.errors.InputError` naming the parameter, for example
``"steps must be a positive integer, got 0"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ilc.errors import InputError


def positive_int(value, name: str) -> int:
    """``value`` as an ``int >= 1``; bools and floats are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def int_at_least(value, minimum: int, name: str) -> int:
    """``value`` as an ``int >= minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def nonnegative_int(value, name: str) -> int:
    """``value`` as an ``int >= 0``; bools and floats are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise InputError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)


def positive_finite(value, name: str) -> float:
    """``value`` as a finite ``float > 0``; bools, strings and other non-numbers are refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a positive number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{name} must be a positive number, got {value!r}")
    return v


def substeps(value, name: str = "substeps") -> int:
    """A number of integration substeps per sample: a positive integer."""
    return positive_int(value, name)


def finite_vector(value, names: Sequence[str], what: str) -> np.ndarray:
    """``value`` as a finite float vector with one entry per name.

    Returns
    -------
    numpy.ndarray, shape (len(names),)
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise InputError(f"{what} must be real numbers, got dtype {arr.dtype}")
    v = arr.astype(float)
    if v.shape != (len(names),):
        raise InputError(
            f"{what} must have {len(names)} entries ({', '.join(names)}), got shape {v.shape}"
        )
    if not np.isfinite(v).all():  # (the method: np.all costs a microsecond more)
        raise InputError(f"{what} is not finite: {v.tolist()}")
    return v
