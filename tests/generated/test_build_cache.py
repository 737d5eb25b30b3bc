"""The compiled-library cache: on-demand builds, corruption, staleness, races, no compiler."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_python

import generated
from generated import _build
from generated._model import Model, StaleGeneratedCode
from ilc.sim.hybrid import walk

GEN = Path(generated.__file__).resolve().parent


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ILC_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def fresh(name="pendulum"):
    return Model(name, generated.manifest()["models"][name], GEN)


def test_builds_on_demand_into_the_cache(cache):
    assert not cache.exists()
    m = fresh()
    assert m.backend is None  # nothing loaded before the first call
    m.dynamics([0.3, 0.0], [0.0])
    assert m.backend == "c"
    libs = list(cache.glob("pendulum-*.so"))
    assert len(libs) == 1 and _build.is_valid(libs[0])


def test_corrupt_library_is_rebuilt(cache):
    lib, _ = _build.ensure_library("pendulum", GEN / "pendulum.c")
    good = lib.read_bytes()
    lib.write_bytes(good[: len(good) // 2])  # truncated, e.g. by a crash mid-copy
    assert not _build.is_valid(lib)
    m = fresh()
    np.testing.assert_array_equal(
        m.dynamics([0.3, 0.0], [0.0]), generated.pendulum.dynamics([0.3, 0.0], [0.0])
    )
    assert _build.is_valid(lib) and lib.read_bytes() == good


def test_stale_library_with_wrong_key_is_rebuilt(cache):
    """A library file that is self-consistent but was built from other source is replaced."""
    lib, _ = _build.ensure_library("pendulum", GEN / "pendulum.c")
    other, _ = _build.ensure_library("compass_gait", GEN / "compass_gait.c")
    shutil.copy(other, lib)
    shutil.copy(other.with_name(other.name + ".sha256"), lib.with_name(lib.name + ".sha256"))
    assert _build.is_valid(lib)  # the digest check alone cannot tell
    m = fresh()
    assert m.dynamics([0.3, 0.0], [0.0]).shape == (2,)
    assert m.backend == "c"


def test_concurrent_builds_are_safe(cache):
    code = (
        "from pathlib import Path; from generated import _build; "
        "lib, _ = _build.ensure_library('pendulum', Path('generated/pendulum.c')); print(lib)"
    )
    procs = [
        subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE, text=True)
        for _ in range(4)
    ]
    outs = [p.communicate(timeout=300)[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert len(set(outs)) == 1 and _build.is_valid(Path(outs[0]))
    assert not list(cache.glob("*.tmp"))


def test_stale_generated_source_is_refused(cache, tmp_path):
    entry = dict(generated.manifest()["models"]["pendulum"])
    entry["c_sha256"] = "0" * 64
    m = Model("pendulum", entry, GEN)
    with pytest.raises(StaleGeneratedCode, match="does not match manifest.json"):
        m.dynamics([0.3, 0.0], [0.0])


def test_failing_compiler_is_a_clear_build_error(cache, monkeypatch):
    monkeypatch.setenv("CC", "false")
    with pytest.raises(generated.BuildError, match="compiling pendulum.c failed"):
        _build.ensure_library("pendulum", GEN / "pendulum.c")


@pytest.mark.parametrize("cc", ["false", "true"])  # fails; "succeeds" without writing a library
def test_failing_compiler_falls_back_to_casadi_with_one_warning(cache, monkeypatch, cc):
    monkeypatch.setenv("CC", cc)
    monkeypatch.setattr(_build, "_warned", set(), raising=False)
    m, x, u = fresh(), np.array([0.3, 0.1]), np.array([0.2])
    with pytest.warns(RuntimeWarning) as caught:
        got = m.dynamics(x, u)
        fresh("compass_gait").load()  # a second model does not warn again
    assert m.backend == "casadi"
    caught = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(caught) == 1 and "compiling pendulum.c failed" in caught[0] and "CasADi" in caught[0]
    np.testing.assert_allclose(got, generated.pendulum.dynamics(x, u), rtol=1e-13, atol=1e-13)


def test_without_compiler_falls_back_to_casadi_with_one_warning(tmp_path):
    code = """
import json, warnings
import numpy as np
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from generated import compass_gait as cg
    x = np.array([0.2, -0.4, -0.8, 2.1])
    xs = np.random.default_rng(0).normal(size=(5, 4))
    out = {
        "backend": None,
        "dynamics": cg.dynamics(x, [0.1, -0.2], slope=-0.05).tolist(),
        "batch": cg.dynamics(xs, [0.1, -0.2]).tolist(),
        "mass": cg.mass_matrix(x[:2]).tolist(),
        "energy": list(cg.energy(x)),
        "impact": cg.impact(np.array([-0.2, 0.4, -0.8, 2.1])).tolist(),
        "rollout": cg.rollout(x, [0.0, 0.0], 1e-3, 20).tolist(),
        "A": cg.linearize()[0].tolist(),
    }
    from ilc.sim.hybrid import walk
    out["walk"] = walk(cg, x, 3, params={"slope": -0.05}).post_impact_states().tolist()
    out["backend"] = cg.backend
out["warnings"] = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
print(json.dumps(out))
"""
    env = {"CC": "/nonexistent/cc", "ILC_CACHE_DIR": str(tmp_path / "cache")}
    proc = run_python(code, env)
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["backend"] == "casadi"
    assert len(got["warnings"]) == 1 and "no C compiler found" in got["warnings"][0]
    assert not (tmp_path / "cache").exists() or not list((tmp_path / "cache").glob("*.so"))
    cg = generated.compass_gait
    x = np.array([0.2, -0.4, -0.8, 2.1])
    xs = np.random.default_rng(0).normal(size=(5, 4))
    expected = {
        "dynamics": cg.dynamics(x, [0.1, -0.2], slope=-0.05),
        "batch": cg.dynamics(xs, [0.1, -0.2]),
        "mass": cg.mass_matrix(x[:2]),
        "energy": cg.energy(x),
        "impact": cg.impact(np.array([-0.2, 0.4, -0.8, 2.1])),
        "rollout": cg.rollout(x, [0.0, 0.0], 1e-3, 20),
        "A": cg.linearize()[0],
        "walk": walk(cg, x, 3, params={"slope": -0.05}).post_impact_states(),
    }
    for key, value in expected.items():
        tol = 1e-10 if key == "walk" else 1e-13  # three steps amplify rounding differences
        np.testing.assert_allclose(
            np.array(got[key]), np.array(value), rtol=tol, atol=tol, err_msg=key
        )
