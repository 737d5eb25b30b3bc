"""A hanging compiler: after the timeout its whole process group is gone, children too."""

import os
import stat
import time
from pathlib import Path

import pytest

import generated
from generated import _build

GEN = Path(generated.__file__).resolve().parent


def _gone(pid: int) -> bool:
    """Whether ``pid`` no longer runs (a zombie awaiting its reaper counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")


@pytest.fixture
def hanging_cc(tmp_path, monkeypatch):
    """``$CC``: answers ``--version``, otherwise starts a sleeping child and waits on it."""
    pidfile = tmp_path / "child.pid"
    cc = tmp_path / "cc"
    cc.write_text(
        "#!/bin/sh\n"
        'if [ "$1" = "--version" ]; then echo hanging-cc 1.0; exit 0; fi\n'
        f"sleep 300 &\necho $! > {pidfile}\nwait\n"
    )
    cc.chmod(cc.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(_build, "COMPILE_TIMEOUT_S", 1.0)
    return pidfile


def test_a_hanging_compiler_and_its_child_are_killed_at_the_timeout(hanging_cc):
    start = time.monotonic()
    with pytest.raises(_build.BuildError, match="timed out after 1.0 s"):
        _build.ensure_library("pendulum", GEN / "pendulum.c")
    assert time.monotonic() - start < 30
    child = int(hanging_cc.read_text())
    deadline = time.monotonic() + 5
    while not _gone(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _gone(child), f"the compiler's child {child} outlived the timeout"
    cache = Path(os.environ["ILC_CACHE_DIR"])
    assert not [p for p in cache.rglob("*") if p.name.endswith(".so.tmp")]  # no partial build
