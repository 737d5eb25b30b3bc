"""The ``ilc`` command line (also ``python -m ilc``): the parser and the entry point.

Subcommands print a human-readable table by default and one JSON object with ``--json``. Bad
input (an :class:`~ilc.errors.InputError`, or an OS error on a named path) ends with one line
on stderr and exit status 2; SIGINT and SIGTERM end a run cleanly (status 130) with what was
computed so far printed or checkpointed. Any other exception is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from ilc.cli.argtypes import HelpFormatter, Parser, resolve_walker_slope
from ilc.cli.commands import command_modules
from ilc.cli.output import quiet_broken_pipe
from ilc.errors import InputError


def build_parser() -> argparse.ArgumentParser:
    """The ``ilc`` argument parser: every command module of :mod:`ilc.cli.commands`, in order.

    Each subcommand's parser binds its handler as ``args.func``.
    """
    parser = Parser(
        prog="ilc",
        description="Iterative learning control for walking robots.",
        epilog="Run 'ilc CMD --help' for a command's options, defaults and examples.",
        formatter_class=HelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in command_modules():
        command.add_arguments(sub)
    return parser


def _sigterm_as_interrupt(signum, frame):
    """SIGTERM ends a run as ^C does (status 130, what was computed kept)."""
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Run the ``ilc`` command line on ``argv`` (default ``sys.argv[1:]``).

    Returns the exit status: 0 on success, 1 when a result failed (a fall, a divergence, a
    result not reproduced), 2 on bad input or a failed figure, 130 when interrupted.
    """
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        print(
            f"ilc {args.command}: error: unrecognized arguments: {' '.join(extra)} "
            f"(see ilc {args.command} --help)",
            file=sys.stderr,
        )
        return 2
    in_main = threading.current_thread() is threading.main_thread()
    previous = (
        signal.signal(signal.SIGTERM, _sigterm_as_interrupt) if in_main else None
    )  # ends like ^C
    try:
        if getattr(args, "walker_slope", False):
            resolve_walker_slope(args)
        status = args.func(args)
        sys.stdout.flush()  # inside the try: a closed pipe is handled here, not at exit
        return status
    except InputError as exc:
        print(f"ilc {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment (disk, permissions), not a bug: one line
        if isinstance(exc, BrokenPipeError):
            return quiet_broken_pipe()
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"ilc {args.command}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ilc {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
