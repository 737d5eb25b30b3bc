"""Checkpoints of walk-learn runs: schema validation, paths, interrupts, memory budget."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT, model

from ilc.errors import InputError, MemoryBudgetError, OutputPathError
from ilc.walker import checkpoint as ckpt
from ilc.walker import history_file
from ilc.walker import pd_ilc as PD
from ilc.walker.learning_operator import design_gains
from ilc.walker.pd_ilc import history_width
from ilc.walker.reference import make_reference
from ilc.walker.run import Interrupted, WalkLearnSpec, run_spec
from ilc.walker.run import impulse as impulse_job
from ilc.walker.run import pd as pd_job
from ilc.walker.run.setup import memory_estimate, true_params

cg = model("compass_gait")


def spec(**fields) -> WalkLearnSpec:
    """The compass gait's declared run (pd unless ``method`` is given), with ``fields``."""
    return WalkLearnSpec.defaults_for(cg, **fields)


@pytest.fixture(scope="module")
def prepared():
    reference = make_reference(cg)
    kp, kd, _, _ = design_gains(cg, reference)
    return reference, kp, kd


@pytest.fixture(scope="module")
def saved(prepared, tmp_path_factory):
    """A genuine 50-step checkpoint: its path, settings, shapes, width and file contents."""
    path = tmp_path_factory.mktemp("ck") / "run.json"
    run_spec(cg, spec(steps=50, continuation_steps=20), checkpoint=path, prepared=prepared)
    inner = json.loads(json.loads(path.read_text())["payload"])
    m = prepared[0].samples
    return {
        "path": path,
        "inner": inner,
        "settings": inner["settings"],
        "shapes": {"x0": (cg.n_x,), "u": (m, cg.n_u)},
        "width": history_width(cg, m),
        "history": ckpt.history_path(path).read_bytes(),
    }


@pytest.fixture
def no_computation(monkeypatch):
    """Fail loudly if a run gets as far as computing its reference gait."""

    def refuse(*args, **kwargs):
        raise AssertionError("computation started before the input was checked")

    monkeypatch.setattr(pd_job, "prepare", refuse)
    monkeypatch.setattr(impulse_job, "impulse_dilc", refuse)


def _sealed(inner) -> str:
    """``inner`` with a consistent checksum, as a hand-made file would have."""
    payload = inner if isinstance(inner, str) else json.dumps(inner)
    return json.dumps({"sha256": hashlib.sha256(payload.encode()).hexdigest(), "payload": payload})


def _edit(**state_changes):
    def change(inner):
        inner["state"].update(state_changes)
        return _sealed(inner)

    return change


def _edit_history(**changes):
    def change(inner):
        inner["state"]["history"].update(changes)
        return _sealed(inner)

    return change


def _drop(where, key):
    def change(inner):
        (inner if where is None else inner[where]).pop(key)
        return _sealed(inner)

    return change


MALFORMED = [  # (case, new contents of the state file, part of the message)
    ("empty file", "", "not JSON"),
    ("not JSON", "{not json", "not JSON"),
    ("a list", "[1, 2]", "is not a checkpoint"),
    ("a string", '"checkpoint"', "is not a checkpoint"),
    ("null", "null", "is not a checkpoint"),
    ("numbers for strings", '{"sha256": 1, "payload": 2}', "must be strings"),
    ("no payload", '{"sha256": "ab"}', "is not a checkpoint"),
    ("extra key", '{"sha256": "ab", "payload": "{}", "x": 1}', "is not a checkpoint"),
    ("checksum mismatch", '{"sha256": "00", "payload": "{}"}', "corrupt (checksum"),
    ("payload not JSON", _sealed("{oops"), "payload is not JSON"),
    ("payload a list", _sealed("[1, 2]"), "payload is a list"),
    ("payload empty object", _sealed("{}"), "no 'format', 'settings', 'state'"),
    ("no settings", _drop(None, "settings"), "no 'settings'"),
    ("no state", _drop(None, "state"), "no 'state'"),
    ("old format", lambda inner: _sealed(dict(inner, format=1)), "has format 1, expected 2"),
    ("format a string", lambda inner: _sealed(dict(inner, format="2")), "has format '2'"),
    ("settings a list", lambda inner: _sealed(dict(inner, settings=[1])), "must be objects"),
    (
        "other settings",
        lambda inner: _sealed(dict(inner, settings=dict(inner["settings"], kd_scale=2.0))),
        "other settings",
    ),
    ("state a list", lambda inner: _sealed(dict(inner, state=[1, 2])), "must be objects"),
    ("state without u", _drop("state", "u"), "exactly the keys"),
    ("state with extra key", _edit(extra=1), "exactly the keys"),
    ("k a string", _edit(k="50"), "state.k must be a non-negative integer"),
    ("k a float", _edit(k=50.0), "state.k must be"),
    ("k a bool", _edit(k=True), "state.k must be"),
    ("k negative", _edit(k=-1), "state.k must be"),
    ("k beyond the history", _edit(k=51), "covers 50 rows but state.k is 51"),
    ("x0 a dict", _edit(x0={"a": 1}), "state.x0 must be a list"),
    ("x0 too short", _edit(x0=[0.1, 0.2]), "state.x0 has shape (2,), expected (4,)"),
    ("x0 with a string", _edit(x0=[0.1, "a", 0.3, 0.4]), "state.x0 must hold finite numbers"),
    ("x0 with a bool", _edit(x0=[0.1, True, 0.3, 0.4]), "finite numbers"),
    ("x0 with NaN", _edit(x0=[0.1, float("nan"), 0.3, 0.4]), "finite numbers"),
    ("x0 with a huge integer", _edit(x0=[0.1, 10**400, 0.3, 0.4]), "finite numbers"),
    ("x0 nested", _edit(x0=[[0.1], [0.2], [0.3], [0.4]]), "state.x0 has shape (4, 1)"),
    ("u flat", _edit(u=[0.0] * 16), "state.u has shape (16,), expected (8, 2)"),
    ("u too few samples", _edit(u=[[0.0, 0.0]] * 7), "state.u has shape (7, 2)"),
    ("u ragged", _edit(u=[[0.0, 0.0]] * 7 + [[0.0]]), "state.u"),
    ("u a number", _edit(u=3.0), "state.u must be a list"),
    ("n_prev a string", _edit(n_prev="8"), "state.n_prev"),
    ("n_prev too large", _edit(n_prev=9), "state.n_prev must be an integer in [0, 8]"),
    ("history a list", _edit(history=[1]), "state.history must be an object"),
    (
        "history without chunks",
        lambda inner: _sealed(
            dict(inner, state=dict(inner["state"], history={"rows": 50, "width": 24, "chunks": 1}))
        ),
        "state.history must be",
    ),
    ("history width", _edit_history(width=5), "state.history.width is 5, expected "),
    ("history width zero", _edit_history(width=0), "a positive one"),
    ("history rows a string", _edit_history(rows="50"), "non-negative integers"),
    ("history chunks a list", _edit_history(chunks=[[50]]), "non-negative integers"),
    ("history bytes negative", _edit_history(bytes=-1), "non-negative integers"),
    ("history bytes inconsistent", _edit_history(bytes=10), "inconsistent"),
    ("history chunks inconsistent", _edit_history(chunks=0, bytes=50 * 24 * 8), "inconsistent"),
    ("chain not hex", _edit_history(chain="z" * 64), "SHA-256 hex digest"),
    ("chain short", _edit_history(chain="ab"), "SHA-256 hex digest"),
    ("chain wrong", _edit_history(chain="0" * 64), "does not match the state"),
    (
        "more chunks than the file",
        _edit_history(chunks=2, bytes=2 * 56 + 50 * history_width(cg, 8) * 8),
        "is truncated (chunk 1 of 2)",
    ),
]


@pytest.mark.parametrize("case, contents, message", MALFORMED, ids=[c[0] for c in MALFORMED])
def test_malformed_checkpoints_are_refused_in_one_line(saved, tmp_path, case, contents, message):
    path = tmp_path / "hand-made.json"
    ckpt.history_path(path).write_bytes(saved["history"])
    inner = json.loads(json.dumps(saved["inner"]))
    path.write_text(contents(inner) if callable(contents) else contents)
    with pytest.raises(ckpt.CheckpointError) as info:
        ckpt.load(path, saved["settings"], saved["shapes"], saved["width"])
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text
    assert isinstance(info.value, InputError) and isinstance(info.value, ValueError)


def test_binary_file_is_unreadable(saved, tmp_path):
    path = tmp_path / "bin.json"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ckpt.CheckpointError, match="unreadable"):
        ckpt.load(path, saved["settings"], saved["shapes"], saved["width"])


@pytest.mark.parametrize(
    "case, damage, message",
    [
        ("missing", lambda data: None, "cannot be read"),
        ("truncated", lambda data: data[: len(data) // 2], "is truncated"),
        ("no data", lambda data: b"", "is truncated"),
        (
            "flipped byte",
            lambda data: data[:100] + bytes([data[100] ^ 1]) + data[101:],
            "is corrupt (chunk 0 checksum)",
        ),
        ("bad magic", lambda data: b"X" + data[1:], "is corrupt (chunk 0 header)"),
        ("header only", lambda data: data[:56], "is truncated (chunk 0 of 1)"),
    ],
)
def test_damaged_history_is_refused(saved, tmp_path, case, damage, message):
    path = tmp_path / "run.json"
    path.write_text(saved["path"].read_text())
    data = damage(saved["history"])
    if data is not None:
        ckpt.history_path(path).write_bytes(data)
    with pytest.raises(ckpt.CheckpointError) as info:
        ckpt.load(path, saved["settings"], saved["shapes"], saved["width"])
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_history_tail_beyond_the_state_is_ignored_and_cut_off(saved, tmp_path):
    path = tmp_path / "run.json"
    path.write_text(saved["path"].read_text())
    ckpt.history_path(path).write_bytes(saved["history"] + b"torn append \x00\x01")
    state = ckpt.load(path, saved["settings"], saved["shapes"], saved["width"])
    assert state["k"] == 50 and state["history"].shape == (50, saved["width"])
    ckpt.save(path, state, saved["settings"])  # nothing new: the tail goes, the chunks stay
    assert ckpt.history_path(path).read_bytes() == saved["history"]


def test_a_foreign_history_file_is_not_overwritten(prepared, tmp_path, no_computation):
    path = tmp_path / "run.json"
    ckpt.history_path(path).write_text("precious notes\n")
    with pytest.raises(ckpt.CheckpointError, match="not a checkpoint history"):
        ckpt.load(path, {}, None, None)
    assert ckpt.history_path(path).read_text() == "precious notes\n"


def test_history_grows_linearly_and_resume_is_bit_exact(prepared, tmp_path):
    """Saves append chunks; a state file older than its history (killed between the append
    and the state write) resumes from the rows it lists, to the same arrays bit for bit."""
    run = spec(steps=450, continuation_steps=100)
    kwargs = dict(prepared=prepared, keep_run=True)
    whole = run_spec(cg, run, **kwargs)
    path = tmp_path / "run.json"
    run_spec(cg, run.replace(steps=200), checkpoint=path, **kwargs)
    old_state = path.read_text()
    run_spec(cg, run.replace(steps=400), checkpoint=path, **kwargs)
    width = history_width(cg, prepared[0].samples)
    header = history_file.HEADER.size
    # Two chunks, nothing rewritten:
    assert ckpt.history_path(path).stat().st_size == 2 * header + 400 * width * 8
    path.write_text(old_state)  # as if killed after appending rows 200-399, before the state write
    resumed = run_spec(cg, run, checkpoint=path, **kwargs)
    assert ckpt.history_path(path).stat().st_size == 3 * header + 450 * width * 8
    a, b = resumed.run, whole.run
    for name in ("u", "x0", "rms_state_error", "rms_input_error", "torque_norm", "feedback_gain"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert json.dumps(resumed.to_json()) == json.dumps(whole.to_json())  # the public record too


@pytest.mark.parametrize(
    "checkpoint, message",
    [
        ("", "checkpoint must be a non-empty path"),
        ("   ", "checkpoint must be a non-empty path"),
        ("newdir/", "names a folder"),
        (".", "names a folder"),
        ("afile/ck.json", "is a file, not a folder"),
    ],
)
def test_bad_checkpoint_paths_are_refused_before_computing(
    tmp_path, monkeypatch, no_computation, checkpoint, message
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OutputPathError, match=message):
        run_spec(cg, spec(steps=10), checkpoint=checkpoint)
    assert not (tmp_path / "newdir").exists()


def test_unwritable_checkpoint_folder_is_refused_before_computing(
    tmp_path, monkeypatch, no_computation
):
    folder = tmp_path / "ro"
    folder.mkdir()
    real_access = os.access

    def access(p, mode, **kw):  # works as root too, unlike chmod
        return False if os.fspath(p) == os.fspath(folder) else real_access(p, mode, **kw)

    monkeypatch.setattr(os, "access", access)
    with pytest.raises(OutputPathError, match="not writable"):
        run_spec(cg, spec(steps=10), checkpoint=folder / "ck.json")


def test_history_path_that_is_a_folder_is_refused(tmp_path, no_computation):
    ckpt.history_path(tmp_path / "ck.json").mkdir()
    with pytest.raises(OutputPathError, match="checkpoint history"):
        run_spec(cg, spec(steps=10), checkpoint=tmp_path / "ck.json")


def test_checkpoint_for_d_impulse_is_refused(tmp_path, no_computation):
    with pytest.raises(InputError, match="checkpoint applies to method 'pd'"):
        # even an empty checkpoint path is not "off"
        run_spec(cg, spec(method="d-impulse", steps=10), checkpoint="")


def test_a_failing_save_stops_the_run_in_one_line(prepared, tmp_path, monkeypatch):
    calls = []
    real = ckpt._write_atomic

    def fail_second(path, text):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        real(path, text)

    monkeypatch.setattr(ckpt, "_write_atomic", fail_second)
    path = tmp_path / "run.json"
    with pytest.raises(ckpt.CheckpointWriteError) as info:
        run = spec(steps=500, continuation_steps=100)
        run_spec(cg, run, checkpoint=path, prepared=prepared)
    text = str(info.value)
    assert isinstance(info.value, OutputPathError) and "\n" not in text
    assert "No space left on device" in text and "stopped after 400 steps" in text
    assert "holds 200" in text
    settings = json.loads(json.loads(path.read_text())["payload"])["settings"]
    assert ckpt.load(path, settings)["k"] == 200  # the last good checkpoint is intact


def test_keyboard_interrupt_checkpoints_the_last_completed_step(prepared, tmp_path, monkeypatch):
    run = spec(steps=400, continuation_steps=100)
    whole = run_spec(cg, run, prepared=prepared)
    real = PD.run_trial

    def interrupt_at_250(*args, step_index=0, **kw):
        if step_index == 250:
            raise KeyboardInterrupt
        return real(*args, step_index=step_index, **kw)

    monkeypatch.setattr(PD, "run_trial", interrupt_at_250)
    path = tmp_path / "run.json"
    with pytest.raises(Interrupted) as info:
        run_spec(cg, run, checkpoint=path, prepared=prepared)
    exc = info.value
    assert isinstance(exc, KeyboardInterrupt)
    assert (exc.steps_completed, exc.steps_saved, exc.steps) == (250, 250, 400)
    assert exc.checkpoint == path
    assert "interrupted after 250 of 400 steps" in str(exc) and str(path) in str(exc)
    with pytest.raises(Interrupted, match="no checkpoint was asked for") as info:
        run_spec(cg, run, prepared=prepared)
    assert info.value.checkpoint is None and info.value.steps_completed == 250
    monkeypatch.setattr(PD, "run_trial", real)
    resumed = run_spec(cg, run, checkpoint=path, prepared=prepared)
    assert resumed.rms_state_error == whole.rms_state_error
    assert resumed.fixed_point == whole.fixed_point


def test_true_params_reads_the_models_masses():
    assert true_params(cg, 0.0) == {}
    assert true_params(cg, 0.1) == {"m": cg.defaults["m"] * 1.1, "m_h": cg.defaults["m_h"] * 1.1}
    fake = type(
        "Fake",
        (),
        {
            "parameters": [
                type("P", (), {"name": "m", "default": 2.0, "unit": "kg"})(),
                type("P", (), {"name": "m_h", "default": 3.0, "unit": "kg"})(),
                type("P", (), {"name": "I", "default": 0.5, "unit": "kg m^2"})(),
                type("P", (), {"name": "a", "default": 0.5, "unit": "m"})(),
            ]
        },
    )()
    # Every mass and inertia, on top of the model's own parameters; lengths are left alone.
    assert true_params(fake, 0.5) == {"m": 3.0, "m_h": 4.5, "I": 0.75}
    assert true_params(fake, 0.5, {"m": 4.0, "a": 0.6}) == {
        "m": 6.0,
        "m_h": 4.5,
        "I": 0.75,
        "a": 0.6,
    }


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(steps=0), "steps must be a positive integer"),
        (dict(steps=2.5), "steps must be a positive integer"),
        (dict(steps=True), "steps must be a positive integer"),
        (dict(kd_scale=-1.0), "kd_scale must be a positive number"),
        (dict(kd_scale=float("nan")), "kd_scale must be"),
        (dict(kd_scale="1"), "kd_scale must be"),
        (dict(mass_error=1.5), "mass_error must lie in"),
        (dict(mass_error=float("nan")), "mass_error must lie in"),
        (dict(mass_error="0.1"), "mass_error must lie in"),
        (dict(method="q"), "unknown method 'q'"),
        (dict(gains="other"), "unknown gains 'other'"),
        (dict(continuation_steps=-1), "continuation_steps must be"),
    ],
)
def test_bad_input_names_the_parameter(no_computation, kwargs, message):
    with pytest.raises(InputError, match=message) as info:
        run_spec(cg, spec(**{"method": "pd", "steps": 10, **kwargs}))
    assert "--" not in str(info.value)  # library messages name parameters, not flags


@pytest.mark.parametrize("method", ["pd", "d-impulse"])
def test_huge_step_counts_are_refused_at_once(no_computation, method):
    t0 = time.perf_counter()
    with pytest.raises(MemoryBudgetError, match="walk-learn with 1000000000000 steps"):
        run_spec(cg, spec(method=method, steps=10**12))
    assert time.perf_counter() - t0 < 1.0


def test_max_memory_is_the_budget(prepared, no_computation):
    with pytest.raises(MemoryBudgetError):
        run_spec(cg, spec(steps=1000), max_memory=10_000)
    estimate = memory_estimate(cg, "pd", 20, prepared[0].samples)
    assert 20 * 2 * 8 * 24 < estimate < 20 * 1000
    out = run_spec(cg, spec(steps=20), prepared=prepared, max_memory=int(estimate) + 1)
    assert out.steps_completed == 20
    with pytest.raises(MemoryBudgetError):  # the exact estimate, once the reference is known
        run_spec(cg, spec(steps=20), prepared=prepared, max_memory=int(estimate) - 1)


def test_sigint_checkpoints_and_the_same_command_resumes(tmp_path):
    """A real SIGINT part-way (the CLI's KeyboardInterrupt), then the same command resumes."""
    path = tmp_path / "ck.json"
    steps = "3000"
    cmd = [
        sys.executable,
        "-m",
        "ilc",
        "walk-learn",
        "--method",
        "pd",
        "--steps",
        steps,
        "--json",
        "--checkpoint",
        str(path),
    ]
    # SIGINT is ignored in children of a background shell job: restore it for the child.
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 240
    while not path.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.3)  # some steps past the first checkpoint (step 200)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "interrupted" in err, err[-2000:]
    settings = json.loads(json.loads(path.read_text())["payload"])["settings"]
    k = ckpt.load(path, settings)["k"]
    assert 200 < k < int(steps), k  # saved at the interrupt, not only at the last multiple of 200
    resumed = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    whole = subprocess.run(cmd[:-2], cwd=ROOT, capture_output=True, text=True, timeout=300)
    a, b = json.loads(resumed.stdout), json.loads(whole.stdout)
    assert len(a["rms_state_error"]) == int(steps)
    assert a["rms_state_error"] == b["rms_state_error"]
    assert a["final_rms_input_error"] == b["final_rms_input_error"]


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt  # what the CLI installs for SIGTERM


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_an_interrupt_during_a_save_lands_after_it(sig):
    sig = getattr(signal, sig)
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    # Python's own SIGINT handler, as in a terminal: a job started in the background by a
    # shell without job control inherits SIGINT ignored, which the deferral rightly keeps.
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    done = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with ckpt._signals_deferred():
                os.kill(os.getpid(), sig)
                time.sleep(0.05)
                done.append("saved")  # not cut short
    finally:
        signal.signal(signal.SIGTERM, previous)
        restored_int = signal.signal(signal.SIGINT, previous_int)
    assert done == ["saved"] and restored_int is signal.default_int_handler
