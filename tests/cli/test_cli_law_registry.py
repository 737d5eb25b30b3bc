"""The law registry reaches the command line: a law class added here appears in `--law`'s
laws, the help and a run of `ilc analyse` and `ilc learn`, with its own option as a flag."""

import json

import numpy as np
import pytest

from ilc.cli.main import build_parser, main
from ilc.learn import law_registry, laws


@pytest.fixture
def toy_law():
    """A law defined (and so registered) by the test: ``u(i) += scale Kp e(i+1)``."""

    class Toy(laws.UpdateLaw):
        """``u(i) += scale Kp e(i+1)``: the P law one sample ahead, scaled."""

        name = "toy law"
        cli_name = "toy"
        formula = "scale Kp e(i+1) (a test's law)"
        required = ("kp",)
        optional = ("scale",)
        options = (
            law_registry.LawOption("scale", "--toy-scale", "number", "Kp's scale (default 1)"),
        )
        walker_design = "gains"
        design_gains = ("kp",)

        def __init__(self, kp, scale=1.0):
            self.kp, self.scale = kp, float(scale)

        def terms(self, p, q):
            return [(1, self.scale * laws.gain_matrix(self.kp, p, q, "Kp"))]

    yield Toy
    law_registry.unregister_law("toy")


def _help(capsys, command):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    return capsys.readouterr().out


@pytest.mark.parametrize("command", ["analyse", "learn"])
def test_help_lists_every_registered_law_and_option(capsys, command):
    out = _help(capsys, command)
    for name, cls in law_registry.registered_laws().items():
        assert f"\n  {name} " in out and cls.formula in out, name
    for option in law_registry.law_options():
        assert option.flag in out, option.flag


@pytest.mark.parametrize("command", ["analyse", "learn"])
def test_a_new_law_class_reaches_the_help(capsys, toy_law, command):
    out = _help(capsys, command)
    assert "  toy           scale Kp e(i+1) (a test's law)" in out
    assert "--kp [--toy-scale]" in out
    assert "--toy-scale TOY_SCALE" in out and "toy: Kp's scale (default 1)" in out


def test_a_new_law_class_runs_in_learn_and_analyse(capsys, toy_law):
    argv = ["--plant", "siso", "--law", "toy", "--kp", "0.5", "--toy-scale", "0.5"]
    assert main(["learn", *argv, "--trials", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["law"] == "toy law" and d["trials_completed"] == 4 and not d["diverged"]
    assert main(["analyse", *argv, "--samples", "8", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["law"] == "toy law" and d["operator_shape"] == [8, 8]
    # its option is refused by the laws that do not take it, in one line
    assert main(["learn", "--plant", "siso", "--law", "p", "--kp", "0.5", "--toy-scale", "1",
                 "--trials", "2"]) == 2  # fmt: skip
    assert "law p has no option scale (it uses kp)" in capsys.readouterr().err


def test_a_new_law_is_offered_to_walkers_and_inside_the_q_filter(toy_law):
    from ilc.walker import law_design

    assert "toy" in law_design.walker_laws() and "toy" in law_design.gain_design_laws()
    assert law_design.check_law("TOY") == "toy"
    law = law_design.gain_law("toy", {"kp": np.ones((1, 2))})
    assert isinstance(law, toy_law)
    filtered = laws.make_law("q-filter", inner="toy", kp=[0.5])
    assert isinstance(filtered.inner, toy_law) and filtered.name == "Q-filtered toy law"


def test_unknown_law_names_the_registered_ones(capsys, toy_law):
    assert main(["learn", "--plant", "siso", "--law", "nope", "--trials", "2"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert ", ".join(law_registry.law_names()) in err and err.rstrip().endswith("toy")


def test_the_toy_law_is_gone_after_its_test():
    assert "toy" not in law_registry.law_names()
    assert "--toy-scale" not in build_parser().format_help()


def test_every_command_module_declares_its_summary_as_its_help():
    import argparse

    from ilc.cli.commands import command_modules

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    modules = command_modules()
    assert [m.NAME for m in modules] == list(sub.choices)
    for module in modules:
        assert helps[module.NAME] == module.SUMMARY, module.NAME
