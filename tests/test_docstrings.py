"""Every public module, class, function and method has a docstring, and no docstring documents
a parameter its signature does not have (in the style of python-control's
``docstrings_test.py``).

Checked: the packages ``ilc``, ``symbolic`` and ``benchmarks`` and the modules
``generated/*.py``, each imported (``__main__`` modules are entry points and never imported).
An object is checked where it is defined (its ``__module__``), not where it is re-exported.

* Public: a name without a leading underscore. Every public function, class, method and
  property needs a docstring; a method that overrides a documented one inherits its
  docstring (:func:`inspect.getdoc`), a class does not (nor counts the ``Name(field, ...)``
  line that ``dataclass`` writes for a class without one). Every module whose own name is
  public needs one too, and so does every package (its ``__init__``).
* Stale parameters: where an object's own docstring has a NumPy ``Parameters`` (or ``Other
  Parameters``) section, every name it documents must be a parameter of its signature (for
  a class, of :func:`inspect.signature` of the class). A signature with ``**kwargs`` may
  document more names.

Run ``python tests/test_docstrings.py ilc/core ilc/plots`` to list the offenders of some
folders or files only.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import re
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("ilc", "generated", "symbolic", "benchmarks")
SECTIONS = ("Parameters", "Other Parameters")
_HEADER = re.compile(r"^-{3,}\s*$")
_NAME = re.compile(r"^\*{0,2}[A-Za-z_][A-Za-z0-9_]*$")


def module_paths(*paths: str) -> list[Path]:
    """The module files under ``paths`` (folders or files, relative to the repository).

    ``generated`` counts its top-level modules only; ``__main__`` modules are left out.
    """
    found = []
    for given in paths or FOLDERS:
        path = ROOT / given
        if path.is_file():
            files = [path]
        elif path.resolve() == (ROOT / "generated").resolve():
            files = sorted(path.glob("*.py"))
        else:
            files = sorted(path.rglob("*.py"))
        found += [f for f in files if f.name != "__main__.py" and "__pycache__" not in f.parts]
    return found


def module_name(path: Path) -> str:
    """The dotted name of the module file ``path``."""
    parts = list(path.resolve().relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _public(name: str) -> bool:
    return not name.startswith("_")


def documented_parameters(doc: str | None) -> list[str]:
    """The names a NumPy docstring's ``Parameters``/``Other Parameters`` sections document.

    ``a, b : float`` documents ``a`` and ``b``; ``*args`` documents ``args``.
    """
    if not doc:
        return []
    lines = inspect.cleandoc(doc).splitlines()
    names, inside = [], False
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if _HEADER.match(nxt) and line.strip():  # a section header: its underline follows
            inside = line.strip() in SECTIONS
            continue
        if not inside or _HEADER.match(line) or not line or line[0].isspace():
            continue
        for token in line.split(":", 1)[0].split(","):
            token = token.strip()
            if _NAME.match(token):
                names.append(token.lstrip("*"))
    return names


def stale_parameters(obj, doc: str | None) -> list[str]:
    """The names ``doc`` documents that ``obj``'s signature does not have."""
    documented = documented_parameters(doc)
    if not documented:
        return []
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):  # no signature to compare with (a builtin, say)
        return []
    params = signature.parameters.values()
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        return []
    have = {p.name for p in params}
    return [name for name in documented if name not in have]


def _function(obj):
    """``obj`` as a plain function (through decorators such as ``functools.cache``)."""
    obj = inspect.unwrap(obj) if hasattr(obj, "__wrapped__") else obj
    return obj if inspect.isfunction(obj) else None


def _check(where: str, obj, doc_obj, out: list[str]) -> None:
    """Add ``where``'s offences to ``out``: no docstring, or stale parameters."""
    if not inspect.getdoc(doc_obj):
        out.append(f"{where}: no docstring")
        return
    stale = stale_parameters(obj, getattr(doc_obj, "__doc__", None))
    if stale:
        out.append(f"{where}: documents parameters not in its signature: {', '.join(stale)}")


def _class_members(cls, where: str, out: list[str]) -> None:
    """Check the public methods and properties ``cls`` defines itself."""
    for name, raw in vars(cls).items():
        if not _public(name):
            continue
        if isinstance(raw, functools.cached_property):
            raw = property(raw.func, doc=raw.__doc__)
        if isinstance(raw, property):
            if not inspect.getdoc(getattr(cls, name, raw)) and not raw.__doc__:
                out.append(f"{where}.{name}: no docstring")
            continue
        if isinstance(raw, (staticmethod, classmethod)):
            raw = raw.__func__
        func = _function(raw)
        if func is not None:
            _check(f"{where}.{name}", func, getattr(cls, name), out)
        elif inspect.isclass(raw) and raw.__qualname__.startswith(cls.__qualname__ + "."):
            _check_class(raw, f"{where}.{name}", out)


def own_class_doc(cls) -> str | None:
    """The docstring ``cls`` itself has: not a base class's, not the one ``dataclass`` or
    ``namedtuple`` write (``Name(field, ...)``) for a class without one."""
    doc = vars(cls).get("__doc__")
    if not doc or not doc.strip():
        return None
    if "\n" not in doc.strip() and doc.startswith(f"{cls.__name__}("):
        return None
    return doc


def _check_class(cls, where: str, out: list[str]) -> None:
    """Check the class ``cls`` (its own docstring, stale parameters) and its members."""
    doc = own_class_doc(cls)
    if doc is None:
        out.append(f"{where}: no docstring")
    else:
        stale = stale_parameters(cls, doc)
        if stale:
            out.append(f"{where}: documents parameters not in its signature: {', '.join(stale)}")
    _class_members(cls, where, out)


def module_offenders(module: ModuleType, path: Path) -> list[str]:
    """Every offence of the module ``module`` (defined in ``path``)."""
    rel = path.resolve().relative_to(ROOT)
    out = []
    if (path.name == "__init__.py" or _public(path.stem)) and not inspect.getdoc(module):
        out.append(f"{rel}: no module docstring")
    for name, obj in vars(module).items():
        if not _public(name) or getattr(obj, "__module__", None) != module.__name__:
            continue
        where = f"{rel}::{name}"
        if inspect.isclass(obj):
            _check_class(obj, where, out)
        elif _function(obj) is not None:
            _check(where, _function(obj), obj, out)
    return out


def offenders(*paths: str) -> list[str]:
    """Every offence under ``paths`` (folders or files; default: every checked folder)."""
    out = []
    for path in module_paths(*paths):
        name = module_name(path)
        try:
            module = importlib.import_module(name)
        except Exception as exc:  # an unimportable module is an offence too, not a crash
            out.append(f"{path.relative_to(ROOT)}: cannot be imported ({exc!r})")
            continue
        out += module_offenders(module, path)
    return out


@pytest.mark.parametrize("folder", FOLDERS)
def test_every_public_object_has_a_docstring_without_stale_parameters(folder):
    found = offenders(folder)
    assert not found, f"{len(found)} docstring offences in {folder}/:\n" + "\n".join(found)


def test_the_parameter_reader_reads_numpy_sections():
    doc = """Summary.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Two arrays. A line at this depth: not a name.
    *args
        More.
    flag
        No type.
    loose: int
        Not NumPy's spacing, still read.

    Returns
    -------
    z : float
        Not a parameter.
    """
    assert documented_parameters(doc) == ["x", "y", "args", "flag", "loose"]

    def f(x, y, *args, loose=0):
        pass

    def g(x, y, **kwargs):
        pass

    assert stale_parameters(f, doc) == ["flag"]
    assert stale_parameters(g, doc) == []  # **kwargs may take any documented name


def test_a_class_needs_its_own_docstring():
    import dataclasses

    @dataclasses.dataclass
    class Bare:
        a: int

    class Documented:
        """Documented."""

    class Child(Documented):
        pass

    assert own_class_doc(Bare) is None and own_class_doc(Child) is None
    assert own_class_doc(Documented) == "Documented."


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    listed = offenders(*sys.argv[1:])
    print("\n".join(listed) or "no offences")
    print(f"{len(listed)} offences", file=sys.stderr)
    sys.exit(1 if listed else 0)
