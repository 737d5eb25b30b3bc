"""The package's shape: data flows one way, and modules stay small.

Layers, lowest first: ``generated`` (no ``ilc`` or ``symbolic``), then in ``ilc``:
errors -> core -> sim -> gait -> learn -> walker -> sweep -> plots -> experiments -> report ->
cli. The top-level ``benchmarks`` may import all of them; nothing in ``ilc`` imports it except
the thin ``ilc bench`` entry. A module
may import its own layer and the layers below it, never above; function-level imports count too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from conftest import ROOT

LAYERS = (
    "ilc.errors",
    "ilc.core",
    "ilc.sim",
    "ilc.gait",
    "ilc.learn",
    "ilc.walker",
    "ilc.sweep",
    "ilc.plots",
    "ilc.experiments",
    "ilc.report",
    "ilc.cli",
)
MAX_LINES = 400
MAX_TOP_LEVEL_MODULES = 8


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path):
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text())
    package = (
        _module_name(path) if path.name == "__init__.py" else _module_name(path).rpartition(".")[0]
    )
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            yield base, node.lineno
            for alias in node.names:  # `from ilc import plots` imports the module ilc.plots
                yield f"{base}.{alias.name}", node.lineno


def _layer(name: str):
    for rank, prefix in enumerate(LAYERS):
        if name == prefix or name.startswith(prefix + "."):
            return rank
    return None


def _runtime_modules():
    return sorted(p for p in (ROOT / "ilc").rglob("*.py") if "__pycache__" not in p.parts)


@pytest.mark.parametrize("path", _runtime_modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_nothing_in_ilc_imports_upward(path):
    own = _layer(_module_name(path))
    if own is None:  # ilc/__init__ and ilc/__main__ (the entry point) sit outside the layers
        return
    for name, line in _imports(path):
        target = _layer(name)
        if target is not None:
            assert target <= own, (
                f"{path.relative_to(ROOT)}:{line} imports {name}, a layer above {LAYERS[own]}"
            )


def test_generated_imports_neither_ilc_nor_symbolic():
    for path in (ROOT / "generated").glob("*.py"):
        for name, line in _imports(path):
            top = name.split(".")[0]
            assert top not in ("ilc", "symbolic"), f"{path.name}:{line} imports {name}"


def test_symbolic_does_not_import_the_runtime():
    for path in (ROOT / "symbolic").rglob("*.py"):
        for name, line in _imports(path):
            assert name.split(".")[0] != "ilc", f"{path.relative_to(ROOT)}:{line} imports {name}"


def test_hand_written_modules_stay_small():
    big = []
    for folder in ("ilc", "generated", "symbolic", "benchmarks"):
        for path in (ROOT / folder).rglob("*.py"):
            n = len(path.read_text().splitlines())
            if n > MAX_LINES:
                big.append(f"{path.relative_to(ROOT)} ({n} lines)")
    assert not big, "modules over 400 lines: " + ", ".join(big)


def test_the_top_of_ilc_holds_few_modules():
    top = sorted(p.name for p in (ROOT / "ilc").glob("*.py"))
    assert len(top) <= MAX_TOP_LEVEL_MODULES, top


def test_only_the_bench_entry_imports_the_benchmarks():
    """Benchmarks are not runtime: ``ilc`` reaches them only through ``ilc bench``."""
    for path in _runtime_modules():
        if path.relative_to(ROOT).parts[:2] == ("ilc", "cli"):
            continue
        for name, line in _imports(path):
            assert name.split(".")[0] != "benchmarks", (
                f"{path.relative_to(ROOT)}:{line} imports {name}"
            )
