"""Output paths really checked before computing: a probe file beside the target, names that
are not UTF-8, mount points; each a one-line refusal with exit 2, before any work."""

import errno
import os
import tempfile
from pathlib import Path

import pytest

from ilc.cli.main import main
from ilc.core import paths
from ilc.errors import OutputPathError

GAIT = ["optimise-gait", "--model", "compass_gait", "--period", "0.7", "--step-length", "0.5"]


def _one_line(capsys, *words):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert all(w in err for w in words), err
    return err


@pytest.fixture
def no_work(monkeypatch):
    """Any computation fails the test: the refusal must come first."""
    monkeypatch.setattr("ilc.gait.optimise_gait", lambda *a, **k: pytest.fail("computed"))
    monkeypatch.setattr("ilc.walker.run.run_spec", lambda *a, **k: pytest.fail("computed"))


@pytest.fixture
def unwritable_folder(tmp_path, monkeypatch):
    """A folder whose permission bits allow writing but where no file can be created (as
    ``/sys`` or a read-only mount, even for root)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    real = tempfile.mkstemp

    def mkstemp(*args, dir=None, **kwargs):
        if dir is not None and Path(dir).resolve() == folder.resolve():
            raise OSError(errno.EROFS, os.strerror(errno.EROFS))
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    return folder


def test_the_probe_refuses_what_permission_bits_allow(unwritable_folder):
    for check in (paths.output_file, paths.output_dir):
        with pytest.raises(OutputPathError, match="cannot write in folder"):
            check(unwritable_folder / "new" / "x.json", "--out")
    with pytest.raises(OutputPathError, match="Read-only"):
        paths.output_dir(unwritable_folder, "--plot-dir")
    assert list(unwritable_folder.iterdir()) == []


def test_the_probe_leaves_nothing_behind(tmp_path):
    paths.output_file(tmp_path / "x.json")
    paths.output_dir(tmp_path / "figs")
    assert list(tmp_path.iterdir()) == []


def test_checkpoint_in_an_unwritable_folder_fails_before_the_first_step(
    unwritable_folder, no_work, capsys
):
    ck = unwritable_folder / "ck.json"
    assert main(["walk-learn", "--method", "pd", "--steps", "10", "--checkpoint", str(ck)]) == 2
    _one_line(capsys, "--checkpoint", str(unwritable_folder))


@pytest.mark.skipif(not os.path.isdir("/sys/kernel"), reason="no /sys")
def test_checkpoint_under_sys_kernel_fails_before_the_first_step(no_work, capsys):
    if os.access("/sys/kernel", os.W_OK) and _creatable("/sys/kernel"):
        pytest.skip("/sys/kernel is writable here")
    argv = ["walk-learn", "--method", "pd", "--steps", "10", "--checkpoint", "/sys/kernel/ck.json"]
    assert main(argv) == 2
    _one_line(capsys, "--checkpoint", "/sys/kernel")


def _creatable(folder):
    try:
        fd, name = tempfile.mkstemp(dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(name)
    return True


def test_out_at_a_mount_point_is_refused_before_computing(tmp_path, monkeypatch, no_work, capsys):
    target = tmp_path / "mounted.json"
    target.write_text("{}")
    real = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: Path(p) == target or real(p))
    assert main([*GAIT, "--out", str(target)]) == 2
    _one_line(capsys, "--out", "mount point")


def test_non_utf8_output_name_is_one_line(tmp_path, monkeypatch, no_work, capsys):
    monkeypatch.chdir(tmp_path)
    name = os.fsdecode(b"sw\xff.json")  # as argv holds it: a lone surrogate
    assert main([*GAIT, "--out", name]) == 2
    _one_line(capsys, "--out", "UTF-8")
    assert list(tmp_path.iterdir()) == []


def test_symlink_loop_output_is_one_line(tmp_path, no_work, capsys):
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    assert main([*GAIT, "--out", str(loop / "og.json")]) == 2
    _one_line(capsys, "--out", "loop")
