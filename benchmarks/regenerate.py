"""Benchmark of the model pipeline's one-off costs: regenerating every model's C code from its
SymPy declaration (against a 60 s budget), and compiling every library from a cold cache.

Both run in fresh processes, as a user's ``python -m symbolic regenerate`` and first import
do, so SymPy is never imported into the benchmark's own process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import entry

GROUP = "regenerate"
ORDER = 10
STEMS = {"compile": 10}

ROOT = Path(__file__).resolve().parents[1]  # the repository (for `python -m symbolic`)
REGENERATE_BUDGET_S = 60.0
# Builds every shipped model's library into ILC_CACHE_DIR and prints the seconds it took.
COMPILE_ALL = (
    "import time, pathlib; from generated import _build, manifest; t=time.perf_counter();"
    "[_build.ensure_library(n, pathlib.Path('generated')/e['c_source']) for n, e in "
    "manifest()['models'].items()]; print(time.perf_counter()-t)"
)


def _regenerate_s(out: Path) -> float:
    """Seconds that ``python -m symbolic regenerate --out out`` takes."""
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "symbolic", "regenerate", "--out", str(out)],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - t0


def _compile_s(cache: Path) -> float:
    """Seconds that compiling every model into the empty cache folder ``cache`` takes."""
    env = dict(os.environ, ILC_CACHE_DIR=str(cache))
    out = subprocess.run(
        [sys.executable, "-c", COMPILE_ALL],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def run(quick: bool) -> list[dict]:
    """Regenerating all models and compiling them from a cold cache (``quick`` is ignored).

    Returns
    -------
    list of dict
        The entries ``regenerate`` (against the budget) and ``compile`` (no baseline).
    """
    with tempfile.TemporaryDirectory() as tmp:
        regen = _regenerate_s(Path(tmp))
        compile_s = _compile_s(Path(tmp) / "cache")
    return [
        entry(
            "regenerate",
            regen,
            f"{REGENERATE_BUDGET_S:g} s budget for regenerating all models",
            REGENERATE_BUDGET_S,
        ),
        entry("compile", compile_s, "none (one-off cost, all models, cold cache)", None),
    ]
