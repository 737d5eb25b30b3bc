"""The experiment registry: each report section is one module that declares itself.

A module (or package) directly under :mod:`ilc.experiments` is an experiment when it has

* ``EXPERIMENT``: an :class:`Experiment`, its name (as ``ilc experiment NAME`` takes it),
  section title, prose, place in the report (``order``), figure tag and captions;
* how it runs: the ``studies`` of its declaration (``"module.function"`` names, imported
  when it runs), or a ``run(fig_dir, quick=False) -> list[Record]`` of its own that writes
  its figures into ``fig_dir`` and returns its records. The registry looks ``run`` up on the
  module each time it runs the experiment (so a test may set one).

Discovery (:func:`experiments`) imports every module of the package for every ``ilc``
command, so an experiment keeps its top level light: the declaration and its captions;
``run`` imports the studies. Adding a report section, and an ``ilc experiment`` name, is one
such module: nothing else lists the experiments.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import ModuleType

from ilc.experiments.records import Record, as_records

Study = Callable[[Path, bool], Sequence[Record]]
"""One study: ``study(fig_dir, quick)`` writes its figures and returns its records."""

PACKAGE = "ilc.experiments"


@dataclass(frozen=True)
class Experiment:
    """What the report and ``ilc experiment`` know of an experiment.

    Attributes
    ----------
    name : str
        The name ``ilc experiment`` takes and records carry as ``experiment``
        (``"chapter3"``); also the section's anchor in the report.
    title : str
        The report section's heading.
    prose : str
        The paragraph that opens the section: what the experiments show.
    order : int
        The section's place in the report and in ``ilc experiment``'s list (ascending).
    tag : str
        The figure tag: the section shows ``fig_<tag>_*.png`` and ``anim_<tag>_*.gif``.
    captions : Mapping[str, str]
        The caption of every figure the experiment writes, keyed by file stem
        (``fig_3_6_stick_slope``): what it shows and what to look for.
    studies : tuple of str
        The studies the section runs, in order, as ``"module.function"`` under the declaring
        package (``"passive.flat_ground_study"``), imported when it runs; each is a
        ``study(fig_dir, quick)``. A section that needs more than that defines its own
        ``run(fig_dir, quick=False)``, which takes precedence.
    module : str
        The declaring module, filled in by :func:`experiments` (empty in a declaration).
    """

    name: str
    title: str
    prose: str
    order: int
    tag: str
    captions: Mapping[str, str] = field(default_factory=dict)
    studies: tuple[str, ...] = ()
    module: str = ""

    def run(self, fig_dir: Path, quick: bool = False) -> list[Record]:
        """Run the declaring module's ``run``; its records (see :func:`run`)."""
        return run(self.module or self.name, fig_dir, quick)


def _modules() -> Iterable[ModuleType]:
    package = importlib.import_module(PACKAGE)
    for info in pkgutil.iter_modules(package.__path__):
        if not info.name.startswith("_"):
            yield importlib.import_module(f"{PACKAGE}.{info.name}")


def experiments() -> list[Experiment]:
    """Every experiment of :mod:`ilc.experiments`, in ``order`` (then name).

    Raises
    ------
    ValueError
        Two experiments declare the same name.
    """
    found = [
        replace(module.EXPERIMENT, module=module.__name__)
        for module in _modules()
        if isinstance(getattr(module, "EXPERIMENT", None), Experiment)
    ]
    names = [e.name for e in found]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"experiments declared twice: {', '.join(twice)}")
    return sorted(found, key=lambda e: (e.order, e.name))


def names() -> tuple[str, ...]:
    """The experiments' names, in report order."""
    return tuple(e.name for e in experiments())


def find(name: str) -> Experiment | None:
    """The experiment called ``name``, or ``None``."""
    return next((e for e in experiments() if e.name == name), None)


def run(name: str, fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run one experiment: its module's ``run(fig_dir, quick=quick)``, as records.

    Parameters
    ----------
    name : str
        An experiment's name, or a module: a dotted path, or a name under
        :mod:`ilc.experiments` (a stand-in registered in ``sys.modules`` will do).
    fig_dir : Path
        The folder the figures go to (it must exist).
    quick : bool
        Fewer trials and steps.

    Returns
    -------
    list of Record
        Its records (plain JSON objects, as an older ``run`` returns, are read as records).
    """
    found = find(name) if "." not in name else None
    module = found.module if found is not None else name
    if "." not in module:
        module = f"{PACKAGE}.{module}"
    return as_records(_runner(importlib.import_module(module))(Path(fig_dir), quick=quick))


def _runner(module: ModuleType) -> Callable[..., Sequence]:
    """The module's ``run``, or one that runs its declared ``studies`` in order."""
    if hasattr(module, "run"):
        return module.run
    declared = getattr(module, "EXPERIMENT", None)
    if not isinstance(declared, Experiment) or not declared.studies:
        raise AttributeError(f"{module.__name__} defines no run and declares no studies")

    def run(fig_dir: Path, quick: bool = False) -> list[Record]:
        studies = [_study(module.__name__, path) for path in declared.studies]
        return run_studies(studies, fig_dir, quick)

    return run


def _study(package: str, path: str) -> Study:
    """The study ``"module.function"`` of ``package``, imported now."""
    name, _, function = path.rpartition(".")
    return getattr(importlib.import_module(f"{package}.{name}"), function)


def run_studies(studies: Iterable[Study], fig_dir: Path, quick: bool = False) -> list[Record]:
    """Run ``studies`` in order on one figure folder; their records, concatenated."""
    fig_dir = Path(fig_dir)
    return [r for study in studies for r in study(fig_dir, quick)]


def all_captions() -> dict[str, str]:
    """The caption of every figure of every experiment, keyed by file stem."""
    return {stem: text for e in experiments() for stem, text in e.captions.items()}


def caption(stem: str) -> str:
    """The caption of the figure (or animation) ``stem``.

    Raises
    ------
    KeyError
        No experiment declares a caption for ``stem``.
    """
    captions = all_captions()
    if stem not in captions:
        raise KeyError(f"no caption for {stem!r}: add it to its experiment's captions")
    return captions[stem]
