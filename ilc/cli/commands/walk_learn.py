"""``ilc walk-learn``: cyclic ILC teaches a walker to walk (thesis chapter 6, any walker, any
law); the handler is :func:`ilc.cli.commands_walk.cmd_walk_learn`, the options beyond chapter
6 are :func:`ilc.cli.walk_learn_args.add_walk_learn_options`."""

from __future__ import annotations

import argparse

from ilc.cli.argtypes import (
    add_model_options,
    add_subcommand,
    finite_float,
    known_gaits,
    nonempty_path,
    positive_int,
)
from ilc.cli.options import animate_option, memory_option
from ilc.cli.walk_learn_args import add_walk_learn_options

NAME = "walk-learn"
SUMMARY = "cyclic ILC teaches a walker to walk (thesis chapter 6, any walker and law)"
ORDER = 90


def _walkers(reference: str) -> list[str]:
    """The walkers whose declared default reference is ``reference``, in manifest order."""
    import generated

    return [
        n
        for n in generated.MODEL_NAMES
        if generated.get(n).is_walker and generated.get(n).learning.reference == reference
    ]


def _optimised_example() -> list[str]:
    """walk-learn of the first walker with an optimised reference and a declared gait."""
    gaits = known_gaits()
    name = next((n for n in _walkers("optimised") if "--period" in gaits.get(n, "")), None)
    if name is None:
        return []
    return [
        f"ilc walk-learn --method pd --model {name} --reference optimised {gaits[name]} "
        "--steps 1000 --json"
    ]


EXAMPLES = [
    "ilc walk-learn --method d-impulse --steps 40",
    "ilc walk-learn --method pd --steps 3000 --checkpoint run.ckpt --animate gait.gif",
    *_optimised_example(),
    "ilc walk-learn --method pd --law norm-optimal --steps 200",
    "ilc walk-learn --method pd --terrain-roughness 0.005 --seed 1 --steps 2000",
]
DESCRIPTION = (
    "methods:\n"
    "  d-impulse  section 6.1: an angular impulse at the start of each step, learned by\n"
    "             D-type ILC from the post-impact state error (eq. 6.1-6.3); it converges\n"
    "             when the torques settle, to a periodic gait that may differ from x*\n"
    "  pd         sections 6.2-6.3: a torque profile over the whole step, learned by the\n"
    "             modified PD law (eq. 6.4) or any --law; it converges when the state\n"
    "             error vanishes\n"
    f"defaults: {', '.join(_walkers('pd'))} learns chapter 6's PD reference by eq. 6.4 without "
    "feedback;\n"
    "other walkers learn an optimised gait (--period, --step-length) by norm-optimal ILC\n"
    "under a periodic LQR feedback that is kept (--feedback-fade fades it)"
)


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc walk-learn`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY, DESCRIPTION, examples=EXAMPLES)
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
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc walk-learn``: see :func:`ilc.cli.commands_walk.cmd_walk_learn`."""
    from ilc.cli.commands_walk import cmd_walk_learn

    return cmd_walk_learn(args)
