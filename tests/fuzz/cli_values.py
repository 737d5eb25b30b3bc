"""The value classes the CLI fuzz draws from, and which of them a flag must refuse.

A flag's *kind* comes from its argparse action: its ``type`` converter (by name), its
``choices``, whether it stores a boolean, or whether it names a path (an output file, an
output folder or an input file). A *class* is a family of hostile words (``nan``,
``huge-int``, ``surrogate`` ...), each a Hypothesis strategy of command-line words. For each
kind and class, :func:`must_refuse` says whether every word of the class is bad input for
that kind (then the run must end with exit 2); otherwise the value may be valid, and the run
must only end cleanly (0, 1 or 2, no traceback).
"""

from __future__ import annotations

import argparse
import os

from hypothesis import strategies as st

NUMBER_KINDS = {
    "positive_int": "pos-int",
    "nonnegative_int": "nonneg-int",
    "int": "int",
    "finite_float": "float",
    "positive_float": "pos-float",
    "nonnegative_float": "nonneg-float",
    "tolerance": "tol",
    "float": "raw-float",
    "memory_size": "size",
    "duration": "duration",
}
# Converters of several numbers: the template puts the fuzzed number in one slot.
LIST_TEMPLATES = {
    "state_vector": "0.2,{x},0,0",
    "gain_list": "{x}",
    "_grid": "{x}",
    "param_assignment": "m={x}",
    "feedback_gains": "{x},1",
    "feedback_fade": "{x},2",
    "keep_spec": "last:{x}",
}
TEXT_TEMPLATES = {"vary": "m={x}:1"}  # untyped flags with a numeric slot, by dest
INPUT_PATHS = {"file", "reference"}  # dests of paths that are read
FOLDER_PATHS = {("plot_dir", None), ("out", "reproduce")}  # (dest, command or None)
OUTPUT_EXT = {"checkpoint": ".json", "animate": ".gif"}

_INT_KINDS = {"pos-int", "nonneg-int", "int"}
_FLOAT_KINDS = {"float", "pos-float", "nonneg-float", "raw-float"}

NUMERIC_CLASSES = (
    "empty",
    "non-finite",
    "huge-int",
    "extreme-float",
    "negative",
    "zero",
    "fraction",
    "wrong-type",
    "odd-number",
    "surrogate",
    "wrong-count",
    "missing-value",
)
CHOICE_CLASSES = ("empty", "non-finite", "wrong-case", "wrong-type", "surrogate", "missing-value")
PATH_CLASSES = (
    "empty",
    "user-file",
    "user-dir",
    "under-file",
    "unwritable",
    "symlink-loop",
    "new-folders",
    "surrogate",
    "unicode-text",
    "odd-extension",
    "missing-value",
)
BOOL_CLASSES = ("explicit-value",)


def _words(*fixed, extra=None):
    base = st.sampled_from(fixed)
    return base if extra is None else st.one_of(base, extra)


def _surrogate_text():
    raw = st.binary(min_size=1, max_size=3).map(lambda b: bytes(0x80 | c for c in b))
    return raw.map(lambda b: "x" + os.fsdecode(b))


NUMBER_WORDS = {
    "missing-value": st.just(""),
    "non-finite": _words("nan", "-inf", "1e400", "Infinity", "-nan", "9" * 400 + ".5"),
    "huge-int": _words(
        str(10**30), "99999999999999999999", extra=st.integers(2**63, 10**40).map(str)
    ),
    "extreme-float": _words(
        "1e300", "1e-300", "1.7e308", "5e-324", extra=st.floats(1e200, 1e308).map(repr)
    ),
    "negative": _words("-1", "-3", extra=st.integers(-(10**6), -1).map(str)),
    "zero": _words("0", "-0", "0.0"),
    "fraction": _words("1.5", "1e3", "2."),
    "wrong-type": _words("abc", "0x10", "True", "1/2", "None", "\u00fc", "\u221e", "\U0001f600"),
    "odd-number": _words("1_0", " 2 ", "+1", "\uff13", "\u0661\u0662"),
    "surrogate": _surrogate_text(),
}
WRONG_COUNT = {
    "state_vector": ("1,2,3", "1,2,3,4,5"),
    "gain_list": ("1,2,3,4,5,6,7",),
    "_grid": ("1:2:3:4", "0:1:0", "1,,2"),
    "param_assignment": ("m", "m=1=2", "=1"),
    "feedback_gains": ("1", "1,2,3"),
    "feedback_fade": ("1", "1,2,3"),
    "keep_spec": ("last:1:2", "last:"),
    "vary": ("m=1", "m=1:2:3"),
}


def kind_of(command: tuple, action: argparse.Action) -> str:
    """``bool``, ``choice``, ``path-in``, ``path-out``, ``path-folder``, a number kind of
    :data:`NUMBER_KINDS`, a list converter's name, or ``text``."""
    type_name = getattr(action.type, "__name__", "")
    if action.nargs == 0:
        return "bool"
    if action.choices is not None:
        return "choice"
    if action.dest in INPUT_PATHS:
        return "path-in"
    if type_name == "nonempty_path":
        folder = (action.dest, None) in FOLDER_PATHS or (action.dest, command[0]) in FOLDER_PATHS
        return "path-folder" if folder else "path-out"
    if type_name in NUMBER_KINDS:
        return NUMBER_KINDS[type_name]
    if type_name in LIST_TEMPLATES:
        return type_name
    if action.dest in TEXT_TEMPLATES:
        return action.dest
    return "text"


def classes_for(kind: str) -> tuple:
    """The value classes fuzzed for a flag of ``kind``."""
    if kind == "bool":
        return BOOL_CLASSES
    if kind == "choice":
        return CHOICE_CLASSES
    if kind.startswith("path-"):
        return PATH_CLASSES
    return NUMERIC_CLASSES


_ALWAYS = {"empty", "non-finite", "wrong-type", "surrogate", "missing-value"}


def _numeric_refuses(kind: str, cls: str) -> bool:
    if kind == "duration":  # seconds, or the word inf
        return cls in (_ALWAYS - {"non-finite"}) | {"wrong-count", "negative", "zero"}
    if cls in _ALWAYS | {"wrong-count"}:
        return True
    if kind in _INT_KINDS:
        if cls in {"extreme-float", "fraction"}:
            return True
        if cls == "negative":
            return kind != "int"
        return cls == "zero" and kind == "pos-int"
    if kind == "tol":
        return cls in {"huge-int", "extreme-float", "negative", "zero", "fraction"}
    if kind == "size":
        return cls in {"negative", "zero"}
    if kind == "pos-float":
        return cls in {"negative", "zero"}
    if kind == "nonneg-float":
        return cls == "negative"
    return False


def _list_refuses(kind: str, cls: str) -> bool:
    if cls in _ALWAYS:
        return True
    if kind == "keep_spec":
        return cls in {"negative", "zero", "fraction", "extreme-float", "wrong-count"}
    if kind == "feedback_fade":
        return cls in {"negative", "fraction", "extreme-float", "wrong-count"}
    if kind == "feedback_gains":
        return cls in {"negative", "wrong-count"}
    if kind in {"state_vector", "param_assignment", "vary"}:
        return cls == "wrong-count"
    return False


def _path_refuses(kind: str, cls: str) -> bool:
    if cls in {"empty", "user-file", "under-file", "unwritable", "symlink-loop", "missing-value"}:
        return True
    if kind == "path-in":
        return True  # none of the classes names a readable file of the right kind
    if kind == "path-out":
        return cls == "user-dir"
    return False


def must_refuse(kind: str, cls: str) -> bool:
    """Whether every value of class ``cls`` is bad input for a flag of ``kind`` (exit 2)."""
    if kind in {"bool", "choice", "text"}:
        return True  # no class holds a valid word of these
    if kind.startswith("path-"):
        return _path_refuses(kind, cls)
    if kind in LIST_TEMPLATES or kind in TEXT_TEMPLATES:
        return _list_refuses(kind, cls)
    return _numeric_refuses(kind, cls)


def path_words(cls: str, ext: str):
    """Strategy of path words of class ``cls`` (relative to the sandbox of
    :func:`test_cli_fuzz.make_sandbox`), ending in ``ext`` where it names a new file."""
    words = {
        "missing-value": st.just(""),
        "empty": _words("", " "),
        "user-file": _words("FILE"),
        "user-dir": _words("DIR", "DIR/"),
        "under-file": _words(f"FILE/x{ext}", f"FILE/sub/x{ext}"),
        "unwritable": _words(f"/proc/ilc-fuzz/x{ext}", f"/sys/kernel/ilc-fuzz{ext}"),
        "symlink-loop": _words("LOOP", f"LOOP/x{ext}"),
        "new-folders": _words(f"new/sub/x{ext}", f"new/x{ext}"),
        "surrogate": _surrogate_text().map(lambda t: t + ext),
        "unicode-text": _words(f"\u00fc\U0001f600{ext}", f"\u202ex{ext}"),
        "odd-extension": _words("x.xyz", "x", "x.parquet.png"),
    }
    return words[cls]


def value_words(kind: str, dest: str, cls: str, choices=None):
    """Strategy of words of class ``cls`` for a non-path flag of ``kind``."""
    if cls == "empty":
        return _words("", " ")
    if cls == "missing-value":
        return st.just("")
    if cls == "explicit-value":
        return _words("yes", "0")
    if cls == "wrong-case":
        return st.sampled_from(sorted(str(c) for c in choices)).map(lambda c: c.upper() + "_")
    template = LIST_TEMPLATES.get(kind) or TEXT_TEMPLATES.get(kind) or "{x}"
    if cls == "wrong-count":
        key = kind if kind in WRONG_COUNT else dest
        return st.sampled_from(WRONG_COUNT.get(key, ("1,2", "1 2")))
    return NUMBER_WORDS[cls].map(lambda x: template.format(x=x))
