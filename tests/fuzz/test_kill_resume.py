"""Kill a run at a random (seeded) moment, resume it, and get what an uninterrupted run gives.

Two long runs that keep their progress on disk:

* ``walk-learn --method pd --checkpoint``: resumed from its checkpoint, its ``--json`` result
  must equal the uninterrupted run's;
* a sweep with its journal: resumed, its Parquet rows (all but the wall times) must equal the
  uninterrupted sweep's.

Each run is a real ``ilc`` process, sent SIGINT, SIGTERM or SIGKILL a seeded random time
after its work began (its progress bar shows). After the kill, nothing may be half-written:
every JSON file parses, every journal line but a torn last one parses, the Parquet store
reads. SIGINT and SIGTERM must end the run with status 130 and no traceback.
"""

from __future__ import annotations

import json
import os
import random
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from fuzz_support import ROOT, describe, fast_sweeps, isolated_env, python, run_cli

# 210 steps: a periodic checkpoint is saved at step 200 (CHECKPOINT_EVERY), near which the
# kill is aimed, so that SIGKILL can land in the middle of a save.
WALK_LEARN = ["walk-learn", "--method", "pd", "--gains", "thesis", "--steps", "210"]
WALK_LEARN += ["--checkpoint", "ck.json", "--json"]
SWEEP = ["sweep", "gains", "--plant", "siso", "--law", "pd", "--kp", "0:1:8", "--kd"]
SWEEP += ["0:1:8", "--samples", "12", "--out", "s.parquet", "--workers", "1"]
SIGNALS = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM, "SIGKILL": signal.SIGKILL}
SEED = 23


def _environment(home: Path) -> dict:
    from generated import _build

    env = dict(os.environ, PYTHONPATH=str(ROOT), HOME=str(home), MPLBACKEND="Agg")
    env["ILC_CACHE_DIR"] = str(_build.cache_dir())
    return env


def _learning_near_a_save(folder: Path) -> bool:
    """walk-learn's progress bar shows step 168 or later (it moves in tenths)."""
    counts = re.findall(rb"\] +(\d+)/", (folder / "stderr.txt").read_bytes())
    return bool(counts) and int(counts[-1]) >= 168


def _sweep_rows_written(folder: Path) -> bool:
    """The sweep's journal holds its settings and at least two rows."""
    journal = folder / "s.parquet.journal.jsonl"
    return journal.exists() and journal.read_bytes().count(b"\n") >= 3


STARTED = {"walk-learn": _learning_near_a_save, "sweep": _sweep_rows_written}


def _kill_at_random(argv, folder: Path, sig, rng: random.Random, home: Path):
    """Start ``ilc ARGV`` in ``folder``; once its work is under way (:data:`STARTED`), wait a
    random time, send ``sig``; return ``(status, stderr)``."""
    started = STARTED[argv[0]]
    err_path = folder / "stderr.txt"
    with open(err_path, "wb") as err, open(folder / "stdout.txt", "wb") as out:
        proc = subprocess.Popen(
            [python(), "-m", "ilc", *argv],
            cwd=folder,
            stdout=out,
            stderr=err,
            env=_environment(home),
        )
        deadline = time.monotonic() + 60
        while not started(folder) and proc.poll() is None:
            assert time.monotonic() < deadline, "the run never got under way"
            time.sleep(0.01)
        time.sleep(rng.uniform(0.0, 0.2))
        if proc.poll() is None:
            proc.send_signal(sig)
        status = proc.wait(timeout=120)
    return status, err_path.read_text(errors="replace")


def _nothing_half_written(folder: Path) -> None:
    for path in folder.iterdir():
        if path.suffix == ".json":
            json.loads(path.read_text())  # a checkpoint is replaced whole, or not at all
        elif path.name.endswith(".journal.jsonl"):
            lines = path.read_bytes().split(b"\n")
            for line in lines[:-1]:  # only the last line may be torn (it is cut on resume)
                json.loads(line)
        elif path.suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.read_table(path)
    leftovers = [p.name for p in folder.iterdir() if "tmp" in p.name.lower()]
    assert not leftovers, f"temporary files left: {leftovers}"


def _in(folder: Path, argv):
    here = os.getcwd()
    os.chdir(folder)
    try:
        with fast_sweeps():
            return run_cli(list(argv), seconds=120)
    finally:
        os.chdir(here)


def _rows(path: Path) -> list:
    import pyarrow.parquet as pq

    table = pq.read_table(path).drop_columns(["wall_time_s"]).sort_by("point")
    return table.to_pylist()


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The walk-learn JSON and the sweep rows of runs left alone."""
    folder = tmp_path_factory.mktemp("uninterrupted")
    learn = _in(folder, WALK_LEARN)
    assert learn.status in (0, 1), describe(learn)
    sweep = _in(folder, SWEEP)
    assert sweep.status == 0, describe(sweep)
    return json.loads(learn.out), _rows(folder / "s.parquet")


def _finished(folder: Path) -> bool:
    """The run had printed its whole result (its JSON parses) before the signal came."""
    try:
        json.loads((folder / "stdout.txt").read_text())
    except ValueError:
        return folder.joinpath("s.parquet").exists() and not any(folder.glob("*.journal.jsonl"))
    return True


def _check_status(name: str, status: int, err: str, folder: Path) -> None:
    assert "Traceback" not in err, err
    what = f"{name}: status {status}\n{err[-1500:]}"
    if status in (0, 1) or (status == -SIGNALS[name] and name != "SIGKILL"):
        # Done before the signal; a SIGINT or SIGTERM during the interpreter's exit (after the
        # result is out) ends it by the signal's default action.
        assert _finished(folder), what
    elif name == "SIGKILL":
        assert status == -signal.SIGKILL, what
    else:
        assert status == 130, what


@pytest.mark.parametrize("name", sorted(SIGNALS))
def test_walk_learn_killed_and_resumed_gives_the_uninterrupted_result(
    name, tmp_path, monkeypatch, uninterrupted
):
    isolated_env(monkeypatch, tmp_path / "home")
    rng = random.Random(f"{SEED}-walk-learn-{name}")
    status, err = _kill_at_random(WALK_LEARN, tmp_path, SIGNALS[name], rng, tmp_path / "home")
    _check_status(name, status, err, tmp_path)
    _nothing_half_written(tmp_path)
    resumed = _in(tmp_path, WALK_LEARN)
    assert resumed.status in (0, 1), describe(resumed)
    assert json.loads(resumed.out) == uninterrupted[0]


@pytest.mark.parametrize("name", sorted(SIGNALS))
def test_sweep_killed_and_resumed_gives_the_uninterrupted_rows(
    name, tmp_path, monkeypatch, uninterrupted
):
    isolated_env(monkeypatch, tmp_path / "home")
    rng = random.Random(f"{SEED}-sweep-{name}")
    status, err = _kill_at_random(SWEEP, tmp_path, SIGNALS[name], rng, tmp_path / "home")
    _check_status(name, status, err, tmp_path)
    _nothing_half_written(tmp_path)
    resumed = _in(tmp_path, SWEEP)
    assert resumed.status == 0, describe(resumed)
    assert _rows(tmp_path / "s.parquet") == uninterrupted[1]
