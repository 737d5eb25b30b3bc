"""Golden test: regenerating from the SymPy models reproduces the committed files byte for byte."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import shared_runs
from conftest import MODELS, ROOT

import generated
from symbolic.codegen import model_source_hash

GEN = Path(generated.__file__).resolve().parent


def test_manifest_records_current_model_sources():
    """Cheap staleness check: a model edited without `make regenerate` fails here."""
    entries = generated.manifest()["models"]
    assert sorted(entries) == sorted(MODELS)
    for name, entry in entries.items():
        assert entry["model_source_sha256"] == model_source_hash(name), (
            f"{name}: run `make regenerate`"
        )


@pytest.fixture(scope="session")
def regenerated(tmp_path_factory):
    """``python -m symbolic regenerate`` into a fresh folder, once per session (shared by
    the xdist workers, ``tests/shared_runs.py``)."""

    def compute(folder):
        # A different hash seed guards against set/dict ordering leaking into the output.
        env = dict(os.environ, PYTHONHASHSEED="4242")
        proc = subprocess.run(
            [sys.executable, "-m", "symbolic", "regenerate", "--out", str(folder / "out")],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert proc.returncode == 0, proc.stderr

    return shared_runs.computed_once(tmp_path_factory, "regenerated", compute) / "out"


def test_regeneration_is_byte_identical(regenerated):
    committed = sorted(
        p.name
        for p in GEN.iterdir()
        if p.suffix in (".c", ".casadi", ".json", ".pyi") and not p.name.startswith("_")
    )
    fresh = sorted(p.name for p in regenerated.iterdir())
    assert fresh == committed
    for name in fresh:
        assert (regenerated / name).read_bytes() == (GEN / name).read_bytes(), (
            f"generated/{name} is stale"
        )


def test_stubs_are_in_step_with_the_manifest():
    """Cheap golden check of the typed stubs against the committed manifest."""
    from symbolic import stubs

    rendered = stubs.render_all(generated.manifest())
    assert sorted(rendered) == sorted(p.name for p in GEN.glob("*.pyi"))
    for name, text in rendered.items():
        assert (GEN / name).read_text() == text, f"generated/{name} is stale: run `make regenerate`"


def test_stubs_describe_signatures_that_the_runtime_accepts():
    """Every stub function exists on the model, with its array arguments in order."""
    import ast

    for name in generated.MODEL_NAMES:
        model = generated.get(name)
        tree = ast.parse((GEN / f"{name}.pyi").read_text())
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and node.name in model.function_names:
                arrays = [a.arg for a in node.args.args]
                assert arrays == getattr(model, node.name).arg_names, (name, node.name)
                assert [a.arg for a in node.args.kwonlyargs] == [p.name for p in model.parameters]


def test_manifest_content(regenerated):
    manifest = json.loads((regenerated / "manifest.json").read_text())
    cg = manifest["models"]["compass_gait"]
    assert [p["name"] for p in cg["parameters"]] == ["m", "m_h", "a", "b", "g", "slope"]
    assert [p["default"] for p in cg["parameters"]] == [
        5.0,
        10.0,
        0.5,
        0.5,
        9.81,
        0.0,
    ]  # Table 3-1, g = 9.81
    assert cg["sympy_version"] and cg["casadi_version"]
    required = {
        "dynamics",
        "dynamics_jac_x",
        "dynamics_jac_u",
        "mass_matrix",
        "coriolis",
        "gravity",
        "energy",
        "impact",
        "reset_matrix",
        "guard",
        "linearize",
        "rk4_step",
    }
    assert required <= set(cg["functions"])
    assert cg["functions"]["dynamics"]["inputs"][0] == {"name": "x", "shape": [4, 1]}
    assert cg["functions"]["energy"]["outputs"][1]["name"] == "potential"


def test_regenerating_one_model_keeps_the_others_in_the_manifest(tmp_path):
    from symbolic.codegen import regenerate

    for f in GEN.iterdir():
        if f.suffix in (".c", ".casadi", ".json") and not f.name.startswith("_"):
            (tmp_path / f.name).write_bytes(f.read_bytes())
    regenerate(tmp_path, ["pendulum"], log=lambda s: None)
    assert (tmp_path / "manifest.json").read_bytes() == (GEN / "manifest.json").read_bytes()
