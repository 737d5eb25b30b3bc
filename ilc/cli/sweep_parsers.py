"""The ``sweep`` and ``plot-sweep`` parsers of :func:`ilc.cli.commands_sweep.add_parser`, one
at a time.

``commands_sweep.add_parser(sub)`` adds both subcommands at once, while the command registry
(:mod:`ilc.cli.commands`) gives each its own module and place in ``ilc --help``. The
adapter hands ``add_parser`` a stand-in for ``sub`` that adds one of the two to ``sub`` and
the other to a parser nobody reads.
"""

from __future__ import annotations

import argparse


class _OneSubcommand:
    """Subparsers that keep only the subcommand ``name`` (the others go to a scratch parser)."""

    def __init__(self, sub, name: str):
        self._sub, self._name = sub, name
        self._scratch = argparse.ArgumentParser(add_help=False).add_subparsers()
        self.parser = None

    def __getattr__(self, attribute):
        return getattr(self._sub, attribute)  # anything else is the real subparsers'

    def add_parser(self, name: str, **kwargs) -> argparse.ArgumentParser:
        """Add ``name`` to the real subparsers if it is the one kept, else to the scratch."""
        if name != self._name:
            return self._scratch.add_parser(name, **kwargs)
        self.parser = self._sub.add_parser(name, **kwargs)
        return self.parser


def add_sweep_parser(sub, name: str) -> argparse.ArgumentParser:
    """Add ``name`` (``"sweep"`` or ``"plot-sweep"``) of ``commands_sweep`` to ``sub``."""
    from ilc.cli import commands_sweep

    only = _OneSubcommand(sub, name)
    commands_sweep.add_parser(only)
    if only.parser is None:
        raise RuntimeError(f"ilc.cli.commands_sweep.add_parser added no {name!r} subcommand")
    return only.parser
