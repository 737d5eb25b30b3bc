"""A sweep killed with SIGKILL and started again ends with the rows of an uninterrupted run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import sweep_points
import sweep_script
from conftest import ROOT

from ilc.sweep import read_sweep, run_sweep
from ilc.sweep.store import journal_path

SCRIPT = Path(sweep_script.__file__)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference") / "slow.parquet"
    run_sweep("slow", sweep_script.SETTINGS, sweep_script.POINTS, sweep_points.slow, out, workers=2)
    settings, table = read_sweep(out)
    return settings, table.schema, _without_times(table)


def _without_times(table):
    return [{**row, "wall_time_s": None} for row in table.to_pylist()]


def _finished(out: Path) -> set:
    """The points a restart will find: the journal's complete lines and the file's rows."""
    lines = journal_path(out).read_bytes().split(b"\n")[1:-1] if journal_path(out).exists() else []
    done = {json.loads(line)["point"] for line in lines}
    if out.exists():
        done |= set(read_sweep(out)[1].column("point").to_pylist())
    return done


def _kill_when(process: subprocess.Popen, out: Path, rows: int, timeout: float = 60.0) -> None:
    journal, end = journal_path(out), time.monotonic() + timeout
    while not (journal.exists() and journal.read_bytes().count(b"\n") >= rows + 1):
        assert process.poll() is None, "the sweep ended before it could be killed"
        assert time.monotonic() < end, f"no {rows} rows within {timeout} s"
        time.sleep(0.01)
    os.kill(process.pid, signal.SIGKILL)  # the sweep itself, not its workers
    process.wait(timeout=30)


@pytest.mark.parametrize(
    "rows, executor", [(0, "local"), (6, "local"), (6, "dask")], ids=["at-start", "mid", "to-dask"]
)
def test_a_killed_sweep_resumes_to_the_rows_of_an_uninterrupted_run(
    tmp_path, uninterrupted, rows, executor
):
    out = tmp_path / "slow.parquet"
    command = [sys.executable, str(SCRIPT), str(out)]
    process = subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    try:
        _kill_when(process, out, rows)
        finished = _finished(out)
        assert len(finished) >= rows and len(finished) < 30
        again = subprocess.run(
            command + [executor], cwd=ROOT, capture_output=True, text=True, timeout=120
        )
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)  # any worker it left (they exit on their own)
        except ProcessLookupError:
            pass
        process.stdout.close()
        process.stderr.close()
    assert again.returncode == 0, again.stderr
    result = json.loads(again.stdout.splitlines()[-1])
    assert (result["skipped"], result["done"], result["executor"]) == (len(finished), 30, executor)
    settings, table = read_sweep(out)
    assert (settings, table.schema, _without_times(table)) == uninterrupted
    assert [p.name for p in tmp_path.iterdir()] == ["slow.parquet"]  # no journal, no temp file
