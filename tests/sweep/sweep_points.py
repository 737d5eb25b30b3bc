"""Trivial point functions for the sweep engine's tests (workers import this module by name).

The tests put this folder on the workers' path: spawned processes inherit ``sys.path`` from
the test process, and the separately started Dask worker gets it through ``PYTHONPATH``.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np


def square(settings, point):
    """``x**2``, plus a few typed fields: an int, a bool, a numpy float, a list and text."""
    x = point["x"]
    return {
        "value": x**2,
        "scaled": float(np.float64(settings.get("scale", 1.0) * x)),
        "sign": int(np.sign(x)),
        "positive": bool(x > 0),
        "label": f"x={x:g}",
        "powers": [x, x**2, x**3],
    }


def mixed(settings, point):
    """Raises for x < 0, falls for 0 <= x < 1, diverges (with an infinite norm) for x >= 3."""
    x = point["x"]
    if x < 0:
        raise ValueError(f"negative x\n{x}")
    if x < 1:
        return {"value": x, "status": "fell", "error": "fell at step 2"}
    if x >= 3:
        return {"value": math.inf, "status": "diverged"}
    return {"value": x}


def slow(settings, point):
    """``square`` after a short sleep, so that a kill can land in the middle of a sweep."""
    time.sleep(settings.get("sleep_s", 0.05))
    return {"value": point["x"] ** 2, "y": point.get("y", 0.0)}


def crash(settings, point):
    """Kills its own worker process at x == 2 (as a segfault in compiled code would)."""
    if point["x"] == 2:
        os._exit(11)
    return {"value": point["x"]}


def bad(settings, point):
    """Results that are not rows, by x (0 to 4), and a valid one of numpy values (x = 5)."""
    x = point["x"]
    if x == 5:
        return {"v": np.float32(0.5), "n": np.int64(3), "arr": np.arange(3.0), "t": (1, 2.5)}
    return [
        [1.0],
        {"v": {"nested": 1}},
        {"status": "weird"},
        {"x": 1.0},
        {"error": 3},
    ][int(x)]
