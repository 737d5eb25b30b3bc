"""``ilc sweep`` and ``ilc plot-sweep`` on hostile flags and files: one line naming the flag,
the right exit status, nothing computed or allocated first, nothing of the user's replaced."""

from __future__ import annotations

import os
import time
import tracemalloc

import pytest

from ilc.cli.main import main
from ilc.sweep import SweepStore, read_sweep
from ilc.sweep import run as run_module
from ilc.sweep.store import journal_path

GAINS = ["sweep", "gains", "--plant", "pendulum", "--samples", "5", "--max-power", "5"]


def one_line(capsys, argv, status):
    """Run ``ilc argv``: the exit status is ``status`` and stderr one line (besides the
    progress bar's), no traceback; returns that line."""
    try:
        got = main(argv)
    except SystemExit as exc:
        got = exc.code
    err = capsys.readouterr().err
    assert got == status, err
    lines = [line for line in err.strip().splitlines() if not line.startswith("[sweep ")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--vary", "m=4:6", "--grid", "1000000000000"], ["--grid 1000000000000", "points"]),
        (
            ["--vary", "m=4:6", "--vary", "a=0.4:0.6", "--grid", "1001"],
            ["--grid 1001 over 2 varied parameters make 1002001 points"],
        ),
        (
            ["--vary", "m=4:6", "--points", "1000000", "--terrain-roughness", "0:0.01:1000"],
            ["--terrain-roughness", "1000000000 points"],
        ),
        (["--vary", "m=4:6", "--points", "2000000"], ["--points 2000000"]),
    ],
)
def test_huge_sweeps_are_refused_at_once_without_allocating(capsys, tmp_path, extra, words):
    out = tmp_path / "s.parquet"
    argv = ["sweep", "uncertainty", *extra, "--steps", "0", "--out", str(out)]
    main(["sweep", "uncertainty", "--vary", "nonsense=1:2", "--grid", "2", "--out", str(out)])
    capsys.readouterr()  # the imports warmed up: what follows is the check alone
    tracemalloc.start()
    start = time.monotonic()
    try:
        err = one_line(capsys, argv, 2)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert time.monotonic() - start < 1.0 and peak < 20 * 1024**2
    assert all(w in err for w in words), err
    assert not out.exists() and not journal_path(out).exists()


def test_a_sweep_over_the_memory_budget_names_max_memory(capsys, tmp_path):
    out = tmp_path / "s.parquet"
    argv = [*GAINS, "--kp", "0:1:1000", "--kd", "0:1:1000", "--max-memory", "1G"]
    err = one_line(capsys, [*argv, "--workers", "1", "--out", str(out)], 2)
    assert "1000000 points" in err and "--max-memory" in err and not out.exists()


def test_workers_are_checked_against_the_cores_and_the_memory(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    out = tmp_path / "s.parquet"
    argv = [*GAINS, "--kp", "1", "--kd", "1", "--out", str(out)]
    err = one_line(capsys, [*argv, "--workers", "9"], 2)
    assert "--workers 9" in err and "at most 8" in err
    err = one_line(capsys, [*argv, "--workers", "8", "--max-memory", "1G"], 2)
    assert "--workers 8" in err and "--max-memory" in err
    assert not out.exists()


def test_walk_gains_without_a_gait_at_the_parameters_is_one_line(capsys, tmp_path):
    out = tmp_path / "s.parquet"
    argv = ["sweep", "walk-gains", "--kp-scale", "1", "--kd-scale", "1", "--steps", "2"]
    err = one_line(capsys, [*argv, "--param", "g=1", "--out", str(out)], 1)
    assert "--param g=1" in err and "no gait" in err
    err = one_line(capsys, [*argv, "--param", "m=1e-300", "--out", str(out)], 2)
    assert "--param m=1e-300" in err and "not finite" in err
    assert not out.exists()


def test_an_interrupt_with_a_scheduler_exits_130_and_keeps_the_journal(
    capsys, tmp_path, monkeypatch
):
    def interrupted(*args, **kwargs):
        yield 0, {"spectral_radius": 0.5, "status": "ok", "error": ""}, 0.1
        raise KeyboardInterrupt

    from ilc.sweep import dask_cluster

    monkeypatch.setattr(run_module, "run_points", interrupted)
    monkeypatch.setattr(dask_cluster, "probe", lambda *args: None)
    out = tmp_path / "s.parquet"
    argv = [*GAINS, "--kp", "1,2", "--kd", "1", "--executor", "dask"]
    err = one_line(capsys, [*argv, "--scheduler", "tcp://127.0.0.1:8786", "--out", str(out)], 130)
    assert "interrupted" in err and "resume" in err
    assert journal_path(out).exists() and read_sweep(out)[1].num_rows == 1


def _sweep_file(path, points):
    """A gains sweep file of the given (kp, kd) points, written without computing."""
    settings = {"kind": "gains", "points": len(points)}
    store = SweepStore.open(path, settings)
    for i, (kp, kd) in enumerate(points):
        row = {"point": i, "kp": kp, "kd": kd, "spectral_radius": 0.5 + kp, "label": f"p{i}"}
        store.add({**row, "status": "ok", "error": "", "wall_time_s": 0.1})
    store.close(complete=True)
    return path


@pytest.mark.parametrize("points", [[(1.0, 1.0)], [(1.0, 1.0), (1.0, 2.0)]])
def test_plot_sweep_draws_a_one_point_or_one_column_sweep(capsys, tmp_path, points):
    source = _sweep_file(tmp_path / "s.parquet", points)
    png = tmp_path / "one.png"
    assert main(["plot-sweep", str(source), "--out", str(png)]) == 0
    assert png.stat().st_size > 1000 and capsys.readouterr().out.strip() == f"wrote {png}"


def test_plot_sweep_draws_a_sweep_without_coordinates(capsys, tmp_path):
    # An uncertainty study of the nominal robot alone: one point, its roughness only.
    source = tmp_path / "u.parquet"
    store = SweepStore.open(source, {"kind": "uncertainty", "points": 1})
    row = {"point": 0, "roughness": 0.0, "gait_exists": True, "gait_spectral_radius": 0.58}
    store.add({**row, "status": "ok", "error": "", "wall_time_s": 0.1})
    store.close(complete=True)
    assert main(["plot-sweep", str(source), "--out", str(tmp_path / "u.png")]) == 0
    assert (tmp_path / "u.png").exists()


@pytest.mark.parametrize("name", ["x.xyz", "ref.parquet", "notes.tex"])
def test_plot_sweep_refuses_an_extension_it_cannot_write_before_drawing(capsys, tmp_path, name):
    source = _sweep_file(tmp_path / "s.parquet", [(1.0, 1.0), (2.0, 1.0)])
    target = tmp_path / name
    if name == "notes.tex":
        target.write_text("my thesis\n")
    err = one_line(capsys, ["plot-sweep", str(source), "--out", str(target)], 2)
    assert "--out" in err and name.rsplit(".", 1)[1] in err and ".png" in err
    assert (not target.exists()) or target.read_text() == "my thesis\n"


def test_plot_sweep_refuses_a_column_of_text_naming_it(capsys, tmp_path):
    source = _sweep_file(tmp_path / "s.parquet", [(1.0, 1.0), (2.0, 1.0)])
    png = tmp_path / "z.png"
    for column in ("status", "label"):
        err = one_line(capsys, ["plot-sweep", str(source), "--out", str(png), "--z", column], 2)
        assert repr(column) in err and "not numbers" in err
    err = one_line(capsys, ["plot-sweep", str(source), "--out", str(png), "--x", "label"], 2)
    assert "'label'" in err
    assert not png.exists()


def test_plot_sweep_never_overwrites_its_input(capsys, tmp_path, monkeypatch):
    source = _sweep_file(tmp_path / "results.png", [(1.0, 1.0), (2.0, 1.0)])  # odd, but a sweep
    before = source.read_bytes()
    monkeypatch.chdir(tmp_path)
    for out in (str(source), "results.png", "./results.png"):
        err = one_line(capsys, ["plot-sweep", str(source), "--out", out], 2)
        assert "results file itself" in err
    os.symlink(source, tmp_path / "link.png")
    one_line(capsys, ["plot-sweep", "results.png", "--out", "link.png"], 2)
    assert source.read_bytes() == before


def test_plot_sweep_prints_the_file_it_wrote(capsys, tmp_path, monkeypatch):
    source = _sweep_file(tmp_path / "s.parquet", [(1.0, 1.0), (2.0, 1.0)])
    monkeypatch.chdir(tmp_path)
    err = one_line(capsys, ["plot-sweep", str(source), "--out", "race/"], 2)
    assert "names a folder" in err and not (tmp_path / "race.png").exists()
    (tmp_path / "figs").mkdir()
    one_line(capsys, ["plot-sweep", str(source), "--out", "figs"], 2)
    assert main(["plot-sweep", str(source), "--out", "race"]) == 0
    printed = capsys.readouterr().out.strip().removeprefix("wrote ")
    assert printed == "race.png" and (tmp_path / printed).is_file()
    assert not (tmp_path / "race").exists()
