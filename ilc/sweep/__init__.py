"""Sweeps: one computation at many points (a grid or Monte Carlo draws), run in parallel.

A sweep runs a point function ``fn(settings, point) -> dict`` at every point on local
processes or a :mod:`dask.distributed` cluster (:mod:`ilc.sweep.executors`), and streams one
row per point to a Parquet file with the sweep's settings in its metadata
(:mod:`ilc.sweep.store`; rows read back are checked by :mod:`ilc.sweep.readback`). A killed
sweep started again resumes where it stopped (:mod:`ilc.sweep.run`). What a sweep may ask of
the machine is checked first (:mod:`ilc.sweep.capacity`), a Dask cluster's faults end in one
line (:mod:`ilc.sweep.dask_cluster`). :mod:`ilc.sweep.grid` makes the points, one at a time;
:mod:`ilc.sweep.linear`, :mod:`ilc.sweep.walking` and :mod:`ilc.sweep.uncertainty` are the
point functions of the ``ilc sweep`` studies.
"""

from ilc.sweep.executors import run_points
from ilc.sweep.grid import grid_points, monte_carlo_points, parse_values, parse_variation
from ilc.sweep.run import SweepResult, run_sweep
from ilc.sweep.store import SweepStore, read_sweep

__all__ = [
    "SweepResult",
    "SweepStore",
    "grid_points",
    "monte_carlo_points",
    "parse_values",
    "parse_variation",
    "read_sweep",
    "run_points",
    "run_sweep",
]
