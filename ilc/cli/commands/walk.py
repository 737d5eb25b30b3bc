"""``ilc walk``: passive walking of any walker; the handler is
:func:`ilc.cli.commands_walk.cmd_walk`."""

from __future__ import annotations

import argparse

from ilc.cli.argtypes import (
    add_subcommand,
    add_terrain_options,
    add_tolerance_option,
    keep_spec,
    nonempty_path,
    positive_int,
    state_vector,
)
from ilc.cli.options import animate_option, memory_option, walker_options

NAME = "walk"
SUMMARY = "passive walking of any walker (the compass gait of thesis chapter 3 by default)"
ORDER = 20
EXAMPLES = [
    "ilc walk --steps 20",
    "ilc walk --slope-deg -3 --steps 10 --plot-dir figs --animate figs/walk.gif",
]


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc walk`` to the subparsers ``sub``."""
    p = add_subcommand(
        sub,
        NAME,
        SUMMARY,
        "Prints one row per step: impact time, step length, energy lost, post-impact state.",
        examples=EXAMPLES,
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
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc walk``: see :func:`ilc.cli.commands_walk.cmd_walk`."""
    from ilc.cli.commands_walk import cmd_walk

    return cmd_walk(args)
