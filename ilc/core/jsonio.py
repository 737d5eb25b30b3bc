"""Strict JSON for results: non-finite numbers become ``null``, never ``Infinity``/``NaN``.

An infinite trial count or a diverged error is a legitimate result, but ``Infinity`` is not
JSON, and most readers (``jq``, browsers, pyarrow) reject it.
"""

from __future__ import annotations

import json
import math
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
