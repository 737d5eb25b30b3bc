"""Damaged journals and sweep files: refused at the resume's start, in one line naming the
file, the line or row and what to do; the journal left as it was, its rows not lost."""

from __future__ import annotations

import json
import os

import pytest
import sweep_points

from ilc.errors import InputError
from ilc.sweep import SweepStore, grid_points, read_sweep, run_sweep
from ilc.sweep import run as run_module
from ilc.sweep.run import sweep_settings
from ilc.sweep.store import journal_path

POINTS = grid_points({"x": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]})


def _killed_sweep(tmp_path, done=3):
    """A sweep of ``POINTS`` killed after ``done`` points, before its file's first rewrite:
    only its journal is left (written as :func:`run_sweep` writes it, without workers)."""
    out = tmp_path / "s.parquet"
    store = SweepStore.open(out, sweep_settings("sq", {}, POINTS))
    for i in range(done):
        x = POINTS[i]["x"]
        store.add({"point": i, "x": x, "value": x * x, "y": 0.0, "status": "ok", "error": "",
                   "wall_time_s": 0.1})  # fmt: skip
    os.close(store._fd)  # killed: no close()
    return out


def _no_work(*args, **kwargs):
    raise AssertionError("the sweep ran points although its journal is damaged")


BAD_LINES = {
    "no status": {"point": 4, "x": 4.0, "value": 16.0, "error": "", "wall_time_s": 0.1},
    "huge point": '{"point": 1e400, "x": 4.0, "status": "ok", "error": ""}',
    "unknown status": {"point": 4, "x": 4.0, "status": "great", "error": ""},
    "point past the end": {"point": 99999, "x": 4.0, "status": "ok", "error": ""},
    "negative point": {"point": -5, "x": 4.0, "status": "ok", "error": ""},
    "not JSON": "this is not json",
    "not an object": "[1, 2, 3]",
    "point twice": {"point": 0, "x": 0.0, "status": "ok", "error": "", "wall_time_s": 0.1},
}
WORDS = {
    "no status": "status missing",
    "huge point": "'point' must be an integer",
    "unknown status": 'status "great"',
    "point past the end": "point 99999 is outside the sweep's points (0 to 5)",
    "negative point": "point -5 is outside",
    "not JSON": "not JSON",
    "not an object": "a row is a JSON object",
    "point twice": "point 0 appears twice",
}


@pytest.mark.parametrize("case", sorted(BAD_LINES))
def test_a_damaged_journal_line_is_refused_before_any_work(tmp_path, monkeypatch, case):
    out = _killed_sweep(tmp_path)
    journal = journal_path(out)
    bad = BAD_LINES[case]
    line = bad if isinstance(bad, str) else json.dumps(bad)
    good_after = json.dumps(
        {
            "point": 5,
            "x": 5.0,
            "value": 25.0,
            "y": 0.0,
            "status": "ok",
            "error": "",
            "wall_time_s": 0.1,
        }
    )
    with open(journal, "a") as fh:
        fh.write(line + "\n" + good_after + "\n")
    before = journal.read_bytes()
    monkeypatch.setattr(run_module, "run_points", _no_work)
    with pytest.raises(InputError) as info:
        run_sweep("sq", {}, POINTS, sweep_points.slow, out, workers=1)
    message = str(info.value)
    assert "\n" not in message and str(journal) in message and "line 5" in message
    assert WORDS[case] in message and "delete that line" in message
    assert journal.read_bytes() == before and not out.exists()  # nothing rewritten
    monkeypatch.undo()
    # The rows before the damage are intact: remove the bad line and the sweep resumes.
    lines = before.decode().splitlines(keepends=True)
    journal.write_text("".join(lines[:4] + lines[5:]))
    result = run_sweep("sq", {}, POINTS, sweep_points.slow, out, workers=1)
    assert (result.skipped, result.done, result.points) == (4, 6, 6)
    values = read_sweep(out)[1].column("value").to_pylist()
    assert values == [x * x for x in range(6)]


def test_a_journal_point_out_of_range_never_counts(tmp_path):
    # The audit's "601 of 600 points": a row beyond the sweep is refused, not counted.
    out = _killed_sweep(tmp_path, done=6 - 1)
    with open(journal_path(out), "a") as fh:
        fh.write(json.dumps({"point": 6, "x": 6.0, "status": "ok", "error": ""}) + "\n")
    with pytest.raises(InputError, match="point 6 is outside the sweep's points"):
        run_sweep("sq", {}, POINTS, sweep_points.slow, out, workers=1)


def _finished_file(tmp_path):
    out = tmp_path / "s.parquet"
    run_sweep("sq", {}, POINTS[:2], sweep_points.slow, out, workers=1)
    return out


def test_a_truncated_sweep_file_is_refused_and_left_alone(tmp_path):
    out = _finished_file(tmp_path)
    data = out.read_bytes()
    out.write_bytes(data[: len(data) // 2])
    before = out.read_bytes()
    with pytest.raises(InputError) as info:
        run_sweep("sq", {}, POINTS[:2], sweep_points.slow, out, workers=1)
    message = str(info.value)
    assert "\n" not in message and str(out) in message and "move it" in message
    assert out.read_bytes() == before and not journal_path(out).exists()


def test_a_sweep_file_row_out_of_range_is_refused_naming_the_row(tmp_path):
    import pyarrow.parquet as pq

    out = _finished_file(tmp_path)
    table = pq.read_table(out)
    points = table.column("point").to_pylist()
    column = table.schema.get_field_index("point")
    import pyarrow as pa

    edited = table.set_column(column, "point", pa.array([points[0], 7], pa.int64()))
    pq.write_table(edited, out)  # keeps the ilc_sweep metadata
    with pytest.raises(InputError) as info:
        run_sweep("sq", {}, POINTS[:2], sweep_points.slow, out, workers=1)
    message = str(info.value)
    assert f"sweep file {out} is damaged at row 2" in message and "point 7 is outside" in message
    assert "\n" not in message


def test_a_row_at_other_coordinates_than_its_point_is_refused(tmp_path):
    out = _killed_sweep(tmp_path)
    journal = journal_path(out)
    text = journal.read_text().replace('"x":1.0', '"x":1.5')
    journal.write_text(text)
    with pytest.raises(InputError) as info:
        run_sweep("sq", {}, POINTS, sweep_points.slow, out, workers=1)
    message = str(info.value)
    assert "the row of point 1 has x = 1.5, the sweep's point 1 has 1.0" in message
    assert journal.read_text() == text and not out.exists()
    assert "\n" not in message
