"""Strict JSON for results: non-finite numbers become ``null``, never ``Infinity``/``NaN``;
long results are written piece by piece (:func:`write`).

An infinite trial count or a diverged error is a legitimate result, but ``Infinity`` is not
JSON, and most readers (``jq``, browsers, pyarrow) reject it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np


def finite_or_none(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by ``None`` (recursively), numpy scalars
    and arrays converted to plain Python."""
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    elif isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    return obj


def dumps(obj: Any, **kwargs) -> str:
    """``json.dumps`` of :func:`finite_or_none` of ``obj``, refusing anything non-finite left."""
    return json.dumps(finite_or_none(obj), allow_nan=False, **kwargs)


#: Numbers of a 1-D array encoded per chunk by :func:`iter_json`.
ARRAY_CHUNK = 8192


def write(obj: Any, out: Callable[[str], Any], indent: int | None = None) -> None:
    """Write :func:`dumps` ``(obj, indent=indent)`` through ``out`` piece by piece.

    The text is the same as :func:`dumps` gives, but no piece holds more than one value of a
    list: an iterator (a generator) is written as a JSON list item by item, and a 1-D numpy
    array in chunks of :data:`ARRAY_CHUNK` numbers, so that a long output needs no more memory
    than one item. Values are encoded in order: a dict's later values may still be changed
    while an iterator before them runs.
    """
    for piece in iter_json(obj, indent):
        out(piece)


def iter_json(obj: Any, indent: int | None = None, level: int = 0) -> Iterator[str]:
    """The pieces of :func:`dumps` ``(obj, indent=indent)``, as :func:`write` writes them."""
    pad = "" if indent is None else "\n" + " " * (indent * (level + 1))
    close = "" if indent is None else "\n" + " " * (indent * level)
    sep = ", " if indent is None else ","
    if isinstance(obj, dict) and any(_streamed(v) for v in obj.values()):
        for i, key in enumerate(obj):
            yield ("{" if i == 0 else sep) + pad + json.dumps(str(key)) + ": "
            yield from iter_json(obj[key], indent, level + 1)
        yield close + "}"
    elif isinstance(obj, np.ndarray) and obj.ndim == 1:
        yield from _array_pieces(obj, pad, close, sep)
    elif isinstance(obj, Iterator):
        first = True
        for item in obj:
            yield ("[" if first else sep) + pad
            yield from iter_json(item, indent, level + 1)
            first = False
        yield "[]" if first else close + "]"
    else:
        text = dumps(obj, indent=indent)
        yield text if indent is None else text.replace("\n", "\n" + " " * (indent * level))


def _streamed(value: Any) -> bool:
    """Whether :func:`iter_json` writes ``value`` in pieces (else in one :func:`dumps`)."""
    return isinstance(value, Iterator) or (isinstance(value, np.ndarray) and value.ndim == 1)


def _array_pieces(arr: np.ndarray, pad: str, close: str, sep: str) -> Iterator[str]:
    """A 1-D array as a JSON list, :data:`ARRAY_CHUNK` numbers a piece."""
    if not arr.size:
        yield "[]"
        return
    for start in range(0, arr.size, ARRAY_CHUNK):
        body = dumps(arr[start : start + ARRAY_CHUNK])[1:-1]
        yield ("[" if start == 0 else sep) + pad + body.replace(", ", sep + pad)
    yield close + "]"
