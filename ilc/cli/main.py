"""The ``ilc`` command line (also ``python -m ilc``): the parser and the entry point.

Subcommands print a human-readable table by default and one JSON object with ``--json``. Bad
input (an :class:`~ilc.errors.InputError`, or an OS error on a named path) ends with one line
on stderr and exit status 2; SIGINT and SIGTERM end a run cleanly (status 130) with what was
computed so far printed or checkpointed. The handlers are installed first, before the commands
are imported; the first signal raises ``KeyboardInterrupt``, a second one during the clean-up
is only recorded, and one that a library swallowed (or that Python could only print, in a
``__del__``) still ends the run as interrupted, without a traceback. Any other exception is a
bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import os
import signal
import sys
import threading
import time


def build_parser() -> argparse.ArgumentParser:
    """The ``ilc`` argument parser: every command module of :mod:`ilc.cli.commands`, in order.

    Each subcommand's parser binds its handler as ``args.func``.
    """
    from ilc.cli.argtypes import HelpFormatter, Parser
    from ilc.cli.commands import command_modules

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


GRACE_S = 1.0  # a second signal this soon after the one that raised is only recorded
WATCHED = (signal.SIGINT, signal.SIGTERM)


class _Interrupts:
    """SIGINT and SIGTERM during a command, each ending it as ^C does (status 130).

    The first signal raises :class:`KeyboardInterrupt`; one within :data:`GRACE_S` after
    it, or any once the command is ending, is only recorded, so that a second signal cannot
    cut a cleanup short or escape as a traceback. Every signal is recorded, so a run whose
    interrupt was swallowed (by a C library, or where Python only prints it, such as a
    ``__del__``) still ends as interrupted.
    """

    def __init__(self) -> None:
        self.received: int | None = None
        self.ending = False
        self._raised_at = -float("inf")
        self._previous: dict = {}
        self._hook = None

    def handle(self, signum, frame) -> None:
        """The signal handler (see the class docstring)."""
        self.received = signum
        now = time.monotonic()
        if self.ending or now - self._raised_at < GRACE_S:
            return
        self._raised_at = now
        raise KeyboardInterrupt

    def _unraisable(self, unraisable) -> None:
        """Drop the traceback of an interrupt Python could not raise (it is recorded)."""
        if not isinstance(unraisable.exc_value, KeyboardInterrupt):
            self._hook(unraisable)

    def install(self) -> None:
        """Handle SIGTERM, and SIGINT unless it is ignored (a background job); main thread."""
        for sig in WATCHED:
            if signal.getsignal(sig) is not signal.SIG_IGN:
                self._previous[sig] = signal.signal(sig, self.handle)
        self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable

    def restore(self, then=None) -> None:
        """Put back the handlers (and the unraisable hook) found by :meth:`install`, or
        ``then`` in their place (no moment without a handler between the two)."""
        self.ending = True
        for sig, handler in self._previous.items():
            signal.signal(sig, handler if then is None else then)
        if self._hook is not None:
            sys.unraisablehook = self._hook


def _forget_caught_interrupt() -> None:
    """Let a handled interrupt exit with its status, 130.

    CPython ends the process by SIGINT, whatever ``main`` returned, once a
    ``KeyboardInterrupt`` passed through code run by ``PyRun_String`` (Cython module inits
    do, so a signal during an import sets it) even if the interrupt was caught later; one
    more successful ``PyRun_String`` clears that flag. Nothing happens off CPython.
    """
    with contextlib.suppress(Exception):
        import ctypes

        run = ctypes.pythonapi.PyRun_StringFlags
        run.restype = ctypes.py_object
        run.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
        run.argtypes += [ctypes.c_void_p]
        scope: dict = {}
        run(b"None", 258, scope, scope, None)  # 258: Py_eval_input


_PROGRAM = {"ended": False}  # main() as the program has returned: the interpreter ends


def _ignore_signals_at_exit() -> None:
    """The last exit handler (registered first): ignore SIGINT and SIGTERM, so that one that
    lands once CPython has turned its own handling off (restoring the defaults) cannot kill
    the ended program; what is left is the interpreter's own teardown."""
    if _PROGRAM["ended"]:
        for sig in WATCHED:
            signal.signal(sig, signal.SIG_IGN)


atexit.register(_ignore_signals_at_exit)


def _exit_interrupted(signum, frame) -> None:
    """After the command, while the interpreter shuts down: end at once, as interrupted."""
    with contextlib.suppress(OSError, ValueError):
        sys.stdout.flush()
    os._exit(130)


def main(argv: list[str] | None = None) -> int:
    """Run the ``ilc`` command line on ``argv`` (default ``sys.argv[1:]``).

    Returns the exit status: 0 on success, 1 when a result failed (a fall, a divergence, a
    result not reproduced), 2 on bad input or a failed figure, 130 when interrupted (also
    when the interrupt came inside a library that swallowed it). As the program
    (``argv`` ``None``), a signal after the command ends the process at once with 130, and
    one that lands once the interpreter has run its exit handlers is ignored: the process
    exits with its status.
    """
    interrupts = _Interrupts()
    in_main = threading.current_thread() is threading.main_thread()
    if in_main:  # first: the imports of the commands take a second
        interrupts.install()
    try:
        status = _parse_and_run(argv, interrupts)
        if status == 130 and argv is None:
            _forget_caught_interrupt()
    finally:
        if in_main:  # the program itself: a signal from here on ends it at once, quietly
            interrupts.restore(then=_exit_interrupted if argv is None else None)
            _PROGRAM["ended"] = argv is None
    return status


def _parse_and_run(argv: list[str] | None, interrupts: _Interrupts) -> int:
    """Parse ``argv`` and run the command; an interrupt anywhere gives 130."""
    try:
        args, extra = build_parser().parse_known_args(argv)
    except KeyboardInterrupt:
        return _interrupted("ilc")
    except ValueError as exc:  # InputError: the parser reads the manifest (a damaged install)
        errors = sys.modules.get("generated.errors")  # not imported here: it loads numpy
        if errors is None or not isinstance(exc, errors.InputError):
            raise
        print(f"ilc: error: {exc}", file=sys.stderr)
        return 2
    if extra:
        print(
            f"ilc {args.command}: error: unrecognized arguments: {' '.join(extra)} "
            f"(see ilc {args.command} --help)",
            file=sys.stderr,
        )
        return 2
    try:
        status = _run(args)
    except KeyboardInterrupt:  # one that came while an error was printed
        status = 130
    if interrupts.received is not None and status != 130:
        status = _interrupted(f"ilc {args.command}")
    return status


def _interrupted(prog: str) -> int:
    with contextlib.suppress(OSError, ValueError):
        print(f"{prog}: interrupted", file=sys.stderr)
    return 130


def _run(args: argparse.Namespace) -> int:
    """The command's handler, its errors mapped to one line and an exit status."""
    from ilc.cli.argtypes import resolve_walker_slope
    from ilc.cli.output import quiet_broken_pipe
    from ilc.core.resources import limit_named
    from ilc.errors import InputError

    try:
        if getattr(args, "walker_slope", False):
            resolve_walker_slope(args)
        with limit_named("--max-memory"):  # every memory refusal names the flag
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
        return _interrupted(f"ilc {args.command}")


if __name__ == "__main__":
    sys.exit(main())
