"""Option groups that several ``ilc`` commands share, and the arguments they turn into.

A command module (:mod:`ilc.cli.commands`) adds its own options and takes the shared ones from
here: the memory budget, a walker's model and ground, an animation, and the linear ILC
problem of ``analyse`` and ``learn`` (plant, law and the law's options, read from the law
registry :mod:`ilc.learn.law_registry`). Single option types live in :mod:`ilc.cli.argtypes`.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ilc.cli.argtypes import (
    add_model_options,
    finite_float,
    gain_list,
    memory_size,
    nonempty_path,
    nonnegative_int,
    positive_int,
)

if TYPE_CHECKING:
    from ilc.cli.jobs import ILCProblem


def memory_option(p: argparse.ArgumentParser, what: str = "requests") -> None:
    """``--max-memory SIZE``: refuse ``what`` estimated above SIZE."""
    p.add_argument(
        "--max-memory",
        type=memory_size,
        default=None,
        metavar="SIZE",
        help=f"refuse {what} estimated above SIZE (e.g. 4G; default half the available memory)",
    )


def walker_options(p: argparse.ArgumentParser) -> None:
    """A passive walker's model, parameters, slope, gravity and ``--json``.

    The slope is resolved by ``main`` (:func:`ilc.cli.argtypes.resolve_walker_slope`), since
    ``--param slope=RAD`` may give it too.
    """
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


def animate_option(p: argparse.ArgumentParser, what: str) -> None:
    """``--animate FILE.gif``: a GIF of ``what``."""
    p.add_argument(
        "--animate",
        type=nonempty_path,
        default=None,
        metavar="FILE.gif",
        help=f"write a GIF of {what}, 8 frames per step (default: none)",
    )


def add_ilc_options(p: argparse.ArgumentParser) -> None:
    """The linear ILC problem of ``analyse`` and ``learn``: plant, law and its options."""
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
    p.add_argument("--ki", type=gain_list, default=None, help=f"I {gain}; pi, pid (default: none)")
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
    p.add_argument("--cyclic", action="store_true", help="no reset: errors carry over (eq. 5.34)")
    p.add_argument(
        "--input-convention",
        choices=("thesis", "physical"),
        default="thesis",
        help="pendulum input matrix [0, 1] (thesis, default) or [0, 1/(m L^2)]",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    memory_option(p)


def ilc_problem(args: argparse.Namespace, trials: int | None = None) -> ILCProblem:
    """The :class:`~ilc.cli.jobs.ILCProblem` of :func:`add_ilc_options`' parsed arguments."""
    from ilc.cli import jobs

    return jobs.ilc_problem(
        args.plant,
        args.law,
        args.kp,
        args.kd,
        args.samples,
        args.cyclic,
        args.input_convention,
        trials=trials,
        max_memory=args.max_memory,
        limit_name="--max-memory",
        law_options={
            "ki": args.ki,
            "gamma": args.gamma,
            "shift": args.shift,
            "q_kernel": args.q_kernel,
            "inner": args.inner_law,
            "q_weight": args.q_weight,
            "r_weight": args.r_weight,
        },
    )
