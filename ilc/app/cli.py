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
from typing import List, Optional

from ilc.app import commands
from ilc.app.argtypes import (
    Parser,
    finite_float,
    gain_list,
    keep_spec,
    memory_size,
    nonempty_path,
    positive_int,
    state_vector,
)
from ilc.errors import InputError
from ilc.experiments import EXPERIMENTS
from ilc.sim import THESIS_X0


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="ilc", description="Iterative learning control for walking robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("models", help="list the generated models and their parameters")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=commands.cmd_models)

    def memory_option(p):
        p.add_argument(
            "--max-memory",
            type=memory_size,
            default=None,
            metavar="SIZE",
            help=(
                "refuse requests estimated above SIZE (e.g. 4G; default half the available memory)"
            ),
        )

    def walker_options(p):
        p.add_argument(
            "--slope-deg",
            type=finite_float,
            required=True,
            help="ground slope in degrees; negative is downhill (the thesis slope is -3)",
        )
        p.add_argument("--g", type=finite_float, default=None, help="gravity (default 9.81)")
        p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("walk", help="passive walking of the compass gait (thesis chapter 3)")
    walker_options(p)
    p.add_argument("--steps", type=positive_int, required=True, help="number of steps")
    p.add_argument(
        "--x0",
        type=state_vector,
        default=THESIS_X0.tolist(),
        help="post-impact initial state q1,q2,dq1,dq2 (default: the thesis' 0.2,-0.4,-0.8,2.1)",
    )
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write a stick diagram and a phase portrait here",
    )
    p.add_argument(
        "--keep",
        type=keep_spec,
        default=None,
        metavar="all|last:N",
        help="steps to keep and print (default all; last:N for long walks)",
    )
    memory_option(p)
    p.set_defaults(func=commands.cmd_walk)

    p = sub.add_parser("fixed-point", help="periodic passive gait by Newton, with its multipliers")
    walker_options(p)
    p.add_argument(
        "--guess",
        type=state_vector,
        default=THESIS_X0.tolist(),
        help="initial guess q1,q2,dq1,dq2 (default: the thesis initial state)",
    )
    p.set_defaults(func=commands.cmd_fixed_point)

    def ilc_options(p):
        p.add_argument("--plant", choices=("pendulum", "siso"), required=True)
        p.add_argument("--law", required=True, help="p, d, pd or pdm (eqs. 2.12, 4.4, 5.21, 6.4)")
        p.add_argument("--kd", type=gain_list, default=None, help="D gain row, e.g. 0.5 or 0,0.5")
        p.add_argument("--kp", type=gain_list, default=None, help="P gain row")
        p.add_argument(
            "--samples",
            type=positive_int,
            default=None,
            help="samples per trial M (default: siso 20, pendulum 40, cyclic pendulum 20)",
        )
        p.add_argument(
            "--cyclic", action="store_true", help="no reset: errors carry over (eq. 5.34)"
        )
        p.add_argument(
            "--input-convention",
            choices=("thesis", "physical"),
            default="thesis",
            help="pendulum input matrix [0, 1] (thesis, default) or [0, 1/(m L^2)]",
        )
        p.add_argument("--json", action="store_true", help="print JSON")
        memory_option(p)

    p = sub.add_parser("analyse", help="eigen-analysis of a law's error operator (chapters 4-5)")
    ilc_options(p)
    p.add_argument(
        "--max-power", type=positive_int, default=3000, help="powers for the transient growth"
    )
    p.set_defaults(func=commands.cmd_analyse)

    p = sub.add_parser("learn", help="simulate ILC trials, with reset or cyclic")
    ilc_options(p)
    p.add_argument("--trials", type=positive_int, required=True)
    p.add_argument(
        "--plot-dir", type=nonempty_path, default=None, help="write RMS and tracking figures here"
    )
    p.set_defaults(func=commands.cmd_learn)

    p = sub.add_parser(
        "walk-learn", help="cyclic ILC teaches the compass gait to walk (thesis chapter 6)"
    )
    p.add_argument("--method", choices=("d-impulse", "pd"), required=True)
    p.add_argument("--steps", type=positive_int, required=True)
    p.add_argument(
        "--gains",
        choices=("thesis", "designed"),
        default=None,
        help=(
            "pd: the section 6.3 gains or gains designed on the linearised learning loop (default)"
        ),
    )
    p.add_argument(
        "--slope-deg",
        type=finite_float,
        default=None,
        help="d-impulse: the ground slope (default 0); pd: the slope the continuation starts "
        "from (default -3; 0 starts on flat ground)",
    )
    p.add_argument(
        "--kd-scale", type=finite_float, default=1.0, help="scale Kd (fig. 6.5 uses 0.1)"
    )
    p.add_argument(
        "--mass-error",
        type=finite_float,
        default=0.0,
        help="the simulated robot's masses are (1 + F) times the model's (model-free learning)",
    )
    p.add_argument(
        "--checkpoint",
        type=nonempty_path,
        default=None,
        help="save the learning state in this file and resume from it",
    )
    memory_option(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write the chapter 6 figures of this run here",
    )
    p.set_defaults(func=commands.cmd_walk_learn)

    p = sub.add_parser(
        "reproduce", help="the main job: every thesis experiment of chapters 3-6, with a report"
    )
    p.add_argument(
        "--out",
        type=nonempty_path,
        required=True,
        help=(
            "output folder: new, empty, or an earlier report of this program (replaced atomically)"
        ),
    )
    p.add_argument("--quick", action="store_true", help="fewer trials and steps (under a minute)")
    p.set_defaults(func=commands.cmd_reproduce)

    p = sub.add_parser(
        "experiment", help="run one chapter's thesis experiments: figures and results"
    )
    p.add_argument("name", choices=EXPERIMENTS)
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        required=True,
        help="where the figures go (named after the thesis figures)",
    )
    p.add_argument("--quick", action="store_true", help="fewer steps")
    p.add_argument("--json", action="store_true", help="print the result records as JSON")
    p.set_defaults(func=commands.cmd_experiment)

    p = sub.add_parser("bench", help="time compiled code against the baselines a user would write")
    p.add_argument("--json", action="store_true", help='print JSON: {"benchmarks": [...]}')
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for smoke tests)")
    p.add_argument(
        "--only", action="append", metavar="NAME", help="run only this benchmark (repeatable)"
    )
    p.set_defaults(func=commands.cmd_bench)
    return parser


def _sigterm_as_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: Optional[List[str]] = None) -> int:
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
        status = args.func(args)
        sys.stdout.flush()  # inside the try: a closed pipe is handled here, not at exit
        return status
    except InputError as exc:
        print(f"ilc {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment (disk, permissions), not a bug: one line
        if isinstance(exc, BrokenPipeError):
            return _quiet_broken_pipe()
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"ilc {args.command}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ilc {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


def _quiet_broken_pipe() -> int:
    """A reader that closed the pipe early (``ilc ... | head``) is not an error."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
