"""``ilc walk`` prints its steps as they are written (streamed): an interrupt while printing
keeps the steps printed so far as valid output, and a fall exits 1 with its steps printed."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ilc.cli.main import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("as_json", [True, False])
def test_sigint_while_printing_keeps_the_steps_printed_so_far(as_json):
    steps = 20000
    argv = ["walk", "--steps", str(steps), "--rtol", "1e-6", *(["--json"] if as_json else [])]
    proc = subprocess.Popen(
        [sys.executable, "-m", "ilc", *argv],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        bufsize=0,  # unbuffered: what read() does not return stays for communicate()
    )
    # Printing has begun once output arrives; unread, the pipe fills and the walk waits in
    # write(), where the signal reaches it.
    head = b""
    while len(head) < 4096:
        head += proc.stdout.read(4096 - len(head))
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    text, err = (head + out).decode(), err.decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted while printing" in err
    if as_json:
        data = json.loads(text)
        indices = [s["index"] for s in data["steps"]]
        assert data["interrupted"] is True and data["steps_completed"] == steps
        assert 0 < len(indices) < steps and indices == list(range(len(indices)))
    else:
        rows = text.splitlines()[1:]
        assert 0 < len(rows) < steps and "completed" not in text
        assert [int(r.split()[0]) for r in rows] == list(range(len(rows)))


def test_a_fall_exits_1_with_the_steps_walked(capsys):
    assert main(["walk", "--slope-deg", "-9", "--steps", "50", "--json"]) == 1
    cap = capsys.readouterr()
    data = json.loads(cap.out)
    assert data["fell"] and 0 < len(data["steps"]) == data["steps_completed"] < 50
    assert "fell" in cap.err and len(cap.err.strip().splitlines()) == 1
    assert main(["walk", "--slope-deg", "-9", "--steps", "50"]) == 1
    out = capsys.readouterr().out
    assert "fell:" in out and len(out.splitlines()) == data["steps_completed"] + 2


def test_walk_json_is_the_same_streamed_or_built(capsys):
    from ilc.cli import passive_walks
    from ilc.core.jsonio import dumps

    assert main(["walk", "--steps", "7", "--keep", "last:3", "--json"]) == 0
    streamed = capsys.readouterr().out
    built = passive_walks.walk_job(-3.0, 7, keep=3).to_json()
    assert streamed == dumps(built, indent=2) + "\n"


@pytest.mark.parametrize("indent", [None, 2])
def test_jsonio_write_gives_the_text_of_dumps(indent):
    import numpy as np

    from ilc.core import jsonio

    def value():
        return {
            "a": [1, {"b": []}, {}],
            "e": np.array([1.0, np.nan, np.inf, 3.5] * 10000),
            "n": np.array([]),
            "s": iter([{"x": [1.5, 2.0]}, {"y": {}}]),
            "t": iter([]),
            "z": None,
        }

    pieces: list[str] = []
    jsonio.write(value(), pieces.append, indent)
    plain = {k: list(v) if k in "st" else v for k, v in value().items()}
    assert "".join(pieces) == jsonio.dumps(plain, indent=indent)
    assert max(len(p) for p in pieces) < 100000  # no piece holds the whole array
