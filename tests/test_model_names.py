"""No model is special: ``ilc/`` (outside the thesis studies) never names a shipped model.

What a walker learns by default, where it starts and how its inputs are labelled come from
its declaration (``symbolic/models/<name>.py``) through the manifest; the command line's
default model is :func:`generated.default_model`, and the linear plants of ``--plant`` are
those the models declare (:func:`ilc.learn.plants.registry`, e.g. section 4.7's pendulum).
A name test in the runtime would give a shipped walker what a robot the user brings cannot
get. ``ilc/experiments/`` (the thesis'
studies) may name the models it studies.

Checked: every string literal that is not a docstring (a name as a whole word, f-strings
included) and every identifier (names, attributes, arguments, definitions, imports).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from symbolic.models import MODEL_MODULES

ROOT = Path(__file__).resolve().parents[1]
ILC = ROOT / "ilc"
ALLOWED = (ILC / "experiments",)


def _sources():
    for path in sorted(ILC.rglob("*.py")):
        if not any(path.is_relative_to(a) for a in ALLOWED):
            yield path


def _docstrings(tree: ast.AST) -> set:
    """The ids of the docstring nodes (module, class and function docstrings)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def _identifiers(node: ast.AST):
    if isinstance(node, ast.Name):
        yield node.id
    elif isinstance(node, ast.Attribute):
        yield node.attr
    elif isinstance(node, ast.arg):
        yield node.arg
    elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        yield node.name
    elif isinstance(node, ast.alias):
        yield from node.name.split(".")
        if node.asname:
            yield node.asname
    elif isinstance(node, ast.ImportFrom) and node.module:
        yield from node.module.split(".")
    elif isinstance(node, ast.keyword) and node.arg:
        yield node.arg


def model_names_in(source: str) -> list:
    """``(line, model, how)`` for every use of a shipped model's name in ``source``."""
    tree = ast.parse(source)
    docs = _docstrings(tree)
    words = re.compile(r"(?<![A-Za-z0-9_])(" + "|".join(MODEL_MODULES) + r")(?![A-Za-z0-9_])")
    hits = []
    for node in ast.walk(tree):
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            hits += [(line, m, "string") for m in words.findall(node.value)]
        for name in _identifiers(node):
            if name in MODEL_MODULES:
                hits.append((line, name, "identifier"))
    return hits


@pytest.mark.parametrize("path", list(_sources()), ids=lambda p: str(p.relative_to(ROOT)))
def test_the_runtime_names_no_model(path):
    hits = model_names_in(path.read_text())
    where = [f"{path.relative_to(ROOT)}:{line}: {model} ({how})" for line, model, how in hits]
    assert not where, "the runtime names a model (declare the default instead):\n" + "\n".join(
        where
    )


def test_the_check_finds_names():
    """The check itself: literals, f-strings and identifiers count; docstrings do not."""
    source = '''"""Docstrings may say compass_gait."""
def f(model):
    """So may this: ``five_link``."""
    if model.name == "compass_gait":
        return f"{model.name} is not kneed_walker"
    return generated.pendulum
'''
    found = sorted((m, how) for _, m, how in model_names_in(source))
    assert found == [
        ("compass_gait", "string"),
        ("kneed_walker", "string"),
        ("pendulum", "identifier"),
    ]
    assert model_names_in("x = 'compass_gait_torso'") == [(1, "compass_gait_torso", "string")]
    assert model_names_in("my_pendulum_plant = 1") == []  # a word inside a longer name


def test_every_shipped_model_is_checked():
    import generated

    assert set(MODEL_MODULES) == set(generated.MODEL_NAMES)
    assert generated.default_model() in MODEL_MODULES
