"""SIGINT and SIGTERM anywhere end a run as interrupted: status 130, one line, no traceback.

A signal Python could not raise where it came (a ``__del__``, a library that swallows it)
still ends the run as interrupted; a second signal during the clean-up is only recorded.
"""

import random
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT

from ilc.cli import main as cli


@pytest.fixture
def command(monkeypatch):
    """``command(fn)``: ``ilc fixed-point`` runs ``fn()`` instead (its status returned)."""

    def install(fn):
        parser = cli.build_parser()
        real = parser.parse_known_args

        def parse(argv=None):
            args, extra = real(argv)
            args.func = lambda _args: fn()
            return args, extra

        monkeypatch.setattr(parser, "parse_known_args", parse)
        monkeypatch.setattr(cli, "build_parser", lambda: parser)

    return install


def test_an_interrupt_a_command_swallowed_still_ends_130(command, capsys):
    def swallowing():
        try:
            signal.raise_signal(signal.SIGTERM)
        except KeyboardInterrupt:
            pass  # as a C library's callback does
        return 0

    command(swallowing)
    assert cli.main(["fixed-point"]) == 130
    assert capsys.readouterr().err.strip() == "ilc fixed-point: interrupted"


def test_an_interrupt_inside_a_finaliser_is_silent_and_ends_130(command, capsys):
    class Finalised:
        def __del__(self):
            signal.raise_signal(signal.SIGTERM)  # raises inside __del__: unraisable

    def run():
        Finalised()
        return 0

    command(run)
    assert cli.main(["fixed-point"]) == 130
    err = capsys.readouterr().err
    assert "Traceback" not in err and "Exception ignored" not in err


def test_a_second_signal_during_the_cleanup_does_not_cut_it_short(command, capsys):
    cleaned = []

    def run():
        try:
            signal.raise_signal(signal.SIGTERM)
        finally:
            signal.raise_signal(signal.SIGTERM)  # the second one: recorded, not raised
            cleaned.append(True)

    command(run)
    assert cli.main(["fixed-point"]) == 130
    assert cleaned == [True]
    assert "Traceback" not in capsys.readouterr().err


def test_handlers_are_put_back_after_the_command(command):
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    hook = sys.unraisablehook
    command(lambda: 0)
    assert cli.main(["fixed-point"]) == 0
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
    assert sys.unraisablehook is hook


COMMANDS = {
    "walk": ["walk", "--steps", "400"],
    "learn": ["learn", "--plant", "pendulum", "--law", "d", "--kd", "0,0.5", "--trials", "400"],
    "optimise-gait": [
        "optimise-gait",
        *("--model", "compass_gait", "--period", "0.7", "--step-length", "0.5"),
        *("--intervals", "60"),
    ],
}


def _wait_for_handler(pid: int, sig=signal.SIGTERM, timeout: float = 30.0) -> None:
    """Wait until ``pid`` catches ``sig`` (``SigCgt`` in /proc): before, while the
    interpreter itself starts, a signal meets its default action (ilc.cli.main)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            status = open(f"/proc/{pid}/status").read()
        except FileNotFoundError:
            return  # already gone
        caught = int(status.split("SigCgt:")[1].split()[0], 16)
        if caught >> (sig - 1) & 1:
            return
        time.sleep(0.005)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_sigterm_at_a_random_moment_ends_130_without_a_traceback(name, tmp_path):
    rng = random.Random(f"issue23-{name}")
    delay, burst = rng.uniform(0.0, 2.5), rng.choice([1, 2])
    proc = subprocess.Popen(
        [sys.executable, "-m", "ilc", *COMMANDS[name]],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for_handler(proc.pid)
        time.sleep(delay)
        for _ in range(burst):  # sometimes a second one, as during the clean-up
            proc.send_signal(signal.SIGTERM)
            time.sleep(0.02)
        err = proc.communicate(timeout=120)[1]
    finally:
        proc.kill()
    assert "Traceback" not in err and "Exception ignored" not in err, err
    if proc.returncode != 0:  # 0: it had finished before the signal
        assert "interrupted" in (err.strip().splitlines() or [""])[-1], (proc.returncode, err)
        assert proc.returncode == 130, (delay, burst, err)


def test_sigterm_while_the_interpreter_starts_the_command_ends_130(tmp_path):
    """The handlers are installed before the commands' imports (a second or more)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "ilc", "fixed-point"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for_handler(proc.pid)  # at once: the commands' imports are still running
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130 and "Traceback" not in err, err
