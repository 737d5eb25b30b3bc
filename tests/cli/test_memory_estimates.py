"""The memory guard is honest: what ``walk`` and ``learn`` estimate is within 2x of the peak
resident set they reach (``VmHWM`` of the child, from ``os.wait4``), less that of a run of the
same command at a trivial size, at two sizes each, ``--json`` included (it is streamed)."""

from __future__ import annotations

import json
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


def _peaks(runs: list[list[str]], tmp: Path) -> list[int]:
    """Peak resident bytes of ``ilc ARGV`` for every ARGV of ``runs``, run side by side (the
    stdout of run ``i`` into ``tmp / f"{i}.out"``)."""
    procs = []
    for i, argv in enumerate(runs):
        with open(tmp / f"{i}.out", "w") as fh:
            procs.append(
                subprocess.Popen(
                    [sys.executable, "-c", _PEAK, *argv],
                    cwd=ROOT,
                    stdout=fh,
                    stderr=subprocess.PIPE,
                    text=True,
                )
            )
    peaks = []
    for argv, proc in zip(runs, procs, strict=True):
        err = proc.communicate(timeout=120)[1]
        assert proc.returncode == 0, (argv, err[-500:])
        peaks.append(int(err.strip().splitlines()[-1].split()[1]) * 1024)
    return peaks


def _walk_estimate(steps: int) -> float:
    import generated
    from ilc.sim.hybrid import SimulationOptions, walk_memory_bytes

    return walk_memory_bytes(generated.get("compass_gait"), steps, SimulationOptions(rtol=1e-6))


WALK = ["walk", "--rtol", "1e-6", "--max-memory", "8G", "--steps"]


@pytest.mark.parametrize("as_json", [False, True])
def test_walk_estimate_is_within_2x_of_the_measured_peak(tmp_path, as_json):
    flags = ["--json"] if as_json else []
    sizes = (5000, 15000)
    base, *peaks = _peaks([[*WALK, str(n), *flags] for n in (1, *sizes)], tmp_path)
    for i, (steps, peak) in enumerate(zip(sizes, peaks, strict=True)):
        held, estimate = peak - base, _walk_estimate(steps)
        assert estimate / 2 <= held <= 2 * estimate, (steps, held, estimate)
        if as_json:
            data = json.loads((tmp_path / f"{i + 1}.out").read_text())
            assert len(data["steps"]) == steps == data["steps_completed"]


LEARN = ["learn", "--plant", "siso", "--law", "d", "--kd", "0.5", "--trials", "3"]


def test_learn_estimate_is_within_2x_of_the_measured_peak(tmp_path):
    from ilc.learn.runs import learn_memory_bytes

    sizes = (300, 600)
    runs = [[*LEARN, "--samples", str(m), "--json"] for m in (20, *sizes)]
    base, *peaks = _peaks(runs, tmp_path)
    for i, (samples, peak) in enumerate(zip(sizes, peaks, strict=True)):
        held = peak - base
        estimate = learn_memory_bytes(1, 1, 1, samples, 3) - learn_memory_bytes(1, 1, 1, 20, 3)
        assert estimate / 2 <= held <= 2 * estimate, (samples, held, estimate)
        assert len(json.loads((tmp_path / f"{i + 1}.out").read_text())["rms_state_error"]) == 3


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
