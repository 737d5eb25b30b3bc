"""Every numeric argument type of the command line turns any word into a value or an
``ArgumentTypeError`` (argparse's one line, exit 2): overflow, NaN, inf, huge, negative,
non-ASCII digits and garbage never escape as another exception, and what is accepted is
usable (finite floats, counts an index or ``deque(maxlen=)`` can hold)."""

from __future__ import annotations

import argparse
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ilc.cli import argnumbers
from ilc.cli.main import main

TYPES = [
    argnumbers.memory_size,
    argnumbers.keep_spec,
    argnumbers.positive_int,
    argnumbers.nonnegative_int,
    argnumbers.finite_float,
    argnumbers.nonnegative_float,
    argnumbers.positive_float,
    argnumbers.tolerance,
    argnumbers.state_vector,
    argnumbers.param_assignment,
    argnumbers.gain_list,
    argnumbers.feedback_gains,
    argnumbers.feedback_fade,
]

HOSTILE = [
    "",
    " ",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "1e-400",
    "0",
    "-0",
    "-1",
    "99999999999999999999",
    "9" * 5000,
    "1" + "0" * 400,
    "²",
    "٣",
    "1_000",
    "0x10",
    "+5",
    "1,2",
    "1,,2",
    ",",
    "a=1e400",
    "m=nan",
    "=1",
    "last:99999999999999999999",
    "last:-1",
    "last:²",
    "last:",
    "5,1e400",
    "1e400,1",
    "3,-1",
    "1e30",
    "1e400G",
    "4G",
    "512MiB",
    "\x00",
    "é",
    "1e9999999999",
]


def _check(kind, word: str) -> None:
    """``kind(word)`` is a usable value or an ArgumentTypeError, nothing else."""
    try:
        value = kind(word)
    except argparse.ArgumentTypeError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    for v in value if isinstance(value, (list, tuple)) else [value]:
        if isinstance(v, float):
            assert math.isfinite(v), (kind.__name__, word, value)
        elif isinstance(v, int):
            assert 0 <= v <= argnumbers.MAX_COUNT or kind is argnumbers.memory_size
            assert v <= 2**63, (kind.__name__, word, value)


@pytest.mark.parametrize("kind", TYPES, ids=lambda k: k.__name__)
def test_numeric_types_refuse_hostile_words_in_one_line(kind):
    for word in HOSTILE:
        _check(kind, word)


@settings(max_examples=150, deadline=None)
@given(
    word=st.one_of(
        st.text(max_size=30),
        st.from_regex(r"-?[0-9]{0,25}(\.[0-9]{0,5})?(e[+-]?[0-9]{1,4})?[a-zA-Z]{0,3}"),
        st.from_regex(r"(last|all|none|lqr):?-?[0-9]{0,25}"),
        st.from_regex(r"[a-z_]{0,4}=-?[0-9]{0,4}(e[+-]?[0-9]{1,4})?"),
    )
)
def test_numeric_types_never_raise_anything_else(word):
    for kind in TYPES:
        _check(kind, word)


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["walk", "--steps", "3", "--keep", "last:99999999999999999999"], "--keep"),
        (["walk", "--steps", "3", "--max-memory", "1e400"], "--max-memory"),
        (["walk", "--steps", "3", "--max-memory", "nan"], "--max-memory"),
        (["walk", "--steps", "99999999999999999999"], "--steps"),
        (["walk", "--steps", "3", "--seed", "99999999999999999999"], "--seed"),
        (["walk", "--steps", "3", "--terrain-roughness", "1e400"], "--terrain-roughness"),
        (["walk", "--steps", "3", "--x0", "1e400,0,0,0"], "--x0"),
        (["walk", "--steps", "3", "--param", "m=1e400"], "--param"),
        (["learn", "--plant", "siso", "--law", "d", "--kd", "1e400", "--trials", "3"], "--kd"),
    ],
)
def test_odd_flag_values_end_in_one_line_naming_the_flag(capsys, argv, flag):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and flag in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
