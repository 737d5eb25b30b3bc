"""The sweep file and its journal: settings, refusals, torn lines, order and column types."""

from __future__ import annotations

import json
import math
import os

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from ilc.errors import InputError, OutputPathError
from ilc.sweep import SweepStore, read_sweep
from ilc.sweep.store import META_KEY, journal_path

SETTINGS = {"kind": "gains", "plant": "pendulum", "grid": {"kp": [0.1, 0.2]}, "steps": 10}


def _row(i, **fields):
    base = {"point": i, "x": float(i), "value": i * 0.5}
    base.update(fields)
    return {**base, "status": base.pop("status", "ok"), "error": "", "wall_time_s": 0.01}


def _write(path, rows, complete=True, settings=SETTINGS):
    store = SweepStore.open(path, settings)
    for row in rows:
        store.add(row)
    store.close(complete=complete)


def test_settings_go_into_the_parquet_metadata_and_rows_come_out_sorted(tmp_path):
    out = tmp_path / "s.parquet"
    _write(out, [_row(i) for i in (3, 0, 2, 1)])
    meta = json.loads(pq.read_schema(out).metadata[META_KEY])
    assert meta["settings"] == SETTINGS and meta["complete"] is True
    settings, table = read_sweep(out)
    assert settings == SETTINGS
    assert table.column("point").to_pylist() == [0, 1, 2, 3]
    assert table.column_names == ["point", "x", "value", "status", "error", "wall_time_s"]
    assert not journal_path(out).exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.parquet"]


def test_a_file_of_other_settings_is_refused_naming_the_difference(tmp_path):
    out = tmp_path / "s.parquet"
    _write(out, [_row(0)])
    before = out.read_bytes()
    other = {**SETTINGS, "grid": {"kp": [0.1, 0.3]}}
    with pytest.raises(InputError) as info:
        SweepStore.open(out, other)
    message = str(info.value)
    assert "\n" not in message and "grid.kp" in message and "[0.1, 0.2]" in message
    with pytest.raises(InputError, match="seed: missing in the file"):
        SweepStore.open(out, {**SETTINGS, "seed": 1})
    assert out.read_bytes() == before and not journal_path(out).exists()


def test_a_journal_of_other_settings_is_refused(tmp_path):
    out = tmp_path / "s.parquet"
    _write(out, [_row(0)], complete=False)
    out.unlink()  # only the journal is left, as after a kill before the first rewrite
    with pytest.raises(InputError, match="steps: 10 in the file, 11 now"):
        SweepStore.open(out, {**SETTINGS, "steps": 11})


def test_existing_files_that_are_not_sweeps_are_refused_and_left_alone(tmp_path):
    text = tmp_path / "notes.parquet"
    text.write_text("my notes\n")
    plain = tmp_path / "plain.parquet"
    pq.write_table(pa.table({"a": [1, 2]}), plain)
    for path in (text, plain):
        before = path.read_bytes()
        with pytest.raises(OutputPathError, match="is not a sweep file"):
            SweepStore.open(path, SETTINGS)
        with pytest.raises(InputError, match="is not a sweep file"):
            read_sweep(path)
        assert path.read_bytes() == before and not journal_path(path).exists()
    foreign = tmp_path / "j.parquet"
    journal_path(foreign).write_text("something else\n")
    with pytest.raises(OutputPathError, match="is not a sweep journal"):
        SweepStore.open(foreign, SETTINGS)
    assert journal_path(foreign).read_text() == "something else\n"


def test_missing_folders_and_folders_are_refused_up_front(tmp_path):
    for bad in (tmp_path / "nowhere" / "s.parquet", tmp_path, f"{tmp_path}/new/", ""):
        with pytest.raises(OutputPathError):
            SweepStore.open(bad, SETTINGS)
    assert list(tmp_path.iterdir()) == []


def test_a_torn_last_journal_line_is_ignored_and_cut_off(tmp_path):
    out = tmp_path / "s.parquet"
    _write(out, [_row(0), _row(1)], complete=False)
    out.unlink()
    with open(journal_path(out), "ab") as fh:
        fh.write(b'{"point": 2, "x": 2.0, "val')  # a kill in the middle of a write
    store = SweepStore.open(out, SETTINGS)
    assert store.done == {0, 1}
    store.add(_row(2))
    lines = journal_path(out).read_text().splitlines()
    assert [json.loads(line).get("point") for line in lines[1:]] == [0, 1, 2]
    store.close(complete=True)
    assert read_sweep(out)[1].to_pylist() == [_row(0), _row(1), _row(2)]


def test_a_corrupt_journal_line_before_the_last_is_refused(tmp_path):
    out = tmp_path / "s.parquet"
    _write(out, [_row(0)], complete=False)
    with open(journal_path(out), "ab") as fh:
        fh.write(b"garbage\n" + json.dumps(_row(1)).encode() + b"\n")
    with pytest.raises(InputError, match="corrupt at line 3"):
        SweepStore.open(out, SETTINGS)


def test_rows_of_the_file_and_the_journal_are_both_resumed(tmp_path):
    out = tmp_path / "s.parquet"
    store = SweepStore.open(out, SETTINGS)
    store.add(_row(0))
    store.flush()  # row 0 is in the file and the journal
    store.add(_row(1))  # row 1 in the journal only
    os.close(store._fd)  # a kill: no close()
    store = SweepStore.open(out, SETTINGS)
    assert store.done == {0, 1}
    store.close(complete=True)
    store = SweepStore.open(out, SETTINGS)  # a finished sweep: from the file alone
    assert store.done == {0, 1}
    store.close(complete=True)
    assert [p.name for p in tmp_path.iterdir()] == ["s.parquet"]


def test_a_journal_in_use_is_refused(tmp_path):
    out = tmp_path / "s.parquet"
    store = SweepStore.open(out, SETTINGS)
    try:
        with pytest.raises(InputError, match="in use by another running sweep"):
            SweepStore.open(out, SETTINGS)
    finally:
        store.close(complete=False)


def test_a_point_is_added_once(tmp_path):
    store = SweepStore.open(tmp_path / "s.parquet", SETTINGS)
    store.add(_row(0))
    with pytest.raises(InputError, match="already"):
        store.add(_row(0))
    with pytest.raises(InputError, match="point"):
        store.add({"x": 1.0})
    store.close(complete=False)


def test_column_types_follow_the_values(tmp_path):
    out = tmp_path / "s.parquet"
    error = {"point": 0, "x": 0.0, "status": "error", "error": "ValueError: no", "wall_time_s": 0.0}
    rows = [
        error,
        _row(1, n=3, mixed=1, flag=True, label="a", series=[1.0, 2.0], gone=None),
        _row(2, n=4, mixed=2.5, flag=False, label="b", series=[3, 4.5], gone=None),
        _row(3, n=5, mixed=math.nan, flag=True, label="c", series=None, value=math.inf),
    ]
    _write(out, rows)
    table = read_sweep(out)[1]
    types = {field.name: field.type for field in table.schema}
    assert types == {
        "point": pa.int64(),
        "x": pa.float64(),
        "value": pa.float64(),
        "n": pa.int64(),
        "mixed": pa.float64(),
        "flag": pa.bool_(),
        "label": pa.string(),
        "series": pa.list_(pa.float64()),
        "gone": pa.string(),
        "status": pa.string(),
        "error": pa.string(),
        "wall_time_s": pa.float64(),
    }
    got = table.to_pylist()
    assert got[0]["value"] is None and got[0]["n"] is None and got[0]["error"] == "ValueError: no"
    assert got[1]["mixed"] == 1.0 and math.isnan(got[3]["mixed"]) and got[3]["value"] == math.inf
    assert got[2]["series"] == [3.0, 4.5]


VARIED = [
    {"point": 0, "x": 0.0, "status": "error", "error": "ValueError: no", "wall_time_s": 0.1},
    {"point": 1, "x": 1.0, "a": 1, "c": None, "status": "ok", "error": "", "wall_time_s": 0.1},
    {"point": 2, "x": 2.0, "b": "two", "a": 2.5, "status": "fell", "error": "", "wall_time_s": 0.1},
    {"point": 3, "x": 3.0, "mixed": 1, "status": "ok", "error": "", "wall_time_s": 0.1},
    {"point": 4, "x": 4.0, "mixed": "four", "status": "ok", "error": "", "wall_time_s": 0.1},
]


@pytest.mark.parametrize("first", [(4, 1), (2, 0, 3), (1,)])
def test_a_resumed_file_is_the_table_of_an_uninterrupted_one(tmp_path, first):
    whole = tmp_path / "whole.parquet"
    _write(whole, VARIED)
    out = tmp_path / "parts.parquet"
    store = SweepStore.open(out, SETTINGS)
    for i in first:
        store.add(VARIED[i])
    store.flush()
    os.close(store._fd)  # killed
    journal_path(out).unlink()  # resumed from the file alone
    _write(out, [row for row in VARIED if row["point"] not in first])
    expected = pq.read_table(whole)
    table = pq.read_table(out)
    assert table.schema.names == [
        "point",
        "x",
        "a",
        "b",
        "mixed",
        "c",
        "status",
        "error",
        "wall_time_s",
    ]
    assert table.equals(expected, check_metadata=True)
    assert table.column("mixed").to_pylist() == [None, None, None, "1", '"four"']  # JSON text
