"""The law registry: every update law by its name, with its options and what its design needs.

A subclass of :class:`ilc.learn.laws.UpdateLaw` that sets ``cli_name`` registers itself when
it is defined, and declares as class attributes:

* ``cli_name``: its name for :func:`make_law`, ``--law`` and the help (``"pd"``);
* ``formula``: one line for the help, the update and its thesis equation;
* ``required``, ``optional``: the options it takes, by keyword: the gains of
  :data:`GAIN_OPTIONS` (``kp``, ``kd``, ``ki``) or options of its own;
* ``options``: its own options (:class:`LawOption`: flag, kind, help text), which the
  command line turns into flags;
* ``cli_usage``: the options column of the help, if the flags of ``required`` and ``[...]`` of
  ``optional`` do not say it;
* ``wraps``: the law wraps another law (its option ``inner``, default ``default_inner``) and
  takes that law's options too;
* ``walker_design``: what the law design for walkers (:mod:`ilc.walker.law_design`) needs:
  ``None`` (not offered on walkers), ``"gains"`` (per-joint scales of its gain matrices
  ``design_gains``, the one multiplying ``e(i+1)`` first), ``"filter"`` (a ``"gains"`` law
  inside it) or ``"lifted-plant"`` (the lifted plant's response, and the weights
  ``optional``, as norm-optimal ILC);
* ``from_options(given)``: the law from its checked options (by default the ``required``
  ones in order, then the ``optional`` ones by keyword).

:func:`make_law` checks options against these declarations; ``ilc analyse``, ``ilc learn``
(:mod:`ilc.cli.options`), ``ilc walk-learn`` and the law design read them. Adding a law is one
class in :mod:`ilc.learn.laws` and its tests.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ilc.errors import InputError

if TYPE_CHECKING:
    from ilc.learn.laws import UpdateLaw

OPTION_KINDS = ("numbers", "number", "count", "law")


@dataclass(frozen=True)
class LawOption:
    """One option a law takes.

    Attributes
    ----------
    name : str
        Its keyword in :func:`make_law` (``"q_kernel"``).
    flag : str
        Its command-line flag (``"--q-kernel"``).
    kind : {"numbers", "number", "count", "law"}
        What it holds: a comma-separated list of numbers (a gain row, filter weights), a
        finite number, an integer >= 0, or another law's name.
    help : str
        The help text; an option of one law gets ``"<law>: "`` in front of it
        (:func:`law_options`).
    metavar : str, optional
        The placeholder in the help (default: the flag's name in capitals).
    gain : bool
        A learning gain (one row entry per output; messages call it a gain, not an option).
    """

    name: str
    flag: str
    kind: str
    help: str
    metavar: str | None = None
    gain: bool = False

    def __post_init__(self):
        if self.kind not in OPTION_KINDS:
            raise ValueError(f"option kind must be one of {OPTION_KINDS}, got {self.kind!r}")

    @property
    def dest(self) -> str:
        """The attribute argparse stores the flag under (``--q-kernel`` -> ``q_kernel``)."""
        return self.flag.lstrip("-").replace("-", "_")


def _gain_help() -> str:
    """A gain row's help, with an example for each registered plant (fewest outputs first)."""
    from ilc.learn.plants import registry

    entries = sorted(registry().values(), key=lambda e: e.outputs)
    examples = " or ".join(f"{e.gain_example} ({e.name})" for e in entries)
    return f"gain row, one entry per output, e.g. {examples}"


_GAIN = _gain_help()
#: The learning gains, shared by every law that names them in ``required`` or ``optional``.
GAIN_OPTIONS = (
    LawOption("kp", "--kp", "numbers", f"P {_GAIN} (default: none)", gain=True),
    LawOption("kd", "--kd", "numbers", f"D {_GAIN} (default: none)", gain=True),
    LawOption("ki", "--ki", "numbers", f"I {_GAIN}; pi, pid (default: none)", gain=True),
)

#: Every registered law class by ``cli_name``, in the order the classes were defined.
LAWS: dict[str, type[UpdateLaw]] = {}


def register_law(cls: type[UpdateLaw]) -> type[UpdateLaw]:
    """Add the law class ``cls`` under ``cls.cli_name`` (``UpdateLaw`` subclasses call it).

    Raises
    ------
    ValueError
        If another class has the name, or ``cls`` takes an option nobody declares.
    """
    name = cls.cli_name
    if name in LAWS and LAWS[name].__qualname__ != cls.__qualname__:
        raise ValueError(f"law {name!r} is registered already ({LAWS[name].__qualname__})")
    declared = {o.name for o in GAIN_OPTIONS} | {o.name for o in cls.options}
    declared |= {o.name for law in LAWS.values() for o in law.options}
    missing = [o for o in cls.required + cls.optional if o not in declared]
    if missing:
        raise ValueError(f"law {name!r} takes the undeclared option {missing[0]!r}")
    LAWS[name] = cls
    return cls


def unregister_law(name: str) -> None:
    """Remove the law ``name`` (a law a test registered)."""
    LAWS.pop(name, None)


def registered_laws() -> dict[str, type[UpdateLaw]]:
    """The registered law classes by name, the shipped ones (:mod:`ilc.learn.laws`) first."""
    import ilc.learn.laws  # noqa: F401  (its classes register themselves)

    return dict(LAWS)


def law_names() -> tuple[str, ...]:
    """The names of every registered law."""
    return tuple(registered_laws())


def law_class(name: str) -> type[UpdateLaw]:
    """The law class registered as ``name`` (any case).

    Raises
    ------
    InputError
        For an unknown law, listing the laws.
    """
    laws = registered_laws()
    key = str(name).lower()
    if key not in laws:
        raise InputError(f"unknown law {key!r}; choose one of {', '.join(laws)}")
    return laws[key]


def law_options() -> tuple[LawOption, ...]:
    """Every option of every law: the gains, then each law's own (help ``"<law>: ..."``)."""
    found = {o.name: o for o in GAIN_OPTIONS}
    for name, cls in registered_laws().items():
        for option in cls.options:
            if option.name not in found:
                found[option.name] = dataclasses.replace(option, help=f"{name}: {option.help}")
    return tuple(found.values())


def inner_law_names() -> tuple[str, ...]:
    """The laws a wrapping law (``q-filter``) may wrap: those that wrap nothing."""
    return tuple(n for n, cls in registered_laws().items() if not cls.wraps)


def law_uses(name: str, inner: str | None = None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(required, optional)`` options of the law ``name``; a wrapping law adds those of
    ``inner`` (default its ``default_inner``)."""
    cls = law_class(name)
    required, optional = tuple(cls.required), tuple(cls.optional)
    if cls.wraps:
        wrapped = law_class(inner or cls.default_inner)
        required, optional = required + wrapped.required, optional + wrapped.optional
    return required, optional


def _kind(option: str) -> str:
    gains = {o.name for o in GAIN_OPTIONS}
    return "gain" if option in gains else "option"


def _words(names) -> str:
    return " and ".join(names) if names else "none"


def make_law(name: str, kp=None, kd=None, **options) -> UpdateLaw:
    """A law by name (:func:`law_names`), with its options; anything it does not use is refused.

    ``p``, ``d``, ``pd``, ``pdm`` take ``kp``/``kd``; ``pi`` ``kp, ki``; ``pid`` ``kp, ki, kd``;
    ``p-forgetting`` ``kp, gamma``; ``anticipatory`` ``kp`` (its gain ``L``) and ``shift``;
    ``q-filter`` wraps the law ``inner`` (default ``pd``, with that law's options) in the
    zero-phase filter ``q_kernel`` (default 0.25, 0.5, 0.25); ``norm-optimal`` takes the
    weights ``q_weight`` (default 1) and ``r_weight`` (default 1e-3). Gains are matrices
    (inputs x outputs) or rows. Options left ``None`` are not given.

    Raises
    ------
    InputError
        One line, for an unknown law or option, a missing option, or one the law does not use.
    """
    cls = law_class(name)
    name = cls.cli_name
    known = {o.name for o in law_options()} - {"kp", "kd"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise InputError(f"make_law has no option {unknown[0]!r}")
    given = {
        key: value for key, value in {"kp": kp, "kd": kd, **options}.items() if value is not None
    }
    inner = None
    if cls.wraps:
        inner = str(given.get("inner", cls.default_inner)).lower()
        if inner not in inner_law_names():
            raise InputError(
                f"unknown inner law {inner!r} for {name}; choose one of "
                f"{', '.join(inner_law_names())}"
            )
        given["inner"] = inner
    required, optional = law_uses(name, inner)
    label = f"{name} around {inner}" if inner else name
    for option in required:
        if option not in given:
            raise InputError(f"law {label} needs the {_kind(option)} {option}")
    for option in given:
        if option not in required + optional:
            raise InputError(
                f"law {label} has no {_kind(option)} {option} "
                f"(it uses {_words(required + optional)})"
            )
    return cls.from_options(given)
