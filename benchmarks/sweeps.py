"""Benchmarks of sweeps: 2 workers against 1, and Dask's cost per point against local processes.

``sweep_gains_400``: a 20 x 20 cyclic PD map of the pendulum (``ilc sweep gains``, transient
growth over 100 powers);
``sweep_walk_16``: a 4 x 4 walking gain map of the compass gait (``ilc sweep walk-gains``,
``WALK_STEPS`` learning steps a point, scales 0.8-1.2 where every point walks: points of one
cost). Ours is the sweep on 2 local worker processes, the
baseline the same sweep on 1, so ``ratio`` is the speed-up; each entry also times 2 Dask
workers (a ``LocalCluster``) and reports Dask's overhead per point against local processes.
Every time includes starting the workers and each worker's one-off preparation (the walking
map designs its gains once per process), as a user's sweep does.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.timing import entry

GROUP = "sweeps"
ORDER = 100
STEMS = {"sweep_": 100}

WALK_STEPS = 2000


def _timed(kind, settings, points, fn, executor, workers, folder: Path, tag: str) -> float:
    from ilc.sweep.run import run_sweep

    out = folder / f"{kind}-{tag}.parquet"
    t0 = time.perf_counter()
    result = run_sweep(kind, settings, points, fn, out, executor=executor, workers=workers)
    elapsed = time.perf_counter() - t0
    if result.failed:
        raise RuntimeError(f"bench {kind}: {result.failed} points failed")
    return elapsed


def _entry(name, kind, settings, points, fn, folder, what) -> dict:
    one = _timed(kind, settings, points, fn, "local", 1, folder, "one")
    two = _timed(kind, settings, points, fn, "local", 2, folder, "two")
    dask = _timed(kind, settings, points, fn, "dask", 2, folder, "dask")
    return entry(
        name,
        two,
        f"the same {what} on 1 worker process (ours: 2; ratio = speed-up)",
        one,
        points=len(points),
        dask_s=dask,
        dask_speedup=one / dask,
        dask_overhead_per_point_ms=1e3 * (dask - two) / len(points),
    )


def run(quick: bool) -> list[dict]:
    """The ``sweep_gains_400`` and ``sweep_walk_16`` entries (see the module docstring)."""
    from ilc.sweep import grid
    from ilc.sweep.linear import gains_point, linear_settings
    from ilc.sweep.walking import walk_gains_point, walk_settings

    out = []
    with tempfile.TemporaryDirectory(prefix="ilc-bench-sweep-") as tmp:
        folder = Path(tmp)
        n = 10 if quick else 20
        # (transient growth over 100 powers: an unstable point's 3000 take most of a second)
        settings = linear_settings("pendulum", "pd", 20, True, max_power=100)
        axes = {"kp": list(np.linspace(0.0, 2.0, n)), "kd": list(np.linspace(0.02, 2.0, n))}
        points = grid.grid_points(axes)
        out.append(
            _entry(
                f"sweep_gains_{n * n}",
                "gains",
                settings,
                points,
                gains_point,
                folder,
                f"{n} x {n} cyclic PD map of the pendulum",
            )
        )
        steps = WALK_STEPS // 4 if quick else WALK_STEPS
        settings = walk_settings("compass_gait", steps)
        scales = list(np.linspace(0.8, 1.2, 4))  # all walk: points of one cost
        points = grid.grid_points({"kp_scale": scales, "kd_scale": scales})
        out.append(
            _entry(
                "sweep_walk_16",
                "walk-gains",
                settings,
                points,
                walk_gains_point,
                folder,
                f"4 x 4 walking gain map ({steps} steps a point)",
            )
        )
    return out
