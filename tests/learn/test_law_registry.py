"""The law registry: every shipped law declares its name, formula and options, and a class
that sets `cli_name` is registered (once) when it is defined."""

import pytest

from ilc.learn import law_registry, laws


def test_every_shipped_law_is_registered_with_its_declarations():
    registered = law_registry.registered_laws()
    assert tuple(registered)[: len(laws.LAW_NAMES)] == laws.LAW_NAMES
    declared = {o.name for o in law_registry.law_options()}
    for name, cls in registered.items():
        assert cls.cli_name == name and cls.formula and cls.__doc__
        assert set(cls.required + cls.optional) <= declared, name
        if cls.walker_design == "gains":
            assert cls.design_gains and set(cls.design_gains) <= set(cls.required), name


def test_law_options_and_uses_are_the_old_tables():
    assert laws.LAW_OPTIONS["pid"] == (("kp", "ki", "kd"), ())
    assert laws.LAW_OPTIONS["q-filter"] == ((), ("q_kernel", "inner"))
    assert law_registry.law_uses("q-filter", "pi") == (("kp", "ki"), ("q_kernel", "inner"))
    assert laws._law_uses("pd", "") == (("kp", "kd"), ())
    flags = [o.flag for o in law_registry.law_options()]
    assert flags == [
        "--kp", "--kd", "--ki", "--gamma", "--shift", "--inner-law", "--q-kernel", "--q-weight",
        "--r-weight",
    ]  # fmt: skip
    assert "q-filter" not in law_registry.inner_law_names()


def test_a_second_law_of_the_same_name_is_refused():
    with pytest.raises(ValueError, match="registered already"):

        class AnotherP(laws.UpdateLaw):
            """Not P."""

            cli_name = "p"

    assert law_registry.law_class("p") is laws.P


def test_a_law_taking_an_undeclared_option_is_refused():
    with pytest.raises(ValueError, match="undeclared option 'zeta'"):

        class Odd(laws.UpdateLaw):
            """Takes an option nobody declares."""

            cli_name = "odd"
            required = ("zeta",)

    assert "odd" not in law_registry.law_names()


def test_a_subclass_without_its_own_name_is_not_registered():
    class Tweaked(laws.PD):
        """A PD variant that is not offered by name."""

    assert law_registry.law_class("pd") is laws.PD
    assert Tweaked not in law_registry.registered_laws().values()


def test_the_walker_law_tables_keep_their_values():
    from ilc.walker import law_design

    assert law_design.WALKER_LAWS == ("d", "pd", "pdm", "pi", "q-filter", "norm-optimal")
    assert law_design.Q_FILTER_INNERS == ("d", "pd", "pdm", "pi")
    assert law_design.Q_FILTER_INNER == "pdm"
    gains = {n: law_registry.law_class(n).design_gains for n in law_design.Q_FILTER_INNERS}
    assert gains == {"d": ("kd",), "pd": ("kd", "kp"), "pdm": ("kp", "kd"), "pi": ("kp", "ki")}
    with pytest.raises(Exception, match="unknown walking law 'pid'; choose one of d, pd, pdm"):
        law_design.check_law("pid")
