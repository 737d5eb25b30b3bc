"""The points of a sweep: grids of values and Monte Carlo draws within bounds.

A point is a dict from coordinate names to floats, such as ``{"kp": 0.5, "kd": 0.1}``. A grid
is the Cartesian product of one list of values per axis (``"a,b,c"`` or ``"start:stop:num"``);
a Monte Carlo study draws every varied parameter uniformly within its bounds
(``"m_h=-20%:+20%"`` of the nominal, or ``"m_h=8:12"``), reproducibly from a seed.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ilc.errors import InputError

MAX_POINTS = 1_000_000  # a sweep is one row per point, held in memory: refuse typos like 1:2:1e9


def check_count(count: int, what: str) -> int:
    """``count`` points, or :class:`InputError` naming ``what`` if more than ``MAX_POINTS``.

    Counts are Python integers, so ``10**12 ** 3`` is compared, never allocated.
    """
    if count > MAX_POINTS:
        raise InputError(
            f"{what} make {count} points, more than the limit of {MAX_POINTS}; sweep fewer values"
        )
    return int(count)


class LazyPoints(Sequence):
    """Points made one at a time from their index: a sweep of a million points holds none.

    Parameters
    ----------
    count : int
        The number of points.
    make : callable
        ``make(i) -> dict``, the point of index ``i`` in ``0 .. count - 1``.
    """

    def __init__(self, count: int, make: Callable[[int], dict[str, float]]):
        self._count, self._make = int(count), make

    def __len__(self) -> int:
        return self._count

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self._count))]
        i = int(index) + (self._count if int(index) < 0 else 0)
        if not 0 <= i < self._count:
            raise IndexError(f"point {index} is out of range (0 to {self._count - 1})")
        return self._make(i)

    def __iter__(self):
        return (self._make(i) for i in range(self._count))


def lazy_grid(axes: Mapping[str, Sequence[float]], what: str = "the axes") -> LazyPoints:
    """:func:`grid_points` made on demand: the same points in the same order, none built.

    ``what`` names the flags in the error for too many points.
    """
    if not axes:
        raise InputError("a grid needs at least one axis")
    names = list(axes)
    values = [[float(v) for v in axes[name]] for name in names]
    for name, axis in zip(names, values, strict=True):
        if not axis:
            raise InputError(f"{name}: the axis has no values")
    count = check_count(math.prod(len(v) for v in values), what)

    def make(i: int) -> dict[str, float]:
        point = {}
        for name, axis in zip(reversed(names), reversed(values), strict=True):
            i, j = divmod(i, len(axis))
            point[name] = axis[j]
        return {name: point[name] for name in names}

    return LazyPoints(count, make)


def _number(text: str, name: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{name}: {what} must be a number, got {text.strip()!r}") from None
    if not math.isfinite(value):
        raise InputError(f"{name}: {what} must be finite, got {text.strip()!r}")
    return value


def parse_values(text: str, name: str) -> list[float]:
    """The values of one axis: ``"a,b,c"`` or ``"start:stop:num"`` (``num`` points, inclusive).

    Parameters
    ----------
    text : str
        A comma-separated list of numbers, or ``start:stop:num`` for
        ``numpy.linspace(start, stop, num)`` with ``num`` a positive integer.
    name : str
        The axis, named in error messages.

    Returns
    -------
    list of float
        Finite and distinct values, in the given order.

    Raises
    ------
    InputError
        One line naming ``name``: empty text, a non-number, a non-finite value, a bad ``num``,
        repeated values, or more than ``MAX_POINTS`` values.
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"{name}: give values as 'a,b,c' or 'start:stop:num', got {text!r}")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(f"{name}: a range is 'start:stop:num', got {text!r}")
        start, stop = (
            _number(p, name, w) for p, w in zip(parts[:2], ("start", "stop"), strict=True)
        )
        try:
            num = int(parts[2])
        except ValueError:
            num = 0
        if num < 1 or num > MAX_POINTS:
            raise InputError(
                f"{name}: num in 'start:stop:num' must be an integer in [1, {MAX_POINTS}], "
                f"got {parts[2].strip()!r}"
            )
        if num > 1 and start == stop:
            raise InputError(f"{name}: start and stop are equal; give num 1 or another stop")
        values = [float(v) for v in np.linspace(start, stop, num)]
    else:
        items = text.split(",")
        if any(not item.strip() for item in items):
            raise InputError(f"{name}: empty entry in the list {text!r}")
        values = [_number(item, name, "every value") for item in items]
    if len(set(values)) != len(values):
        raise InputError(f"{name}: repeated values in {text!r}")
    return values


def grid_points(axes: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """The Cartesian product of the axes, in their key order, the last key varying fastest.

    Parameters
    ----------
    axes : dict of str to list of float
        One non-empty list of values per coordinate.

    Returns
    -------
    list of dict
        One ``{name: value}`` per point, ``prod(len(values))`` points.

    Raises
    ------
    InputError
        For no axes, an empty axis, or more than ``MAX_POINTS`` points.
    """
    if not axes:
        raise InputError("a grid needs at least one axis")
    names = list(axes)
    size = 1
    for name in names:
        if len(axes[name]) == 0:
            raise InputError(f"{name}: the axis has no values")
        size *= len(axes[name])
    if size > MAX_POINTS:
        raise InputError(f"the grid has {size} points, more than the limit of {MAX_POINTS}")
    values = [[float(v) for v in axes[name]] for name in names]
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values)]


def _bound(text: str, name: str, nominal: float) -> float:
    text = text.strip()
    if text.endswith("%"):
        return nominal * (1.0 + _number(text[:-1], name, "a percentage") / 100.0)
    return _number(text, name, "a bound")


def parse_variation(text: str, nominal: Mapping[str, float]) -> tuple[str, float, float]:
    """One varied parameter: ``"m_h=-20%:+20%"`` (percent of the nominal) or ``"m_h=8:12"``.

    Parameters
    ----------
    text : str
        ``NAME=LOW:HIGH``; each bound is a number, or a signed percentage of the nominal value.
    nominal : dict of str to float
        The parameters that may vary, with their nominal values.

    Returns
    -------
    (str, float, float)
        The name and the bounds, ``low <= high`` (percentages of a negative nominal are
        ordered too).

    Raises
    ------
    InputError
        For a malformed text, an unknown name (the known ones are listed), non-finite bounds
        or absolute bounds with ``low > high``.
    """
    if not isinstance(text, str) or "=" not in text:
        raise InputError(f"a variation is 'NAME=LOW:HIGH' (e.g. 'm_h=-20%:+20%'), got {text!r}")
    name, _, bounds = text.partition("=")
    name = name.strip()
    if name not in nominal:
        known = ", ".join(sorted(nominal)) or "none"
        raise InputError(f"unknown parameter {name!r} in {text!r}; known: {known}")
    parts = bounds.split(":")
    if len(parts) != 2:
        raise InputError(f"{name}: bounds are 'LOW:HIGH', got {bounds!r}")
    low, high = (_bound(p, name, float(nominal[name])) for p in parts)
    if not (math.isfinite(low) and math.isfinite(high)):
        raise InputError(f"{name}: the bounds {bounds!r} are not finite")
    if any(p.strip().endswith("%") for p in parts):
        low, high = min(low, high), max(low, high)
    if low > high:
        raise InputError(f"{name}: low bound {low!r} is above the high bound {high!r}")
    return name, low, high


def monte_carlo_points(
    variations: Sequence[tuple[str, float, float]], n: int, seed: int
) -> list[dict[str, float]]:
    """``n`` points drawn uniformly within the bounds, reproducibly from ``seed``.

    The draws are ``numpy.random.default_rng(seed).uniform(low, high, (n, k))`` for the ``k``
    variations in their given order, row by row: a study of ``n + m`` points starts with the
    ``n`` points of the shorter one.

    Parameters
    ----------
    variations : list of (str, float, float)
        ``(name, low, high)``, as from :func:`parse_variation`; names distinct.
    n : int
        Number of points, in ``[1, MAX_POINTS]``.
    seed : int
        A non-negative integer.

    Returns
    -------
    list of dict
        ``{name: value}`` per point, in the variations' order.
    """
    names, draws = _draws(variations, n, seed)
    return [dict(zip(names, (float(v) for v in row), strict=True)) for row in draws]


def lazy_monte_carlo(
    variations: Sequence[tuple[str, float, float]], n: int, seed: int
) -> LazyPoints:
    """:func:`monte_carlo_points` made on demand from one ``(n, k)`` array of draws."""
    names, draws = _draws(variations, n, seed)
    return LazyPoints(
        len(draws), lambda i: dict(zip(names, (float(v) for v in draws[i]), strict=True))
    )


def _draws(variations, n, seed) -> tuple[list[str], np.ndarray]:
    """The names and the ``(n, k)`` uniform draws of :func:`monte_carlo_points`."""
    if not variations:
        raise InputError("a Monte Carlo study needs at least one varied parameter")
    names = [v[0] for v in variations]
    if len(set(names)) != len(names):
        raise InputError(f"a parameter is varied twice: {', '.join(names)}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_POINTS:
        raise InputError(f"n must be an integer in [1, {MAX_POINTS}], got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    low = np.array([float(v[1]) for v in variations])
    high = np.array([float(v[2]) for v in variations])
    if not (np.isfinite(low).all() and np.isfinite(high).all()) or (low > high).any():
        raise InputError("every variation needs finite bounds with low <= high")
    draws = np.random.default_rng(int(seed)).uniform(low, high, size=(int(n), len(names)))
    return names, draws
