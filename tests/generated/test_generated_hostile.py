"""The loader under hostile conditions: shared or broken caches, bad libraries, bad inputs."""

import contextlib
import hashlib
import json
import os
import stat
import subprocess
import sys
import tempfile
import warnings

import numpy as np
import pytest
from conftest import ROOT, run_python

import generated
from generated import _build
from generated._model import Model

GEN = _build.HERE
X_PEND, U_PEND = np.array([0.3, 0.1]), np.array([0.2])
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty private ``ILC_CACHE_DIR`` and fresh once-per-process state."""
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(_build, "_warned", set(), raising=False)
    monkeypatch.setattr(_build, "_private", {}, raising=False)
    monkeypatch.setattr(_build, "_unusable_why", {}, raising=False)
    return tmp_path / "cache"


def fresh(name="pendulum"):
    return Model(name, generated.manifest()["models"][name], GEN)


def reference(fname, *args, name="pendulum"):
    """CasADi's own evaluation: the same numbers as the C back end, from no cache at all."""
    m = fresh(name)
    out = m.casadi_function(fname)(*args, m.param_vector())
    return np.asarray(out, dtype=float).ravel()


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """Fresh pendulum and compass-gait models compiled into a private cache."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ILC_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
        pend, cg = fresh(), fresh("compass_gait")
        assert pend.load() == "c" and cg.load() == "c"
    return pend, cg


@contextlib.contextmanager
def runtime_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = []
        yield out
    out += [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]


def deny_writes_under(monkeypatch, root):
    """Make creating files under ``root`` fail with EACCES, as a read-only folder does.

    Needed because the tests run as root, for whom chmod 0555 does not stop writes.
    """
    root = os.path.realpath(root)

    def denied(path):
        return os.path.realpath(path).startswith(root)

    real_locked, real_mkstemp = _build._locked, tempfile.mkstemp

    def locked(path):
        if denied(path):
            raise PermissionError(13, "Permission denied", str(path))
        return real_locked(path)

    def mkstemp(*args, dir=None, **kwargs):
        if dir is not None and denied(dir):
            raise PermissionError(13, "Permission denied", str(dir))
        return real_mkstemp(*args, dir=dir, **kwargs)

    monkeypatch.setattr(_build, "_locked", locked)
    monkeypatch.setattr(_build.tempfile, "mkstemp", mkstemp)


# -- 1. clean removes only this project's files ----------------------------------------------
def test_clean_removes_only_own_files(cache):
    lib, key = _build.ensure_library("pendulum", GEN / "pendulum.c")
    old_lib = cache / f"compass_gait-{'ab' * 12}.so"  # built by an older version: digest sidecar
    old_lib.write_bytes(b"\x7fELF old")
    old_digest = hashlib.sha256(b"\x7fELF old").hexdigest()
    old_lib.with_name(old_lib.name + ".sha256").write_text(old_digest + "\n")
    own_tmp = cache / f".{lib.stem}-x1y2z3_q.so.tmp"  # left by an interrupted build
    own_tmp.write_bytes(b"")
    foreign = [
        "foo.so",
        "notes.tmp",
        "x.sha256",
        "y.lock",
        "pendulum.so",
        ".foo-x1y2.so.tmp",
        f"pendulum-{'cd' * 12}.so",  # our naming, but no sidecar
        f"unknown_model-{'ef' * 12}.so",
        f"unknown_model-{'ef' * 12}.so.sha256",
    ]
    for name in foreign:
        (cache / name).write_text("user data\n")
    proc = subprocess.run(
        [sys.executable, "-m", "generated", "clean"],
        cwd=ROOT,
        text=True,
        capture_output=True,
        env=dict(os.environ, ILC_CACHE_DIR=str(cache)),
    )
    assert proc.returncode == 0, proc.stderr
    left = sorted(p.name for p in cache.iterdir())
    assert left == sorted(foreign)
    assert all((cache / n).read_text() == "user data\n" for n in foreign)
    assert "removed 6 file(s)" in proc.stdout  # lib, sidecar, lock; old lib and sidecar; temp


def test_clean_of_missing_or_file_cache_is_harmless(tmp_path, monkeypatch):
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "nothing"))
    assert _build.clean() == 0
    (tmp_path / "file").write_text("x")
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "file"))
    assert _build.clean() == 0 and (tmp_path / "file").read_text() == "x"


# -- 2. unusable caches and compilers --------------------------------------------------------
def check_private_fallback(cache, configured):
    with runtime_warnings() as caught:
        m = fresh()
        got = m.dynamics(X_PEND, U_PEND)
        fresh("compass_gait").load()  # the second model reuses the private cache silently
    assert m.backend == "c"
    assert len(caught) == 1 and f"cache directory {configured} is unusable" in caught[0], caught
    private = _build.cache_dir()
    assert private != configured and f"private temporary cache {private}" in caught[0]
    assert len(list(private.glob("pendulum-*.so"))) == 1 and list(private.glob("compass_gait-*.so"))
    np.testing.assert_allclose(got, reference("dynamics", X_PEND, U_PEND), rtol=1e-13, atol=1e-13)


def test_cache_dir_that_is_a_file_falls_back_to_a_private_cache(cache):
    cache.parent.mkdir(exist_ok=True)
    cache.write_text("not a directory\n")
    check_private_fallback(cache, cache)
    assert cache.read_text() == "not a directory\n"


@pytest.mark.skipif(IS_ROOT, reason="root ignores chmod; see the simulated variant below")
def test_read_only_cache_dir_falls_back_to_a_private_cache(cache):
    cache.mkdir()
    cache.chmod(0o555)
    try:
        check_private_fallback(cache, cache)
    finally:
        cache.chmod(0o755)
    assert not list(cache.iterdir())


def test_unwritable_cache_dir_falls_back_to_a_private_cache(cache, monkeypatch):
    cache.mkdir()
    deny_writes_under(monkeypatch, cache)
    check_private_fallback(cache, cache)
    assert not list(cache.iterdir())


def test_read_only_cache_with_valid_libraries_is_used_as_is(cache, monkeypatch):
    lib, _ = _build.ensure_library("pendulum", GEN / "pendulum.c")
    deny_writes_under(monkeypatch, cache)
    with runtime_warnings() as caught:
        m = fresh()
        m.dynamics(X_PEND, U_PEND)
    assert m.backend == "c" and not caught and _build.cache_dir() == cache


def test_no_usable_cache_at_all_falls_back_to_casadi(cache, monkeypatch):
    cache.parent.mkdir(exist_ok=True)
    cache.write_text("not a directory\n")

    def no_temp(*args, **kwargs):
        raise PermissionError(13, "Permission denied", tempfile.gettempdir())

    monkeypatch.setattr(_build.tempfile, "mkdtemp", no_temp)
    with runtime_warnings() as caught:
        m = fresh()
        got = m.dynamics(X_PEND, U_PEND)
        fresh("compass_gait").load()
    assert m.backend == "casadi"
    assert len(caught) == 1 and "unusable" in caught[0] and "CasADi" in caught[0], caught
    np.testing.assert_allclose(got, reference("dynamics", X_PEND, U_PEND), rtol=1e-13, atol=1e-13)


def test_build_command_survives_a_broken_cache(tmp_path):
    (tmp_path / "cache").write_text("")
    # Every model is rebuilt into the private cache: unoptimised (the last -O wins), to keep
    # the suite fast; what is tested is the fallback, not the optimiser.
    fast_cc = tmp_path / "cc-O0"
    fast_cc.write_text('#!/bin/sh\nexec cc "$@" -O0\n')
    fast_cc.chmod(0o755)
    proc = run_python(
        "from generated.__main__ import main; raise SystemExit(main(['build']))",
        {"ILC_CACHE_DIR": str(tmp_path / "cache"), "CC": str(fast_cc)},
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("RuntimeWarning") == 1
    assert proc.stdout.count("c back end ready") == len(generated.MODEL_NAMES)


# -- 3. truncated libraries are rebuilt, not dlopen'ed -------------------------------------
@pytest.mark.parametrize("sidecar", ["old one-line digest", "forged current format"])
def test_truncated_library_with_matching_sidecar_is_rebuilt(tmp_path, monkeypatch, sidecar):
    cache = tmp_path / "cache"
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "source"))
    lib, key = _build.ensure_library("pendulum", GEN / "pendulum.c")
    good = lib.read_bytes()
    cache.mkdir()
    bad = good[: len(good) // 2]
    (cache / lib.name).write_bytes(bad)
    digest = hashlib.sha256(bad).hexdigest()
    meta = {
        "format": getattr(_build, "SIDECAR_FORMAT", "?"),
        "sha256": digest,
        "size": len(bad),
        "key": key,
    }
    text = digest if sidecar.startswith("old") else json.dumps(meta)
    (cache / (lib.name + ".sha256")).write_text(text + "\n")
    # A subprocess: dlopen of the truncated file would kill this process with SIGBUS.
    code = (
        "from generated import pendulum; "
        "print(pendulum.dynamics([0.3, 0.1], [0.2]).tolist(), pendulum.backend)"
    )
    proc = run_python(code, {"ILC_CACHE_DIR": str(cache)})
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.stderr}"
    values, backend = proc.stdout.rsplit(" ", 1)
    assert backend.strip() == "c"
    np.testing.assert_allclose(
        json.loads(values), reference("dynamics", X_PEND, U_PEND), rtol=1e-13
    )
    assert (cache / lib.name).read_bytes() == good and _build.is_valid(cache / lib.name, key)


def test_validity_checks(cache):
    lib, key = _build.ensure_library("pendulum", GEN / "pendulum.c")
    data = lib.read_bytes()
    assert _build.image_complete(data) and _build.is_valid(lib, key)
    assert not _build.is_valid(lib, "0" * 64)  # built for another key
    for broken in (b"", data[:4], data[:64], data[: len(data) // 2], data[:-1], b"MZ" + data[2:]):
        assert not _build.image_complete(broken)
    side = lib.with_name(lib.name + ".sha256")
    side.write_text(hashlib.sha256(data).hexdigest() + "\n")  # old format: cannot verify size
    assert not _build.is_valid(lib)


# -- 4. a shared cache is readable by everyone ---------------------------------------------
def test_library_and_sidecar_modes(cache):
    old = os.umask(0o077)  # even a strict umask gives a readable cache
    try:
        lib, _ = _build.ensure_library("pendulum", GEN / "pendulum.c")
    finally:
        os.umask(old)
    assert stat.S_IMODE(lib.stat().st_mode) == 0o755
    assert stat.S_IMODE(lib.with_name(lib.name + ".sha256").stat().st_mode) == 0o644


# -- 5. wrong lengths are errors, never batches ---------------------------------------------
@pytest.mark.parametrize(
    "call, message",
    [
        (
            lambda p, c: p.dynamics(X_PEND, [0, 0]),
            r"pendulum.dynamics: argument 'u' must have shape \(1,\) or \(N, 1\) .*got \(2,\)",
        ),
        (lambda p, c: p.dynamics(X_PEND, np.zeros(5)), r"argument 'u' must have shape \(1,\)"),
        (lambda p, c: p.dynamics(np.zeros(3), U_PEND), r"argument 'x' must .* \(2,\) or \(N, 2\)"),
        (lambda p, c: p.mass_matrix(np.zeros(3)), r"pendulum.mass_matrix: argument 'q' .*\(N, 1\)"),
        (
            lambda p, c: p.dynamics(np.zeros((3, 2)), np.zeros(2)),
            r"argument 'u' .* or \(3,\) to match",
        ),
        (lambda p, c: p.dynamics(np.zeros((3, 2)), np.zeros((2, 1))), "batched arguments disagree"),
        (lambda p, c: c.rk4_step(np.zeros((4, 4)), np.zeros(2), np.zeros(3)), r"argument 'h'"),
    ],
)
def test_wrong_length_is_an_error(models, call, message):
    with pytest.raises(ValueError, match=message):
        call(*models)


def test_legit_batches_still_work(models, rng):
    pend, _ = models
    xs = rng.normal(size=(3, 2))
    for us in (np.array([0.1, -0.2, 0.3]), np.array([[0.1], [-0.2], [0.3]])):
        out = pend.dynamics(xs, us)
        assert out.shape == (3, 2)
        for i in range(3):
            np.testing.assert_array_equal(out[i], pend.dynamics(xs[i], us[i]))
    for u in (0.25, [0.25], np.array(0.25)):  # one input broadcast against the batch
        np.testing.assert_array_equal(pend.dynamics(xs, u)[1], pend.dynamics(xs[1], [0.25]))
    assert pend.mass_matrix(np.zeros((4, 1))).shape == (4, 1, 1)


# -- 6. only real numbers are accepted -------------------------------------------------------
@pytest.mark.parametrize(
    "x, got",
    [
        (np.array([0.2, -0.4, -0.8, 2.1]) + 0j, "complex numbers"),
        ([0.2, None, -0.8, 2.1], "Python objects"),
        ([True, False, True, False], "booleans"),
        (np.ones(4, dtype=bool), "booleans"),
        (["0.2", "-0.4", "-0.8", "2.1"], "strings"),
        ("0.2", "strings"),
        ([[0.2, 0.1], [0.3]], "not a rectangular array"),
    ],
)
def test_non_real_inputs_are_refused(models, x, got):
    cg = models[1]
    with pytest.raises(ValueError, match=f"compass_gait.dynamics: argument 'x' .*{got}") as info:
        cg.dynamics(x, [0, 0])
    assert "\n" not in str(info.value)


def test_non_real_u_h_and_parameters_are_refused(models):
    cg = models[1]
    x = np.array([0.2, -0.4, -0.8, 2.1])
    with pytest.raises(ValueError, match="compass_gait.dynamics: argument 'u' .*booleans"):
        cg.dynamics(x, np.array([True, False]))
    with pytest.raises(ValueError, match="compass_gait.rk4_step: argument 'h' .*booleans"):
        cg.rk4_step(x, [0, 0], True)
    with pytest.raises(ValueError, match="compass_gait.rollout: argument 'x0' .*complex"):
        cg.rollout(x + 1j, [0, 0], 0.01, 3)
    with pytest.raises(ValueError, match="compass_gait.rollout: argument 'h' .*complex"):
        cg.rollout(x, [0, 0], 0.01j, 3)
    with pytest.raises(ValueError, match="compass_gait.rollout: argument 'u' .*Python objects"):
        cg.rollout(x, [None, 0], 0.01, 3)
    for bad in (True, np.complex128(5.0), 5 + 0j):
        with pytest.raises(ValueError, match="parameter m must be a real number"):
            cg.dynamics(x, [0, 0], m=bad)


def test_integer_inputs_are_converted(models):
    cg = models[1]
    x = np.array([0, 1, 0, -1])
    np.testing.assert_array_equal(cg.dynamics(x, [0, 1]), cg.dynamics(x.astype(float), [0.0, 1.0]))
    xu = np.array([[0, 1, 0, 1]], dtype=np.uint8)  # a batch of one, unsigned
    np.testing.assert_array_equal(cg.dynamics(xu, [0, 1])[0], cg.dynamics(xu[0] * 1.0, [0.0, 1.0]))
    np.testing.assert_array_equal(cg.rk4_step(x, [0, 1], 1), cg.rk4_step(x, [0, 1], 1.0))
    np.testing.assert_array_equal(
        cg.rollout(x, [0, 1], 0.01, 2), cg.rollout(x * 1.0, [0.0, 1.0], 0.01, 2)
    )
