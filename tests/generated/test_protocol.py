"""The WalkerModel Protocol: every generated model and every typed stub satisfies it."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

import generated
from generated.protocol import LearnDefaults, WalkerModel

GEN = Path(generated.__file__).resolve().parent


def protocol_members() -> set:
    """The members the Protocol declares (annotations, methods and properties)."""
    members = set(getattr(WalkerModel, "__annotations__", {}))
    for name, value in vars(WalkerModel).items():
        if not name.startswith("_") and (inspect.isfunction(value) or isinstance(value, property)):
            members.add(name)
    return members


def stub_names(path: Path) -> set:
    """What a ``.pyi`` stub declares at module level (annotated names and functions)."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.add(node.name)
    return out


def test_the_protocol_names_what_the_runtime_uses():
    members = protocol_members()
    for name in ("name", "coordinates", "state_names", "input_names", "parameters", "n_q"):
        assert name in members
    for name in ("n_x", "n_u", "defaults", "params", "param_vector", "dynamics", "energy"):
        assert name in members
    assert {"walk_segment", "walk_phase", "default_state", "learning"} <= members


@pytest.mark.parametrize("name", generated.MODEL_NAMES)
def test_every_generated_model_is_a_walker_model(name):
    model = generated.get(name)
    assert isinstance(model, WalkerModel)
    assert isinstance(model.learning, LearnDefaults)
    assert len(model.learning.input_labels) == model.n_u


@pytest.mark.parametrize("name", generated.MODEL_NAMES)
def test_every_stub_declares_every_member(name):
    missing = protocol_members() - stub_names(GEN / f"{name}.pyi")
    assert not missing, f"{name}.pyi lacks {sorted(missing)}"


def test_something_else_is_not_a_walker_model():
    assert not isinstance(object(), WalkerModel)


def test_generated_imports_neither_ilc_nor_symbolic():
    """The protocol module stands alone (generated must not import ilc or symbolic)."""
    tree = ast.parse((GEN / "protocol.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            assert node.module.split(".")[0] not in ("ilc", "symbolic"), node.module
        if isinstance(node, ast.Import):
            for alias in node.names:
                assert alias.name.split(".")[0] not in ("ilc", "symbolic"), alias.name


def test_declared_defaults_reach_the_model():
    """What symbolic declares is what the loaded model says (the manifest carries it)."""
    from symbolic.models import DEFAULT_MODEL, load

    assert generated.default_model() == DEFAULT_MODEL
    for name in generated.MODEL_NAMES:
        mech = load(name)
        model = generated.get(name)
        if mech.walking is None:
            assert model.learning == LearnDefaults(input_labels=model.input_names)
            continue
        declared = mech.walking.learning
        got = model.learning
        assert got.reference == declared.reference and got.law == declared.law
        assert got.feedback == declared.feedback
        assert (got.period, got.step_length) == (declared.period, declared.step_length)
        assert got.continuation_slope_deg == declared.continuation_slope_deg
        assert got.input_labels == (declared.input_labels or model.input_names)
        flags = ("pd_reference", "thesis_gains", "impulse_learning")
        assert all(getattr(got, f) == getattr(declared, f) for f in flags)
        assert model.default_state == tuple(mech.walking.initial_state)


def test_a_missing_learning_entry_gives_the_generic_defaults():
    defaults = LearnDefaults.from_manifest(None, ("u1", "u2"))
    assert defaults.reference == "optimised" and defaults.feedback == "lqr"
    assert defaults.input_labels == ("u1", "u2") and defaults.continuation_slope_deg == 0.0
    assert not (defaults.pd_reference or defaults.thesis_gains or defaults.impulse_learning)
    assert defaults.known_gait == ()


def test_declared_plants_and_gaits_reach_the_model():
    """A model's linear plant and its known gait are what symbolic declares."""
    from generated.protocol import LinearPlant
    from symbolic.models import load

    assert "plant" in protocol_members()
    for name in generated.MODEL_NAMES:
        mech, model = load(name), generated.get(name)
        if mech.walking is not None:
            assert model.learning.known_gait == tuple(sorted(mech.walking.learning.known_gait))
        if mech.plant is None:
            assert model.plant is None
            continue
        got, declared = model.plant, mech.plant
        assert isinstance(got, LinearPlant)
        assert (got.name, got.summary, got.sample_time) == (
            declared.name,
            declared.summary,
            declared.sample_time,
        )
        assert (got.samples, got.cyclic_samples, got.reference, got.gain_example) == (
            declared.samples,
            declared.cyclic_samples,
            declared.reference,
            declared.gain_example,
        )
        assert [(c.name, c.text, c.input_matrix) for c in got.conventions] == [
            (c.name, c.text, c.input_matrix) for c in declared.conventions
        ]
        assert got.convention(got.convention_names[0]) == got.conventions[0]
    with pytest.raises(KeyError):
        generated.get("pendulum").plant.convention("none")
    assert LinearPlant.from_manifest(None) is None
