"""Hostile input for every subcommand: one line on stderr, exit status 2, no traceback, and
nothing written anywhere (the working folder and the home folder are snapshotted)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ilc.cli.main import main

BIG = str(10**12)

# {tmp} is the working folder; FILE is a regular file in it.
CASES = [
    # walk
    ("walk", ["--slope-deg", "-3", "--steps", "0"], "positive integer"),
    ("walk", ["--slope-deg", "-3", "--steps", "1e3"], "positive integer"),
    ("walk", ["--slope-deg", "90", "--steps", "2"], "between -45 and 45"),
    ("walk", ["--slope-deg", "nan", "--steps", "2"], "finite"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--x0", "1,2,3"], "4 entries"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--x0", "a,b,c,d"], "comma-separated"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--g", "-1"], "parameter g"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--plot-dir", ""], "non-empty path"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--plot-dir", "FILE"], "is a file"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--plot-dir", "FILE/sub"], "is a file"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--keep", "last:0"], "last:N"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--keep", "first:3"], "last:N"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--max-memory", "0"], "positive"),
    ("walk", ["--slope-deg", "-3", "--steps", "2", "--max-memory", "lots"], "size"),
    ("walk", ["--slope-deg", "-3", "--steps", BIG], "memory"),
    ("walk", ["--slope-deg", "-3", "--steps", "1000", "--max-memory", "1K"], "over the limit"),
    # fixed-point
    ("fixed-point", ["--slope-deg", "-3", "--guess", "1,2"], "4 entries"),
    ("fixed-point", ["--slope-deg", "50"], "between -45 and 45"),
    # analyse
    ("analyse", ["--plant", "rocket", "--law", "d", "--kd", "1"], "invalid choice"),
    ("analyse", ["--plant", "pendulum", "--law", "q", "--kd", "0,1"], "unknown law"),
    ("analyse", ["--plant", "pendulum", "--law", "d", "--kd", "1e200,1e200"], "not finite"),
    ("analyse", ["--plant", "pendulum", "--law", "d", "--kd", "0.5"], "2 value(s)"),
    ("analyse", ["--plant", "pendulum", "--law", "d"], "needs the gain kd"),
    ("analyse", ["--plant", "pendulum", "--law", "p", "--kp", "1,1", "--kd", "1,1"], "no gain kd"),
    ("analyse", ["--plant", "pendulum", "--law", "d", "--kd", "0,1", "--samples", "1"], ">= 2"),
    (
        "analyse",
        ["--plant", "pendulum", "--law", "d", "--kd", "0,1", "--samples", "100000"],
        "memory",
    ),
    ("analyse", ["--plant", "pendulum", "--law", "d", "--kd", "0,inf"], "finite"),
    # learn
    (
        "learn",
        ["--plant", "pendulum", "--law", "d", "--kd", "0,0.5", "--trials", "0"],
        "positive integer",
    ),
    ("learn", ["--plant", "pendulum", "--law", "d", "--kd", "0,0.5", "--trials", BIG], "memory"),
    (
        "learn",
        ["--plant", "pendulum", "--law", "d", "--kd", "0,0.5", "--trials", "2", "--samples", BIG],
        "memory",
    ),
    (
        "learn",
        [
            "--plant",
            "pendulum",
            "--law",
            "d",
            "--kd",
            "0,0.5",
            "--trials",
            "2",
            "--samples",
            "100000",
        ],
        "memory",
    ),
    (
        "learn",
        ["--plant", "pendulum", "--law", "d", "--kd", "0,0.5", "--trials", "2", "--plot-dir", ""],
        "non-empty path",
    ),
    (
        "learn",
        [
            "--plant",
            "pendulum",
            "--law",
            "d",
            "--kd",
            "0,0.5",
            "--trials",
            "2",
            "--plot-dir",
            "FILE",
        ],
        "is a file",
    ),
    # walk-learn
    ("walk-learn", ["--method", "fly", "--steps", "2"], "invalid choice"),
    ("walk-learn", ["--method", "pd", "--steps", "0"], "positive integer"),
    ("walk-learn", ["--method", "pd", "--steps", "2", "--checkpoint", ""], "non-empty path"),
    ("walk-learn", ["--method", "pd", "--steps", "2", "--checkpoint", "newdir/"], "names a folder"),
    (
        "walk-learn",
        ["--method", "pd", "--steps", "2", "--checkpoint", "FILE/ckpt.json"],
        "is a file",
    ),
    ("walk-learn", ["--method", "pd", "--steps", "2", "--plot-dir", "FILE"], "is a file"),
    (
        "walk-learn",
        ["--method", "d-impulse", "--steps", "2", "--gains", "thesis"],
        "--gains applies",
    ),
    ("walk-learn", ["--method", "pd", "--steps", "2", "--mass-error", "5"], "mass_error"),
    ("walk-learn", ["--method", "pd", "--steps", "2", "--kd-scale", "-1"], "kd_scale"),
    # reproduce, experiment, bench, models
    ("reproduce", ["--out", ""], "non-empty path"),
    ("reproduce", ["--out", "FILE"], "is a file"),
    ("experiment", ["chapter9", "--plot-dir", "figs"], "invalid choice"),
    ("experiment", ["chapter3", "--plot-dir", ""], "non-empty path"),
    ("experiment", ["chapter3", "--plot-dir", "FILE"], "is a file"),
    ("bench", ["--only", "nonsense"], "unknown benchmark"),
    ("models", ["--bogus"], "unrecognized arguments"),
]


def _snapshot(*roots: Path) -> dict:
    out = {}
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            for name in dirnames + filenames:
                p = Path(dirpath) / name
                out[str(p)] = p.read_bytes() if p.is_file() else None
    return out


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    work, home = tmp_path / "work", tmp_path / "home"
    work.mkdir()
    home.mkdir()
    (work / "FILE").write_text("a user's file\n")
    from generated import _build

    monkeypatch.setenv("ILC_CACHE_DIR", str(_build.cache_dir()))  # the compiled libraries stay put
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(home))
    return work, home


@pytest.mark.parametrize(
    "command, args, message", CASES, ids=[f"{c}-{i}" for i, (c, _, _) in enumerate(CASES)]
)
def test_hostile_input_is_one_line_exit_2_and_writes_nothing(
    sandbox, capsys, command, args, message
):
    work, home = sandbox
    before = _snapshot(work, home)
    try:
        status = main([command, *args])
    except SystemExit as exc:  # argparse
        status = exc.code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1, err
    assert lines[0].startswith(f"ilc {command}: error: "), err
    assert message in lines[0], err
    assert _snapshot(work, home) == before, "files were written or changed"
