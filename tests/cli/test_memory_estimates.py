"""The memory guard is honest: what ``walk`` and ``learn`` estimate is within 2x of the peak
resident set they reach (``VmHWM`` of the child, from ``os.wait4``), less that of a run of the
same command at a trivial size, at two sizes each, ``--json`` included (it is streamed)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


# Runs ``ilc`` and, at its exit, writes its peak resident set (VmHWM, reset by exec, unlike
# the rusage of a forked child) as the last line of stderr.
_PEAK = """
import runpy, sys
sys.argv = ["ilc", *sys.argv[1:]]
try:
    runpy.run_module("ilc", run_name="__main__", alter_sys=True)
finally:
    hwm = [line for line in open("/proc/self/status") if line.startswith("VmHWM")]
    sys.stderr.write("\\nVmHWM " + hwm[0].split()[1] + "\\n")
"""


def _peak(argv: list[str], out: Path) -> int:
    """Peak resident bytes of ``ilc ARGV`` (its stdout into ``out``)."""
    with open(out, "w") as fh:
        proc = subprocess.run(
            [sys.executable, "-c", _PEAK, *argv],
            cwd=ROOT,
            stdout=fh,
            stderr=subprocess.PIPE,
            text=True,
        )
    assert proc.returncode == 0, (argv, proc.stderr[-500:])
    return int(proc.stderr.strip().splitlines()[-1].split()[1]) * 1024


def _walk_estimate(steps: int) -> float:
    import generated
    from ilc.cli.passive_walks import walk_memory_bytes
    from ilc.sim.hybrid import SimulationOptions

    return walk_memory_bytes(generated.get("compass_gait"), steps, SimulationOptions(rtol=1e-6))


WALK = ["walk", "--rtol", "1e-6", "--max-memory", "8G", "--steps"]


@pytest.mark.parametrize("as_json", [False, True])
def test_walk_estimate_is_within_2x_of_the_measured_peak(tmp_path, as_json):
    flags = ["--json"] if as_json else []
    base = _peak([*WALK, "1", *flags], tmp_path / "base.out")
    for steps in (5000, 15000):
        held = _peak([*WALK, str(steps), *flags], tmp_path / "out") - base
        estimate = _walk_estimate(steps)
        assert estimate / 2 <= held <= 2 * estimate, (steps, held, estimate)
        if as_json:
            data = json.loads((tmp_path / "out").read_text())
            assert len(data["steps"]) == steps == data["steps_completed"]


LEARN = ["learn", "--plant", "siso", "--law", "d", "--kd", "0.5", "--trials", "3"]


def test_learn_estimate_is_within_2x_of_the_measured_peak(tmp_path):
    from ilc.learn.runs import learn_memory_bytes

    base = _peak([*LEARN, "--samples", "20", "--json"], tmp_path / "base.out")
    for samples in (300, 600):
        held = _peak([*LEARN, "--samples", str(samples), "--json"], tmp_path / "out") - base
        estimate = learn_memory_bytes(1, 1, 1, samples, 3) - learn_memory_bytes(1, 1, 1, 20, 3)
        assert estimate / 2 <= held <= 2 * estimate, (samples, held, estimate)
        assert len(json.loads((tmp_path / "out").read_text())["rms_state_error"]) == 3


def test_learn_json_is_the_same_streamed_or_built(capsys):
    from ilc.cli.main import main
    from ilc.core.jsonio import dumps

    assert main([*LEARN[:-1], "40", "--json"]) == 0
    streamed = capsys.readouterr().out
    from ilc.cli import linear_ilc

    problem = linear_ilc.ilc_problem("siso", "d", kd=[0.5], trials=40)
    built = dumps(linear_ilc.learn_job(problem, 40).to_json())
    assert streamed == built + "\n"


def test_a_walk_over_the_budget_is_refused_at_its_honest_size():
    # 40000 steps need about 76 MB (measured above): a 50 MB limit refuses them, naming the flag.
    proc = subprocess.run(
        [sys.executable, "-m", "ilc", *WALK[:-3], "--max-memory", "50M", "--steps", "40000"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert "--max-memory" in proc.stderr and "max_memory" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
