"""The executors: the same rows from local processes, a LocalCluster and a separate cluster;
failing, falling and crashing points; interrupts; bad choices refused before any work."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest
import sweep_points

from ilc.errors import InputError, OutputPathError
from ilc.sweep import dask_cluster, executors, grid_points, read_sweep, run_sweep
from ilc.sweep.store import journal_path

HERE = Path(__file__).resolve().parent
DASK = Path(sys.executable).with_name("dask")
POINTS = grid_points({"x": [-1.0, 0.0, 0.5, 2.0], "y": [1.0, 2.0]})
SETTINGS = {"scale": 3.0}


def _rows(path):
    """The file's rows without their run times, and its settings."""
    settings, table = read_sweep(path)
    return settings, table.schema, [{**r, "wall_time_s": None} for r in table.to_pylist()]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "square.parquet"
    result = run_sweep("square", SETTINGS, POINTS, sweep_points.square, out, workers=2)
    assert result.to_json()["statuses"] == {"ok": 8, "fell": 0, "diverged": 0, "error": 0}
    return _rows(out)


def test_local_rows_hold_the_coordinates_results_and_status(reference):
    settings, schema, rows = reference
    assert settings["kind"] == "square" and settings["scale"] == 3.0 and settings["points"] == 8
    assert [r["point"] for r in rows] == list(range(8))
    assert rows[5] == {
        "point": 5,
        "x": 0.5,
        "y": 2.0,
        "value": 0.25,
        "scaled": 1.5,
        "sign": 1,
        "positive": True,
        "label": "x=0.5",
        "powers": [0.5, 0.25, 0.125],
        "status": "ok",
        "error": "",
        "wall_time_s": None,
    }


def test_a_local_cluster_gives_the_same_rows(reference, tmp_path):
    out = tmp_path / "square.parquet"
    result = run_sweep("square", SETTINGS, POINTS, sweep_points.square, out, "dask", workers=2)
    assert (result.executor, result.workers, result.done) == ("dask", 2, 8)
    assert _rows(out) == reference


def _wait_for(path: Path, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not (path.exists() and path.stat().st_size > 0):
        if time.monotonic() > end:
            raise TimeoutError(f"{path} did not appear within {timeout} s")
        time.sleep(0.1)


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGTERM)  # its own session: it and its worker process
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=15)


def test_a_separate_scheduler_and_worker_give_the_same_rows(reference, tmp_path):
    file = tmp_path / "scheduler.json"
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    )
    logs = open(tmp_path / "cluster.log", "w")
    common = dict(stdout=logs, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    started = []
    try:
        started.append(subprocess.Popen(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", file, "--idle-timeout", "120s"], **common,
        ))  # fmt: skip
        _wait_for(file)
        started.append(subprocess.Popen(
            [DASK, "worker", "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
             "--death-timeout", "60", "--scheduler-file", file], **common,
        ))  # fmt: skip
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        out = tmp_path / "square.parquet"
        result = run_sweep(
            "square", SETTINGS, POINTS, sweep_points.square, out, "dask", scheduler=address
        )
        assert (result.executor, result.workers, result.done) == ("dask", 1, 8)
        assert _rows(out) == reference
    finally:
        for process in reversed(started):
            _stop(process)
        logs.close()


def test_run_points_yields_each_missing_point_once_with_its_result_or_error():
    points = [{"x": x} for x in (-1.0, 0.5, 1.0, 2.0, 3.0)]
    got = list(executors.run_points(sweep_points.mixed, {}, points, workers=2, done={3}))
    assert sorted(i for i, _, _ in got) == [0, 1, 2, 4]
    outcomes = {i: outcome for i, outcome, _ in got}
    assert outcomes[0] == "ValueError: negative x -1.0"
    assert outcomes[1] == {"value": 0.5, "status": "fell", "error": "fell at step 2"}
    assert outcomes[2] == {"value": 1.0, "status": "ok", "error": ""}
    assert outcomes[4] == {"value": float("inf"), "status": "diverged", "error": ""}
    assert all(wall >= 0 for _, _, wall in got)
    assert list(executors.run_points(sweep_points.mixed, {}, points, done=range(5))) == []


@pytest.mark.parametrize(
    "x, error",
    [
        (0.0, "TypeError: a point function must return a dict, got list"),
        (1.0, "TypeError: result field 'v' is a dict;"),
        (2.0, "ValueError: a point's status must be ok, fell or diverged, got 'weird'"),
        (3.0, "ValueError: result field 'x' clashes with a column of the sweep"),
        (4.0, "TypeError: a point's error field must be text"),
    ],
)
def test_results_that_are_not_rows_are_errors_of_their_point(x, error):
    result, text, wall = executors.call_point(sweep_points.bad, {}, {"x": x})
    assert result is None and text.startswith(error) and wall >= 0


def test_numpy_results_are_made_plain():
    result, text, _ = executors.call_point(sweep_points.bad, {}, {"x": 5.0})
    assert text == "" and result == {
        "v": 0.5, "n": 3, "arr": [0.0, 1.0, 2.0], "t": [1, 2.5], "status": "ok", "error": ""
    }  # fmt: skip
    assert type(result["v"]) is float and type(result["n"]) is int


def test_failing_and_falling_points_are_recorded_and_the_sweep_finishes(tmp_path):
    out = tmp_path / "mixed.parquet"
    points = grid_points({"x": [-2.0, -1.0, 0.5, 1.0, 2.0, 3.0]})
    seen = []
    result = run_sweep(
        "mixed", {}, points, sweep_points.mixed, out, workers=2, progress=lambda *a: seen.append(a)
    )
    assert result.to_json()["statuses"] == {"ok": 2, "fell": 1, "diverged": 1, "error": 2}
    assert (result.done, result.failed, result.skipped) == (6, 2, 0)
    rows = read_sweep(out)[1].to_pylist()
    assert [r["status"] for r in rows] == ["error", "error", "fell", "ok", "ok", "diverged"]
    assert rows[0]["error"] == "ValueError: negative x -2.0" and rows[0]["value"] is None
    assert rows[2]["error"] == "fell at step 2" and rows[3]["error"] == ""
    assert rows[5]["value"] == float("inf")
    assert seen[0] == (0, 0, 6, 0.0) and seen[-1][:3] == (6, 2, 6) and len(seen) == 7
    assert [s[0] for s in seen] == list(range(7)) and all(s[3] >= 0 for s in seen)


def test_a_point_that_kills_its_worker_is_an_error_and_the_others_run(tmp_path):
    out = tmp_path / "crash.parquet"
    points = grid_points({"x": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]})
    result = run_sweep("crash", {}, points, sweep_points.crash, out, workers=2)
    rows = read_sweep(out)[1].to_pylist()
    assert [r["status"] for r in rows] == ["ok", "ok", "error", "ok", "ok", "ok"]
    assert rows[2]["error"].startswith("WorkerDied:") and result.failed == 1
    assert [r["value"] for r in rows] == [0.0, 1.0, None, 3.0, 4.0, 5.0]


def test_an_interrupt_stops_the_workers_keeps_the_rows_and_the_run_resumes(tmp_path):
    out = tmp_path / "slow.parquet"
    points = grid_points({"x": [float(i) for i in range(12)]})

    def interrupt(done, failed, total, rate):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep("slow", {}, points, sweep_points.slow, out, workers=2, progress=interrupt)
    assert multiprocessing.active_children() == []  # the pool's processes are gone
    assert read_sweep(out)[1].column("point").to_pylist() == [0, 1, 2]
    assert journal_path(out).exists()
    result = run_sweep("slow", {}, points, sweep_points.slow, out, workers=2)
    assert (result.skipped, result.done) == (3, 12) and not journal_path(out).exists()
    assert read_sweep(out)[1].column("value").to_pylist() == [float(i) ** 2 for i in range(12)]


def test_a_finished_sweep_run_again_computes_nothing(tmp_path):
    out = tmp_path / "square.parquet"
    run_sweep("square", SETTINGS, POINTS[:2], sweep_points.square, out, workers=1)
    before = out.read_bytes()
    again = run_sweep("square", SETTINGS, POINTS[:2], sweep_points.square, out, workers=1)
    assert (again.skipped, again.done, again.workers) == (2, 2, 1)
    assert out.read_bytes() == before


def test_other_points_under_the_same_settings_are_another_sweep(tmp_path):
    out = tmp_path / "square.parquet"
    run_sweep("square", SETTINGS, POINTS[:2], sweep_points.square, out, workers=1)
    with pytest.raises(InputError, match="points"):
        run_sweep("square", SETTINGS, POINTS[:3], sweep_points.square, out, workers=1)
    with pytest.raises(InputError, match="kind"):
        run_sweep("cube", SETTINGS, POINTS[:2], sweep_points.square, out, workers=1)


def _ghost():
    """A function whose module exists in this process only (workers cannot import it)."""
    module = types.ModuleType("ghost_points")
    exec("def f(settings, point):\n    return {}\n", module.__dict__)
    sys.modules["ghost_points"] = module
    return module.f


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(executor="spark"), "executor must be one of local, dask"),
        (dict(executor="local", scheduler="tcp://127.0.0.1:8786"), "needs executor 'dask'"),
        (dict(executor="dask", scheduler="127.0.0.1"), "tcp://HOST:PORT"),
        (dict(executor="dask", scheduler="tcp://h:1", workers=2), "not to a cluster joined"),
        (dict(workers=0), "workers must be a positive integer"),
        (dict(points=[]), "at least one point"),
        (dict(points=[{"x": 1.0}, {"y": 1.0}]), "point 1"),
        (dict(points=[{"status": 1.0}]), "'status'"),
        (dict(points=[{"x": float("nan")}]), "finite"),
        (dict(settings={"points": 3}), "'points'"),
        (dict(settings={"f": object()}), "JSON"),
        (dict(fn=lambda settings, point: {}), "cannot be sent to workers"),
        (dict(fn=_ghost()), "cannot be loaded in a worker: ModuleNotFoundError"),
    ],
)
def test_bad_requests_are_refused_in_one_line(tmp_path, kwargs, match):
    args = dict(kind="k", settings={}, points=[{"x": 1.0}], fn=sweep_points.square)
    args.update(out=tmp_path / "s.parquet", workers=1)
    args.update(kwargs)
    if "scheduler" in kwargs and "workers" not in kwargs:
        args["workers"] = None
    with pytest.raises(InputError, match=match) as info:
        run_sweep(**args)
    assert "\n" not in str(info.value)
    assert list(tmp_path.iterdir()) == []  # nothing left behind


def test_an_unreachable_scheduler_is_refused_in_one_line(tmp_path, monkeypatch):
    monkeypatch.setattr(dask_cluster, "CONNECT_TIMEOUT_S", 1)
    with pytest.raises(InputError, match="cannot reach the dask scheduler at tcp://127.0.0.1:1"):
        run_sweep("k", {}, [{"x": 1.0}], sweep_points.slow, tmp_path / "s.parquet", "dask",
                  scheduler="tcp://127.0.0.1:1")  # fmt: skip
    assert list(tmp_path.iterdir()) == []


def test_a_bad_output_is_refused_before_any_work(tmp_path):
    (tmp_path / "mine.txt").write_text("keep me")
    for out in (tmp_path / "missing" / "s.parquet", tmp_path / "mine.txt", tmp_path):
        with pytest.raises(OutputPathError):
            run_sweep("k", {}, [{"x": 1.0}], sweep_points.slow, out, workers=1)
    assert (tmp_path / "mine.txt").read_text() == "keep me"
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]
