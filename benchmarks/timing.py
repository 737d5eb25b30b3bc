"""Timing helpers shared by the benchmark cases: best-of-N timing and the entry record."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(fn: Callable[[], object], repeats: int, number: int = 1) -> float:
    """Best per-call time of ``fn`` over ``repeats`` rounds of ``number`` calls."""
    fastest = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        fastest = min(fastest, (time.perf_counter() - t0) / number)
    return fastest


def entry(name, ours_s, baseline, baseline_s, **extra) -> dict:
    """One benchmark entry; ``ratio = baseline_s / ours_s`` (``None`` without a baseline)."""
    ratio = None if baseline_s is None else baseline_s / ours_s
    return {
        "name": name,
        "ours_s": ours_s,
        "baseline": baseline,
        "baseline_s": baseline_s,
        "ratio": ratio,
        **extra,
    }
