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

from ilc.cli import commands_gait, commands_sweep, commands_walk
from ilc.cli import handlers as commands
from ilc.cli.argtypes import (
    LAWS_TEXT,
    HelpFormatter,
    Parser,
    add_model_options,
    add_subcommand,
    add_terrain_options,
    add_tolerance_option,
    finite_float,
    gain_list,
    keep_spec,
    memory_size,
    nonempty_path,
    nonnegative_int,
    positive_int,
    resolve_walker_slope,
    state_vector,
)
from ilc.cli.commands import command_modules
from ilc.cli.walk_learn_args import add_walk_learn_options
from ilc.errors import InputError


def build_parser() -> argparse.ArgumentParser:
    """The ``ilc`` argument parser, each subcommand bound to its ``cmd_*`` handler."""
    parser = Parser(
        prog="ilc",
        description="Iterative learning control for walking robots.",
        epilog="Run 'ilc CMD --help' for a command's options, defaults and examples.",
        formatter_class=HelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = add_subcommand(sub, "models", "list the generated models and their parameters")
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
        add_model_options(p)
        p.set_defaults(walker_slope=True)
        p.add_argument(
            "--slope-deg",
            type=finite_float,
            default=None,
            help="ground slope in degrees; negative is downhill (default -3, the thesis slope; "
            "or give it in radians as --param slope=RAD)",
        )
        p.add_argument("--g", type=finite_float, default=None, help="gravity (default 9.81)")
        p.add_argument("--json", action="store_true", help="print JSON")

    def animate_option(p, what):
        p.add_argument(
            "--animate",
            type=nonempty_path,
            default=None,
            metavar="FILE.gif",
            help=f"write a GIF of {what}, 8 frames per step (default: none)",
        )

    p = add_subcommand(
        sub,
        "walk",
        "passive walking of any walker (the compass gait of thesis chapter 3 by default)",
        "Prints one row per step: impact time, step length, energy lost, post-impact state.",
    )
    walker_options(p)
    p.add_argument("--steps", type=positive_int, required=True, help="number of steps")
    p.add_argument(
        "--x0",
        type=state_vector,
        default=None,
        help="post-impact initial state, one number per state, e.g. q1,q2,dq1,dq2 (default for "
        "the compass gait: the thesis' 0.2,-0.4,-0.8,2.1; for other walkers their declared "
        "initial state, if any)",
    )
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write a stick diagram and a phase portrait here (default: no figures)",
    )
    add_terrain_options(p)
    p.add_argument(
        "--keep",
        type=keep_spec,
        default=None,
        metavar="all|last:N",
        help="steps to keep and print (default all; last:N for long walks)",
    )
    animate_option(p, "the walk (its last 10 steps at most)")
    memory_option(p)
    add_tolerance_option(p, "the walk")
    p.set_defaults(func=commands_walk.cmd_walk)

    p = add_subcommand(sub, "fixed-point", "periodic passive gait by Newton, with its multipliers")
    walker_options(p)
    p.add_argument(
        "--guess",
        type=state_vector,
        default=None,
        help="initial guess, one number per state (default for the compass gait: the thesis "
        "initial state; other walkers need it)",
    )
    p.set_defaults(func=commands.cmd_fixed_point)

    commands_gait.add_parser(sub)
    commands_sweep.add_parser(sub)

    def ilc_options(p):
        p.add_argument(
            "--plant",
            choices=("pendulum", "siso"),
            required=True,
            help="pendulum: the linearised pendulum of section 4.7 (2 outputs); siso: the "
            "first-order plant of section 4.6",
        )
        p.add_argument("--law", required=True, help="the update law: one of the laws below")
        gain = "gain row, one entry per output, e.g. 0.5 (siso) or 0,0.5 (pendulum)"
        p.add_argument("--kp", type=gain_list, default=None, help=f"P {gain} (default: none)")
        p.add_argument("--kd", type=gain_list, default=None, help=f"D {gain} (default: none)")
        p.add_argument(
            "--ki", type=gain_list, default=None, help=f"I {gain}; pi, pid (default: none)"
        )
        p.add_argument(
            "--gamma",
            type=finite_float,
            default=None,
            help="p-forgetting: forgetting factor in [0, 1) (default: none)",
        )
        p.add_argument(
            "--shift",
            type=nonnegative_int,
            default=None,
            help="anticipatory: the shift Delta in samples, >= 0 (default: none)",
        )
        p.add_argument(
            "--inner-law",
            default=None,
            metavar="LAW",
            help="q-filter: the law inside the filter (default pd)",
        )
        p.add_argument(
            "--q-kernel",
            type=gain_list,
            default=None,
            metavar="W,...",
            help="q-filter: symmetric odd-length filter weights (default 0.25,0.5,0.25)",
        )
        p.add_argument(
            "--q-weight",
            type=finite_float,
            default=None,
            help="norm-optimal: error weight Q > 0 (default 1)",
        )
        p.add_argument(
            "--r-weight",
            type=finite_float,
            default=None,
            help="norm-optimal: input-change weight R > 0 (default 1e-3)",
        )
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

    p = add_subcommand(
        sub,
        "analyse",
        "eigen-analysis of a law's error operator (chapters 4-5)",
        "Large operators (M p >= 300) report their stages and a progress bar on stderr.",
        LAWS_TEXT,
    )
    ilc_options(p)
    p.add_argument(
        "--max-power", type=positive_int, default=3000, help="powers for the transient growth"
    )
    p.set_defaults(func=commands.cmd_analyse)

    p = add_subcommand(sub, "learn", "simulate ILC trials, with reset or cyclic", epilog=LAWS_TEXT)
    ilc_options(p)
    p.add_argument("--trials", type=positive_int, required=True, help="number of trials")
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write RMS and tracking figures here (default: no figures)",
    )
    p.set_defaults(func=commands.cmd_learn)

    p = add_subcommand(
        sub,
        "walk-learn",
        "cyclic ILC teaches a walker to walk (thesis chapter 6, any walker and law)",
        "methods:\n"
        "  d-impulse  section 6.1: an angular impulse at the start of each step, learned by\n"
        "             D-type ILC from the post-impact state error (eq. 6.1-6.3); it converges\n"
        "             when the torques settle, to a periodic gait that may differ from x*\n"
        "  pd         sections 6.2-6.3: a torque profile over the whole step, learned by the\n"
        "             modified PD law (eq. 6.4) or any --law; it converges when the state\n"
        "             error vanishes\n"
        "defaults: compass_gait learns chapter 6's PD reference by eq. 6.4 without feedback;\n"
        "other walkers learn an optimised gait (--period, --step-length) by norm-optimal ILC\n"
        "under a periodic LQR feedback that is kept (--feedback-fade fades it)",
    )
    p.add_argument(
        "--method", choices=("d-impulse", "pd"), required=True, help="the learning method (above)"
    )
    add_model_options(p)
    p.add_argument("--steps", type=positive_int, required=True, help="learning steps (trials)")
    p.add_argument(
        "--gains",
        choices=("thesis", "designed"),
        default=None,
        help=(
            "pd: the section 6.3 gains (compass gait, eq. 6.4) or gains designed on the "
            "linearised learning loop over +-15 %% masses (default designed)"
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
    add_walk_learn_options(p)
    p.add_argument(
        "--checkpoint",
        type=nonempty_path,
        default=None,
        help="pd: save the learning state in this file and resume from it (default: none)",
    )
    memory_option(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write the chapter 6 figures of this run here (default: no figures)",
    )
    animate_option(p, "4 steps on flat ground with the learned torques")
    p.set_defaults(func=commands_walk.cmd_walk_learn)

    for command in command_modules():
        command.add_arguments(sub)
    return parser


def _sigterm_as_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: Optional[List[str]] = None) -> int:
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
            return commands.quiet_broken_pipe()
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
