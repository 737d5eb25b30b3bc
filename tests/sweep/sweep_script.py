"""A slow sweep run as its own process, for the kill-and-resume test.

``python sweep_script.py OUT [EXECUTOR]`` runs it (or resumes it) and prints its result as
JSON. Run as a script, its folder is on ``sys.path``, so ``sweep_points`` imports.
"""

from __future__ import annotations

import json
import sys

import sweep_points

from ilc.sweep import grid_points, run_sweep

SETTINGS = {"sleep_s": 0.05}
POINTS = grid_points({"x": [float(i) for i in range(30)], "y": [0.5]})


def main(out: str, executor: str = "local") -> None:
    result = run_sweep(
        "slow",
        SETTINGS,
        POINTS,
        sweep_points.slow,
        out,
        executor=executor,
        workers=2,
        flush_every=0.2,  # rewrites often, so that kills also land in them
    )
    print(json.dumps(result.to_json()))


if __name__ == "__main__":
    main(*sys.argv[1:])
