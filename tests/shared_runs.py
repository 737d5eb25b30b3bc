"""Expensive runs computed once per test session and shared by every test (and xdist worker).

A quick reproduction (every experiment, about a minute) and one quick ``ilc experiment`` run
per registered section are what the report, chapter and caption tests look at. Each is
computed once, under a file lock, in a folder that all xdist workers of the session share;
a run that raised leaves no ``.done`` mark and is recomputed (and raises again) for the next
test that asks, so a failure is reported by every test that needed it.

The two kinds are independent computations of the same records (one in-process
reproduction, one CLI run per section), which is what the determinism test compares.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import pickle
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from filelock import FileLock

# Fixture names whose tests are scheduled early, so the run is ready when the rest ask.
REPRODUCTION_FIXTURE = "quick_reproduction"
CHAPTER_FIXTURE = "chapter_run"
REGENERATION_FIXTURE = "regenerated"  # tests/symbolic/test_regeneration.py


def _session_root(factory: pytest.TempPathFactory) -> Path:
    """The folder shared by the session's workers (xdist gives each a basetemp below it)."""
    root = factory.getbasetemp()
    return root.parent if os.environ.get("PYTEST_XDIST_WORKER") else root


def computed_once(
    factory: pytest.TempPathFactory, key: str, compute: Callable[[Path], None]
) -> Path:
    """``compute(folder)`` once per session for ``key``; the folder it filled.

    Parameters
    ----------
    factory : pytest.TempPathFactory
        The session's temporary path factory.
    key : str
        A file-name-safe name of the run.
    compute : callable
        Writes the run's files into the (new, empty) folder it is given.
    """
    shared = _session_root(factory) / "shared-runs"
    shared.mkdir(exist_ok=True)
    folder = shared / key
    with FileLock(str(shared / f"{key}.lock")):
        if not (folder / ".done").exists():
            if folder.exists():  # a run that raised: start again
                shutil.rmtree(folder)
            folder.mkdir()
            compute(folder)
            (folder / ".done").touch()
    return folder


@dataclass(frozen=True)
class Reproduction:
    """A quick ``reproduce.run``: the report folder, its records and its progress log."""

    out: Path
    records: list
    log: str


def reproduction(factory: pytest.TempPathFactory) -> Reproduction:
    """The session's quick reproduction of every experiment."""
    from ilc.report import reproduce

    def compute(folder: Path) -> None:
        log = io.StringIO()
        records = reproduce.run(folder / "out", quick=True, stream=log)
        (folder / "records.pickle").write_bytes(pickle.dumps(records))
        (folder / "log.txt").write_text(log.getvalue())

    folder = computed_once(factory, "quick-reproduction", compute)
    return Reproduction(
        folder / "out",
        pickle.loads((folder / "records.pickle").read_bytes()),
        (folder / "log.txt").read_text(),
    )


@dataclass(frozen=True)
class ChapterRun:
    """``ilc experiment NAME --quick --json --plot-dir FIGURES``: exit code, JSON, figures."""

    name: str
    code: int
    data: dict
    figures: Path

    def failures(self) -> list[dict]:
        """The records that are not ok."""
        return [r for r in self.data["results"] if not r["ok"]]

    def written(self, pattern: str = "*") -> list[Path]:
        """The figure files written, by glob pattern."""
        return sorted(self.figures.glob(pattern))


def chapter(factory: pytest.TempPathFactory, name: str) -> ChapterRun:
    """The session's quick command-line run of one registered experiment."""
    from ilc.cli.main import main

    def compute(folder: Path) -> None:
        (folder / "figures").mkdir()
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = main(
                ["experiment", name, "--plot-dir", str(folder / "figures"), "--quick", "--json"]
            )
        (folder / "run.json").write_text(json.dumps({"code": code, "stdout": out.getvalue()}))

    folder = computed_once(factory, f"experiment-{name}", compute)
    run = json.loads((folder / "run.json").read_text())
    return ChapterRun(name, run["code"], json.loads(run["stdout"]), folder / "figures")


def schedule_shared_runs_first(items: list[pytest.Item]) -> None:
    """Reorder ``items`` in place: reproduction users first, then the regeneration's, and
    chapter-run users from the middle.

    xdist's ``worksteal`` hands each of two workers one contiguous half of the collection, so
    the two expensive runs start at once, one per worker, instead of one waiting on the
    other's lock.
    """

    def uses(item: pytest.Item, fixture: str) -> bool:
        return fixture in getattr(item, "fixturenames", ())

    def early(item: pytest.Item) -> bool:
        return uses(item, REPRODUCTION_FIXTURE) or uses(item, REGENERATION_FIXTURE)

    first = sorted((i for i in items if early(i)), key=lambda i: not uses(i, REPRODUCTION_FIXTURE))
    middle = [i for i in items if uses(i, CHAPTER_FIXTURE) and not early(i)]
    rest = [i for i in items if not early(i) and not uses(i, CHAPTER_FIXTURE)]
    half = max(0, len(items) // 2 - len(first))
    items[:] = first + rest[:half] + middle + rest[half:]
