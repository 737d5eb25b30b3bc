"""docs/conventions.md's promises name tests that exist: a renamed or deleted test fails here."""

import re

from conftest import ROOT

TEXT = (ROOT / "docs" / "conventions.md").read_text()
# `tests/x.py`, `tests/x.py::name` and `::name` (the file of the reference before it).
REFERENCE = re.compile(r"`(tests/[\w/]+\.py)?(?:::([\w*\[\]-]+))?`")


def _references():
    found, current = [], None
    for match in REFERENCE.finditer(TEXT):
        path, name = match.groups()
        if path is None and name is None:
            continue
        current = path or current
        found.append((current, name))
    return found


def test_the_promises_name_tests():
    refs = _references()
    assert len(refs) >= 30  # the promises section is there
    for path, name in refs:
        assert path is not None, f"::{name} without a file before it"
        source = ROOT / path
        assert source.is_file(), path
        if name:
            stem = name.split("[")[0].rstrip("*")
            assert re.search(rf"def {re.escape(stem)}", source.read_text()), f"{path}::{name}"
