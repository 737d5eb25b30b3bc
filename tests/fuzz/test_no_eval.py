"""Nothing in the runtime (``ilc/``, ``generated/``) executes text from a data file.

JSON, Parquet and URDF are parsed, never evaluated. An AST scan finds every call that runs
code or unpickles: ``eval``, ``exec``, ``compile``, ``__import__``, ``pickle``/``marshal``/
``shelve``/``dill`` loads, ``yaml.load``, ``np.load(allow_pickle=True)``, dynamic imports
(``importlib.import_module``, ``runpy``, ``exec_module``, ``spec_from_file_location``),
and native-code loading (``ctypes.CDLL``). A call whose argument is a literal (``eval("1")``)
is harmless and passes; every other one must be in :data:`ALLOWED` with the reason it cannot
run text from a data file, and every entry of :data:`ALLOWED` must still be needed.

User model files *are* code: a future ``ilc model build`` runs them like an import. That is
allowed in ``symbolic/`` only, which is why ``symbolic/`` is not scanned for it here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCANNED = ("ilc", "generated")

# Builtins, called by their bare name -> what they do.
BUILTINS = {
    "eval": "evaluates text",
    "exec": "executes text",
    "compile": "compiles text",
    "__import__": "imports by name",
}
# Calls by their last name, bare or as an attribute -> what they do.
CODE_CALLS = {
    "import_module": "imports by name",
    "run_path": "runs a file",
    "run_module": "runs a module",
    "exec_module": "runs a module",
    "spec_from_file_location": "imports a file",
    "load_module": "imports a module",
    "CDLL": "loads native code",
    "LoadLibrary": "loads native code",
    "unsafe_load": "yaml that builds objects",
    "full_load": "yaml that builds objects",
}
# Module-qualified calls that unpickle or build objects.
QUALIFIED = {
    ("pickle", "load"),
    ("pickle", "loads"),
    ("pickle", "Unpickler"),
    ("cloudpickle", "load"),
    ("cloudpickle", "loads"),
    ("dill", "load"),
    ("dill", "loads"),
    ("marshal", "load"),
    ("marshal", "loads"),
    ("shelve", "open"),
    ("yaml", "load"),
    ("jsonpickle", "decode"),
}

# (file, call) -> why it cannot run text from a data file.
ALLOWED = {
    ("ilc/sweep/executors.py", "pickle.loads"): (
        "a worker unpickles the point function the parent pickled a moment before "
        "(function_blob), to report a function it cannot import; never a file's bytes"
    ),
    ("ilc/cli/commands/__init__.py", "import_module"): (
        "imports the command modules of its own package, found by pkgutil"
    ),
    ("ilc/experiments/registry.py", "import_module"): (
        "imports the experiment modules of its own package, and runs an experiment by a "
        "registered name or a module the Python caller names; the CLI's names are argparse "
        "choices, never text read from a file"
    ),
    ("generated/_backends.py", "CDLL"): (
        "loads the model library this program compiled from the repository's generated C "
        "into its own cache (named by the sources' digest); the library cache tests hold "
        "tampering"
    ),
}


def _call_name(node: ast.Call) -> str:
    func = node.func
    if isinstance(func, ast.Name):
        return func.id if func.id in BUILTINS or func.id in CODE_CALLS else ""
    if isinstance(func, ast.Attribute):
        base = func.value
        if isinstance(base, ast.Name) and (base.id, func.attr) in QUALIFIED:
            return f"{base.id}.{func.attr}"
        return func.attr if func.attr in CODE_CALLS or func.attr == "load" else ""
    return ""


def _literal(node: ast.Call) -> bool:
    """The call's arguments are all literals (a constant string cannot come from a file)."""
    args = list(node.args) + [k.value for k in node.keywords]
    return bool(args) and all(isinstance(a, ast.Constant) for a in args)


def _pickling_np_load(node: ast.Call) -> bool:
    return _call_name(node) == "load" and any(
        k.arg == "allow_pickle" and not (isinstance(k.value, ast.Constant) and not k.value.value)
        for k in node.keywords
    )


def findings(path: Path) -> list:
    """``[(call, line)]`` of the code-running calls of one file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        name = _call_name(node)
        risky = name in BUILTINS or name in CODE_CALLS or "." in name or _pickling_np_load(node)
        if risky and not _literal(node):
            found.append(("np.load(allow_pickle)" if name == "load" else name, node.lineno))
    return found


def scan() -> dict:
    """``{(file, call): [lines]}`` over the scanned folders."""
    out: dict = {}
    for folder in SCANNED:
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            for name, line in findings(path):
                out.setdefault((rel, name), []).append(line)
    return out


def test_the_runtime_evaluates_no_data_file():
    unexplained = {k: v for k, v in scan().items() if k not in ALLOWED}
    listing = "\n".join(f"  {f}:{lines} {call}" for (f, call), lines in unexplained.items())
    assert not unexplained, f"code-running calls without a reason in ALLOWED:\n{listing}"


def test_every_allowed_call_is_still_there():
    stale = sorted(set(ALLOWED) - set(scan()))
    assert not stale, f"ALLOWED lists calls the code no longer makes: {stale}"


@pytest.mark.parametrize(
    "source, expected",
    [
        ("eval(text)", ["eval"]),
        ("eval('1 + 1')", []),
        ("exec(open(p).read())", ["exec"]),
        ("import pickle\npickle.loads(blob)", ["pickle.loads"]),
        ("import numpy as np\nnp.load(p, allow_pickle=True)", ["np.load(allow_pickle)"]),
        ("import numpy as np\nnp.load(p)", []),
        ("import numpy as np\nnp.load(p, allow_pickle=False)", []),
        ("import yaml\nyaml.load(fh)", ["yaml.load"]),
        ("import importlib\nimportlib.import_module(name)", ["import_module"]),
        ("import json\njson.loads(text)", []),
        ("import re\nre.compile(pattern)", []),
        ("compile(source, 'f', 'exec')", ["compile"]),
        ("spec.loader.exec_module(module)", ["exec_module"]),
    ],
)
def test_the_scan_sees_what_it_looks_for(tmp_path, source, expected):
    path = tmp_path / "probe.py"
    path.write_text(source + "\n")
    assert [name for name, _ in findings(path)] == expected
