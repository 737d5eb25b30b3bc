"""``ilc learn``: simulated ILC trials of a law, reset or cyclic, with optional figures."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from ilc.cli.argtypes import add_subcommand, nonempty_path, positive_int
from ilc.cli.options import add_ilc_options, example_plant, ilc_problem, laws_text
from ilc.cli.output import finish, interrupts_deferred, plot_dir, write_figures
from ilc.core import jsonio
from ilc.core.progress import progress_bar

if TYPE_CHECKING:
    from pathlib import Path

    from ilc.cli.linear_ilc import ILCProblem, LearnJobResult

NAME = "learn"
SUMMARY = "simulate ILC trials, with reset or cyclic"
ORDER = 80
_PLANT = example_plant()  # a plant a model declares, so that the example cannot go stale
EXAMPLES = [
    f"ilc learn --plant {_PLANT.name} --law d --kd {_PLANT.gain_example} --trials 50",
    "ilc learn --plant siso --law norm-optimal --r-weight 0.01 --trials 20 --plot-dir figs",
]
PROGRESS_TRIALS = 20000  # runs of this many trials show a progress bar


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc learn`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY, epilog=laws_text(), examples=EXAMPLES)
    add_ilc_options(p)
    p.add_argument("--trials", type=positive_int, required=True, help="number of trials")
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write RMS and tracking figures here (default: no figures)",
    )
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc learn``: the run (:func:`ilc.cli.linear_ilc.learn_job`), RMS errors, optional figures.

    Returns 1 when learning diverged (the trials up to the divergence are still printed).
    """
    from ilc.cli import linear_ilc

    figures_dir = plot_dir(args)
    problem = ilc_problem(args, trials=args.trials)
    show = progress_bar(NAME) if args.trials >= PROGRESS_TRIALS else None
    result = linear_ilc.learn_job(
        problem,
        args.trials,
        max_memory=args.max_memory,
        progress=None if show is None else (lambda k, _: show(k + 1, args.trials)),
    )
    hist = result.history
    out = result.summary() if args.json else {}
    figure_error = None
    if figures_dir is not None:
        figure_error = write_figures(out, lambda: _figures(result, figures_dir))
    with interrupts_deferred() as stopped:
        if args.json:  # the RMS errors in chunks, not as lists of floats (memory)
            jsonio.write(out, sys.stdout.write)
            sys.stdout.write("\n")
        else:
            _print_rms(problem, result)
    status = finish(NAME, out, figure_error, args.json)
    if status is not None:
        return status
    if stopped():
        print(f"ilc {NAME}: interrupted while printing (the output is complete)", file=sys.stderr)
        return 130
    if result.diverged:
        print(f"ilc learn: {hist.message}", file=sys.stderr)
        return 1
    return 0


def _figures(result: LearnJobResult, figures_dir: Path) -> list[Path]:
    """The RMS errors per trial and the last trial's tracking, in ``figures_dir``."""
    from ilc import plots

    hist, problem = result.history, result.problem
    name = f"{problem.law.name}, {problem.plant.name}"
    return [
        plots.series(
            {"input": hist.rms_input_error, "state": hist.rms_state_error},
            figures_dir / "learn_rms.png",
            f"RMS errors: {name}",
            "trial",
            "RMS error",
            logy=True,
        ),
        plots.tracking(
            hist, figures_dir / "learn_tracking.png", f"Tracking after {hist.trials} trials"
        ),
    ]


def _print_rms(problem: ILCProblem, result: LearnJobResult) -> None:
    """The run's header and the RMS errors of four trials (first, 10 %, half, last)."""
    hist = result.history
    k = hist.trials
    print(
        f"{problem.law.name} on {problem.plant.name}, M = {problem.samples}, "
        f"{'cyclic' if problem.cyclic else 'reset'}, {k} trials"
    )
    for i in sorted({0, k // 10, k // 2, k - 1}):
        print(
            f"  trial {i + 1:>6}: RMS input error {hist.rms_input_error[i]:.3e}, "
            f"RMS state error {hist.rms_state_error[i]:.3e}"
        )
