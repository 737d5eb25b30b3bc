"""The command registry: one module per ``ilc`` subcommand, found by discovery.

A command module declares

* ``NAME`` (str): the subcommand, as typed (``"walk-learn"``);
* ``SUMMARY`` (str): the one-line help;
* ``ORDER`` (int): its place in ``ilc --help`` (ascending);
* ``add_arguments(sub) -> argparse.ArgumentParser``: adds the subcommand to the subparsers
  ``sub`` (usually through :func:`ilc.cli.argtypes.add_subcommand`), with every option, and
  binds the handler with ``set_defaults(func=run)``;
* ``run(args) -> int``: the handler. It checks output paths, runs the job and prints; it
  returns the exit status (0 done, 1 the run failed) and raises
  :class:`~ilc.errors.InputError` for bad input (``main`` turns it into exit 2).

and, by convention, ``EXAMPLES`` (list of str): the command lines its help ends with, passed
as ``add_subcommand(..., examples=EXAMPLES)``. Options several commands share are in
:mod:`ilc.cli.options`; what a command computes is a job's, in a module named for its topic
(:mod:`ilc.cli.linear_ilc`, :mod:`ilc.cli.passive_walks`, :mod:`ilc.cli.sweep_plans`,
:mod:`ilc.walker.run`), or for a job as small as ``models``', in the command's module.

Adding a command is one module in this package: nothing else lists the commands.
"""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType


def command_modules() -> list[ModuleType]:
    """Every command module of this package, in ``ORDER``."""
    found = [
        importlib.import_module(f"{__name__}.{info.name}")
        for info in pkgutil.iter_modules(__path__)
        if not info.name.startswith("_")
    ]
    return sorted(found, key=lambda m: (m.ORDER, m.NAME))
