"""Result records: the status is derived, a check is computed, ``ok`` means "no failed check"."""

import ast
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from ilc.experiments.records import STATUSES, Record, derive_status, record, status_of
from ilc.report.report import failed_checks, headline

EXPERIMENT_FILES = sorted((ROOT / "ilc" / "experiments").glob("chapter*/*.py"))


@pytest.mark.parametrize(
    "thesis, ours, tol, status",
    [
        (None, 0.5, None, "observed"),
        (None, "fell at step 696", None, "observed"),
        (None, True, None, "observed"),
        (0.75, 0.75, 1e-12, "match"),
        (0.9754, 0.975411, 5e-5, "match"),
        (0.9754, 0.975511, 5e-5, "differs"),
        (10, 10, None, "match"),
        (200, 265, None, "differs"),  # no tolerance stated: must be equal
        (0.9951, 0.98701, None, "differs"),
        (0.75, 0.772326, 2e-3, "differs"),
        (1.0, float("nan"), 1.0, "differs"),
        (1.2015e-15, 2.7097e-15, 1e-12, "match"),
        ([1.0, 2.0], [1.0, 2.0 + 1e-13], 1e-12, "match"),
        ([1.0, 2.0], [1.0, 2.1], 1e-12, "differs"),
        ([1.0, 2.0], [1.0, 2.0, 3.0], 1.0, "differs"),  # lengths differ
        ([1.0, 2.0], 1.0, 1.0, "differs"),
        ("fell at step 696", "fell at step 696", None, "match"),
        ("fell at step 696", "fell at step 275", None, "differs"),
        ("fell at step 696", "fell at step 690", 10, "match"),
        ("fell at step 696", "walked 696 steps", 10, "differs"),  # same number, other words
        ("fell at step 696", "walked", None, "differs"),
        (696, "fell at step 696", None, "match"),
        (696, "fell at step 275", None, "differs"),
        ("walked", "Walked ", None, "match"),
        ("walked", "fell", None, "differs"),
        (True, True, None, "match"),
        (True, False, None, "differs"),
        (np.float64(0.5), np.float64(0.5), None, "match"),
        (0.5, np.array([0.5]), None, "match"),
        ([0.5, 1.0], np.array([0.5, 1.0]), 0.0, "match"),
    ],
)
def test_status_is_derived_from_the_thesis_value_ours_and_the_tolerance(thesis, ours, tol, status):
    assert derive_status(thesis, ours, tol) == status
    assert record("q", "1.1", thesis, ours, tol).status == status


@pytest.mark.parametrize("check", [None, True, False, np.bool_(True), np.bool_(False)])
def test_ok_means_no_failed_check(check):
    what = "" if check is None else "x < 1"
    r = record("q", "1.1", 0.9951, 0.98701, check=check, what=what, note="its own reference")
    assert r.status == "differs"  # a differing number is not a failure ...
    assert r.ok is (check is None or bool(check))  # ... only a failed check is
    expected = None if check is None else {"passed": bool(check), "what": what}
    assert r.to_json()["check"] == expected
    assert isinstance(r.ok, bool) and (r.check is None or type(r.check.passed) is bool)
    assert set(r.to_json()) == {
        "quantity",
        "section",
        "thesis",
        "reproduced",
        "tolerance",
        "status",
        "check",
        "ok",
        "note",
    }
    json.dumps(r.to_json())  # plain JSON


def test_a_check_must_say_what_it_checked():
    with pytest.raises(ValueError, match="what"):
        record("q", "1.1", None, 1.0, check=True)
    with pytest.raises(ValueError, match="without a check"):
        record("q", "1.1", None, 1.0, what="x < 1")
    with pytest.raises(ValueError, match="tolerance"):
        record("q", "1.1", 1.0, 1.0, -1e-3)
    with pytest.raises(ValueError, match="tolerance"):
        record("q", "1.1", 1.0, 1.0, math.inf)
    with pytest.raises(TypeError):  # check, what and note are keyword-only: no positional ok
        record("q", "1.1", 1.0, 1.0, None, True, "note")


def test_status_of_derives_it_for_a_record_without_one():
    old = {"quantity": "q", "thesis": 200, "reproduced": 265, "tolerance": None, "ok": True}
    assert status_of(Record.from_json(old)) == "differs"
    assert status_of(Record.from_json({**old, "thesis": None})) == "observed"
    assert status_of(record("q", "1.1", 1.0, 1.0)) == "match"


def _records():
    return [
        record("a", "1", 0.75, 0.75, 1e-12, check=True, what="|x - 0.75| < 1e-12"),
        record("b", "1", 0.975, 0.975, 1e-3),
        record("c", "1", 200, 265, check=True, what="earlier", note="its reference"),
        record("d", "1", None, 1e-14, check=True, what="residual < 1e-10", note="a claim"),
        record("e", "1", None, "fell at step 14", check=True, what="it falls", note="a claim"),
        record("f", "1", None, 3.0, note="shown only"),
    ]


def test_the_headline_counts_the_records():
    recs = _records()
    assert headline(recs) == (
        "2 of 3 thesis numbers match; 1 differs (explained); 3 further results observed; "
        "all 4 checks pass"
    )
    recs += [
        record("g", "1", 1.0, 2.0),  # differs, no note
        record("h", "1", None, 2.0, check=False, what="x < 1", note="a claim"),
    ]
    line = headline(recs)
    assert line == (
        "2 of 4 thesis numbers match; 2 differ (1 without an explanation); 4 further results "
        "observed; 4 of 5 checks pass (1 failed)"
    )
    assert [r.quantity for r in failed_checks(recs)] == ["h"]
    assert headline([record("f", "1", None, 3.0, note="x")]).endswith("nothing checked")


def _record_calls(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "record":
            yield node


@pytest.mark.parametrize("path", EXPERIMENT_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_no_experiment_writes_a_literal_pass(path):
    for call in _record_calls(path):
        where = f"{path.name}:{call.lineno}"
        assert len(call.args) <= 5, f"{where}: check/what/note are keyword arguments"
        kw = {k.arg: k.value for k in call.keywords}
        if "check" in kw:
            assert not isinstance(kw["check"], ast.Constant), f"{where}: a literal check"
            assert "what" in kw, f"{where}: a check without `what`"


def test_every_experiment_record_call_carries_a_check():
    calls = [c for p in EXPERIMENT_FILES for c in _record_calls(p)]
    assert len(calls) >= 40
    missing = [c.lineno for c in calls if "check" not in {k.arg for k in c.keywords}]
    assert not missing, missing


def test_statuses():
    assert STATUSES == ("match", "differs", "observed")
