"""Regression tests for long runs and lost work on the command line: signals, progress,
bounded memory, figures that fail after the result exists, closed pipes."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT

from ilc.cli.main import main
from ilc.errors import OutputPathError
from ilc.learn import analysis, laws
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import pendulum


def _ilc(*args, **kwargs):
    return subprocess.Popen(
        [sys.executable, "-m", "ilc", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kwargs,
    )


def test_sigterm_ends_a_long_walk_cleanly_with_what_was_computed():
    proc = _ilc("walk", "--slope-deg", "-3", "--steps", "100000000", "--keep", "last:3", "--json")
    first = proc.stderr.readline()  # the first progress line: walking has started
    assert first.startswith("[walk]"), first
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted after" in err
    data = json.loads(out)
    assert data["interrupted"] and data["steps_completed"] > 3 and not data["fell"]
    assert [s["index"] for s in data["steps"]] == list(
        range(data["steps_completed"] - 3, data["steps_completed"])
    )


def test_keep_last_keeps_only_the_last_steps(capsys):
    assert main(["walk", "--slope-deg", "-3", "--steps", "12", "--keep", "last:2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["steps_completed"] == 12 and [s["index"] for s in data["steps"]] == [10, 11]


def test_long_walks_show_progress(capsys):
    assert main(["walk", "--slope-deg", "-3", "--steps", "600", "--keep", "last:1"]) == 0
    err = capsys.readouterr().err
    assert "[walk]" in err and "600/600" in err


def test_a_failed_figure_write_keeps_the_computed_json(tmp_path, capsys, monkeypatch):
    from ilc import plots

    def broken(*args, **kwargs):
        raise OutputPathError("cannot write figure: disk full")

    monkeypatch.setattr(plots, "stick_diagram", broken)
    status = main(
        ["walk", "--slope-deg", "-3", "--steps", "3", "--json", "--plot-dir", str(tmp_path)]
    )
    cap = capsys.readouterr()
    assert status == 2 and "disk full" in cap.err
    data = json.loads(cap.out)
    assert len(data["steps"]) == 3 and data["figures"] == []


def test_a_pipe_closed_early_ends_quietly():
    cmd = [sys.executable, "-m", "ilc", "walk", "--slope-deg", "-3", "--steps", "300", "--json"]
    shell = " ".join(cmd) + " | head -n 1"
    proc = subprocess.run(
        ["bash", "-o", "pipefail", "-c", shell], cwd=ROOT, capture_output=True, text=True
    )
    assert proc.stdout.strip() == "{"
    assert "BrokenPipeError" not in proc.stderr and "Traceback" not in proc.stderr
    assert proc.returncode == 0, proc.stderr


def test_sampled_transient_growth_is_close_to_every_power():
    t = input_error_operator(pendulum(), laws.D([0.0, 0.5]), 40)
    exact, k_exact = analysis.transient_growth(t, 3000)
    assert analysis.transient_growth_method(40, 3000) == "every power"
    old = analysis._EVERY_POWER_FLOPS
    try:
        analysis._EVERY_POWER_FLOPS = 0.0  # force sampling on the same operator
        assert analysis.transient_growth_method(40, 3000) == "sampled powers"
        sampled, k_sampled = analysis.transient_growth(t, 3000)
    finally:
        analysis._EVERY_POWER_FLOPS = old
    # The maximum over a subset can only be lower; a flat peak keeps it close.
    assert sampled <= exact * (1 + 1e-12) and sampled > 0.98 * exact
    assert abs(np.log2(k_sampled / k_exact)) < 0.5


def test_large_analyses_state_their_method_and_show_progress(capsys):
    assert (
        main(
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "d",
                "--kd",
                "0,0.5",
                "--samples",
                "400",
                "--max-power",
                "400",
                "--json",
            ]
        )
        == 0
    )
    cap = capsys.readouterr()
    data = json.loads(cap.out)
    assert data["transient_growth"]["method"] in ("every power", "sampled powers")
    assert "[analyse]" in cap.err and "transient growth" in cap.err


@pytest.mark.parametrize("kd", ["1e200,1e200", "0,1e200"])
def test_huge_gains_say_the_operator_is_not_finite(kd, capsys):
    assert main(["analyse", "--plant", "pendulum", "--law", "d", "--kd", kd]) == 2
    err = capsys.readouterr().err
    assert "not finite" in err and "SVD" not in err
