"""CLI fuzz: every flag of every ``ilc`` subcommand, fed hostile words of every value class.

The commands and flags are discovered from the parser (:func:`ilc.cli.main.build_parser`),
so a new command or flag is fuzzed without editing this file; a new command needs one fast,
valid invocation in :data:`BASE` (the test that checks the table says so). Each case is one
(command, flag, value class); Hypothesis draws a few words of the class (fixed budget,
derandomized) and runs ``ilc`` in-process, in a fresh temporary working folder, with every
other flag at a fast valid setting. Every run must

* end with status 0, 1 or 2 and no traceback (an exception escaping ``main`` is a bug);
* if the class is always bad input for the flag's kind (:func:`cli_values.must_refuse`), end
  with status 2 and write nothing;
* on status 2, print exactly one line, ``ilc CMD: error: ...``, naming the flag;
* leave the user's files (a file, a folder, a sweep store) as they were, and the
  repository untouched;
* not start a long computation on a bad value: a run still going after a few seconds (a
  ``SIGALRM`` guard) fails as "accepted bad value and started computing", unless the value
  may be valid.

Cases that fail on today's code are strict xfails listed in ``known_failures.py``.
"""

from __future__ import annotations

import argparse
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import cli_values as cv
import pytest
from fuzz_support import (
    USER_TEXT,
    cached_parser,
    changed,
    describe,
    fast_sweeps,
    isolated_env,
    mark_known,
    repo_state,
    run_cli,
    snapshot,
)
from hypothesis import HealthCheck, Phase, given, settings

from ilc.cli.main import build_parser

# A fast, valid invocation of each command: (positionals, {flag: value}).
BASE = {
    ("models",): ([], {}),
    ("model", "build"): (["compass_gait"], {}),
    ("model", "show"): (["compass_gait"], {}),
    ("walk",): ([], {"--steps": "2"}),
    ("fixed-point",): ([], {}),
    ("optimise-gait",): ([], {"--period": "0.7", "--step-length": "0.4", "--intervals": "5"}),
    ("sweep", "gains"): (
        [],
        {"--plant": "siso", "--law": "d", "--kp": "0", "--kd": "0.5", "--samples": "3"}
        | {"--out": "g.parquet"},
    ),
    ("sweep", "walk-gains"): (
        [],
        {"--kp-scale": "1", "--kd-scale": "1", "--steps": "1", "--out": "w.parquet"},
    ),
    ("sweep", "uncertainty"): (
        [],
        {"--vary": "m=-1%:+1%", "--grid": "1", "--steps": "0", "--out": "u.parquet"},
    ),
    ("plot-sweep",): (["SWEEP.parquet"], {"--out": "p.png"}),
    ("analyse",): ([], {"--plant": "siso", "--law": "d", "--kd": "0.5", "--samples": "3"}),
    ("learn",): (
        [],
        {"--plant": "siso", "--law": "d", "--kd": "0.5", "--samples": "3", "--trials": "2"},
    ),
    ("walk-learn",): ([], {"--method": "d-impulse", "--steps": "1"}),
    ("reproduce",): ([], {"--out": "o", "--quick": None}),
    ("experiment",): (["chapter3"], {"--quick": None}),
    ("bench",): ([], {"--quick": None, "--only": "dynamics_batch"}),
}
_PD = {"--method": "pd", "--gains": "thesis", "--steps": "1"}
_PD_DESIGNED = {"--method": "pd", "--steps": "1"}
_LAWS = {
    "--kp": {"--law": "pid", "--kp": "0.1", "--ki": "0.1", "--kd": "0.5"},
    "--gamma": {"--law": "p-forgetting", "--kp": "0.5", "--gamma": "0.5"},
    "--shift": {"--law": "anticipatory", "--kp": "0.5", "--shift": "1"},
    "--q-kernel": {"--law": "q-filter", "--q-kernel": "0.25,0.5,0.25", "--inner-law": "d"}
    | {"--kd": "0.5"},
    "--q-weight": {"--law": "norm-optimal", "--q-weight": "1", "--r-weight": "0.001"},
}
_LAWS |= {"--ki": _LAWS["--kp"], "--inner-law": _LAWS["--q-kernel"]}
_LAWS |= {"--r-weight": _LAWS["--q-weight"]}
# Flags that apply only with other settings than the command's base: their options replace
# the base's (a flag fuzzed where it does not apply would only ever be refused as such).
FLAG_BASE = {
    (cmd, flag): opts for cmd in [("analyse",), ("learn",)] for flag, opts in _LAWS.items()
}
FLAG_BASE |= {
    (("walk-learn",), flag): _PD
    for flag in ("--checkpoint", "--gains", "--kd-scale", "--mass-error", "--model", "--param")
    + ("--terrain-roughness", "--seed", "--slope-deg", "--max-memory")
}
FLAG_BASE |= {
    (("walk-learn",), flag): _PD_DESIGNED
    for flag in ("--law", "--inner-law", "--reference", "--period", "--step-length")
    + ("--feedback-gains", "--feedback-fade", "--rtol")
}
# Commands whose valid runs take minutes: only classes that must be refused are fuzzed.
LONG = {("reproduce",), ("experiment",), ("bench",)}
# Flags whose valid values start seconds of work (figures, an animation, the PD walker's
# learning): likewise.
SLOW_FLAGS = {"--plot-dir", "--animate"}
GUARD_S = {True: 6.0, False: 1.5}  # must refuse / may be valid
# Cases a class would refuse that a command documents as valid, with the reason.
VALID_HERE = {
    "plot-sweep --out user-file": "a name without an extension writes NAME.png beside it",
    "plot-sweep --out symlink-loop": "likewise: LOOP.png, the link itself untouched",
}


@dataclass(frozen=True)
class Case:
    command: tuple
    flag: str  # an option string, or the positional's dest
    kind: str
    cls: str

    @property
    def id(self) -> str:
        return f"{' '.join(self.command)} {self.flag} {self.cls}"

    @property
    def refuse(self) -> bool:
        return self.id not in VALID_HERE and cv.must_refuse(self.kind, self.cls)


def commands(parser=None, prefix=()):
    """``[(command path, its parser)]`` for every leaf subcommand."""
    parser = parser or build_parser()
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found += commands(sub, (*prefix, name)) or [((*prefix, name), sub)]
    return found


def fuzzed_actions(sub):
    """The actions of a subcommand that take input (all but ``--help``)."""
    return [a for a in sub._actions if not isinstance(a, argparse._HelpAction)]


def flag_name(action) -> str:
    return max(action.option_strings, key=len) if action.option_strings else action.dest


def all_cases():
    out = []
    for command, sub in commands():
        for action in fuzzed_actions(sub):
            kind = cv.kind_of(command, action)
            for cls in cv.classes_for(kind):
                case = Case(command, flag_name(action), kind, cls)
                slow = command in LONG or case.flag in SLOW_FLAGS
                slow = slow or (command, case.flag) in FLAG_BASE and command == ("walk-learn",)
                if slow and not case.refuse:
                    continue
                out.append(case)
    return out


CASES = all_cases()
_ACTIONS = {(c, flag_name(a)): a for c, sub in commands() for a in fuzzed_actions(sub)}


def make_sandbox(root: Path, sweep_files: Path) -> Path:
    """A working folder holding the user's files the runs must not touch."""
    root.mkdir(parents=True)
    (root / "FILE").write_bytes(USER_TEXT)
    (root / "DIR").mkdir()
    (root / "DIR" / "keep.txt").write_bytes(USER_TEXT)
    (root / "LOOP").symlink_to("LOOP")
    for f in sweep_files.iterdir():
        shutil.copy2(f, root / f.name.replace("made", "SWEEP"))
    return root


def protected(root: Path) -> dict:
    names = ["FILE", "DIR/keep.txt"] + [p.name for p in root.glob("SWEEP*")]
    state = {n: (root / n).read_bytes() for n in names}
    state["LOOP"] = (root / "LOOP").is_symlink()
    return state


def _value_strategy(case: Case, action):
    if case.kind.startswith("path-"):
        return cv.path_words(case.cls, _extension(case))
    return cv.value_words(case.kind, action.dest, case.cls, action.choices)


def base_of(case: Case) -> tuple:
    """The positionals and options the case's command runs with (see :data:`FLAG_BASE`)."""
    positionals, options = BASE[case.command]
    override = FLAG_BASE.get((case.command, case.flag))
    if override is not None:
        options = {k: v for k, v in options.items() if k not in ("--law", "--kd", "--method")}
        options = options | override
    return positionals, options


def _extension(case: Case) -> str:
    options = base_of(case)[1] if case.command in BASE else {}
    given_value = options.get(case.flag) or ""
    suffix = Path(given_value).suffix
    dest = case.flag.lstrip("-").replace("-", "_")
    return suffix or cv.OUTPUT_EXT.get(dest, ".json" if case.kind == "path-out" else "")


def argv_for(case: Case, action, value) -> list:
    """The base invocation of the case's command with the fuzzed flag set to ``value``."""
    positionals, options = base_of(case)
    positionals = list(positionals)
    argv = list(case.command)
    tail = []
    if action.option_strings:
        tail = [case.flag] if case.cls == "missing-value" else [f"{case.flag}={value}"]
    else:
        index = [a.dest for a in fuzzed_actions(_parser_of(case.command)) if not a.option_strings]
        positionals.pop(index.index(action.dest))
        if case.cls != "missing-value":
            tail = ["--", value]
    for flag, word in options.items():
        if flag in action.option_strings:
            continue
        argv += [flag] if word is None else [flag, word]
    return argv + positionals + tail


def _parser_of(command):
    return dict(commands())[command]


def names_flag(line: str, action, value: str, kind: str) -> bool:
    """Whether an error line names the flag: its option string, its name without dashes, a
    word of it (``slope`` for ``--slope-deg``), the parameter a ``NAME=VALUE`` flag sets,
    the value given (quoted), or for a path, the path or one of its folders."""
    if any(o in line for o in action.option_strings):
        return True
    bare = [o.lstrip("-") for o in action.option_strings] or [action.dest, str(action.metavar)]
    words = {w for name in bare for w in re.split(r"[-_]", name) if len(w) >= 4}
    names = set(bare) | {action.dest} | words
    if kind in ("param_assignment", "vary"):
        names.add(value.partition("=")[0].strip() or "=")
    for name in filter(None, names):
        tail = "" if len(name) >= 4 else r"(?![\w])"
        if re.search(rf"(?<![\w-]){re.escape(name)}{tail}", line):
            return True
    if repr(value) in line or repr(value.strip()) in line:
        return True
    if kind.startswith("path-") and value.strip():
        path = Path(value.strip())
        parts = [path, *path.parents][:-1]
        return any(str(p) in line for p in parts) or path.stem.lstrip(".") in line
    return False


INTERNAL_NAME = re.compile(r"\b(?:with|use|set) [a-z]+_[a-z_]+\b")


def verify(run, case: Case, action, value, root: Path, before: dict, guarded: dict) -> None:
    what = describe(run)
    assert not run.crash, f"traceback: {run.crash_line}\n{what}"
    if run.overran:
        count = case.cls == "huge-int" and case.kind in ("pos-int", "nonneg-int", "int")
        assert not (case.refuse or count), f"accepted bad value and started computing\n{what}"
        return
    assert run.status in (0, 1, 2), what
    assert "Traceback" not in run.err, what
    if case.refuse:
        assert run.status == 2, f"bad value accepted\n{what}"
    if run.status == 2:
        assert len(run.lines) == 1, f"not one line\n{what}"
        assert run.lines[0].startswith(f"ilc {case.command[0]}"), what
        assert names_flag(run.lines[0], action, value, case.kind), f"flag not named\n{what}"
        assert not INTERNAL_NAME.search(run.lines[0]), f"names an internal name\n{what}"
    assert protected(root) == guarded, f"a user's file changed\n{what}"
    if case.refuse:
        assert changed(before, snapshot(root)) == [], f"refused, but wrote files\n{what}"


@pytest.fixture(scope="module")
def sweep_files(tmp_path_factory):
    """A small finished sweep store (``made.parquet`` and whatever sits beside it)."""
    folder = tmp_path_factory.mktemp("sweep-made")
    argv = ["sweep", "gains", "--plant", "siso", "--law", "pd", "--kp", "0.1,0.2", "--kd"]
    argv += ["0.2:0.5:2", "--samples", "3", "--out", str(folder / "made.parquet")]
    with fast_sweeps():
        run = run_cli(argv, seconds=60)
    assert run.status == 0, describe(run)
    return folder


@pytest.fixture(scope="module")
def warm(tmp_path_factory, sweep_files):
    """Each command run once, valid, so that one-time work (compiled libraries, a designed
    reference) does not count against the first fuzzed run's time guard."""
    folder = tmp_path_factory.mktemp("warm")
    with cached_parser(), fast_sweeps():
        for command, (positionals, options) in BASE.items():
            if command in LONG:
                continue
            root = make_sandbox(folder / "-".join(command), sweep_files)
            argv = list(command) + [w for k, v in options.items() for w in (k, v) if w]
            argv += positionals
            with pytest.MonkeyPatch.context() as mp:
                mp.chdir(root)
                run_cli(argv, seconds=60)


@pytest.fixture(scope="module")
def repository():
    before = repo_state()
    yield
    assert changed(before, repo_state()) == [], "the fuzz changed the repository"


def test_every_command_has_a_fast_base_invocation():
    missing = [c for c, _ in commands() if c not in BASE]
    assert not missing, f"add a fast valid invocation of {missing} to BASE"


def _budget(case: Case) -> int:
    return 2 if case.refuse else 1


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_flag_value(case, request, tmp_path, monkeypatch, sweep_files, warm, repository):
    mark_known(request, case.id)
    action = _ACTIONS[(case.command, case.flag)]
    isolated_env(monkeypatch, tmp_path / "home")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    counter = iter(range(10**6))

    @settings(
        max_examples=_budget(case),
        derandomize=True,
        deadline=None,
        database=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(value=_value_strategy(case, action))
    def check(value):
        root = make_sandbox(tmp_path / f"ex{next(counter)}", sweep_files)
        monkeypatch.chdir(root)
        before, guarded = snapshot(root), protected(root)
        run = run_cli(argv_for(case, action, value), seconds=GUARD_S[case.refuse])
        verify(run, case, action, value, root, before, guarded)

    with cached_parser(), fast_sweeps():
        check()
