"""``ilc analyse``: eigen-analysis and transient growth of a law's error operator."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

from ilc.cli.argtypes import add_subcommand, positive_int
from ilc.cli.options import add_ilc_options, example_plant, ilc_problem, laws_text
from ilc.core.jsonio import dumps
from ilc.core.progress import progress_bar

NAME = "analyse"
SUMMARY = "eigen-analysis of a law's error operator (chapters 4-5)"
ORDER = 70
_PLANT = example_plant()  # a plant a model declares, so that the example cannot go stale
EXAMPLES = [
    f"ilc analyse --plant {_PLANT.name} --law d --kd {_PLANT.gain_example}",
    "ilc analyse --plant siso --law q-filter --inner-law d --kd 0.5 --samples 5000",
]
LARGE = 300  # operators of M p >= LARGE report their stages and progress on stderr


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc analyse`` to the subparsers ``sub``."""
    p = add_subcommand(
        sub,
        NAME,
        SUMMARY,
        "Large operators (M p >= 300) report their stages and a progress bar on stderr.",
        laws_text(),
        examples=EXAMPLES,
    )
    add_ilc_options(p)
    p.add_argument(
        "--max-power", type=positive_int, default=3000, help="powers for the transient growth"
    )
    p.set_defaults(func=run)
    return p


def _stage_log(label: str) -> Callable[[str], None]:
    """``log(text)`` printing ``[label] text (at T s)`` on stderr, T since the first stage."""
    start = []

    def log(text: str) -> None:
        start[:] = start or [time.perf_counter()]
        print(f"[{label}] {text} (at {time.perf_counter() - start[0]:.1f} s)", file=sys.stderr)

    return log


def run(args: argparse.Namespace) -> int:
    """``ilc analyse``: the analysis (:func:`ilc.cli.linear_ilc.analyse_job`), as text or JSON."""
    from ilc.cli import linear_ilc

    problem = ilc_problem(args)
    large = problem.samples * problem.plant.p >= LARGE
    result = linear_ilc.analyse_job(
        problem,
        args.max_power,
        log=_stage_log(NAME) if large else None,
        progress=progress_bar("analyse: transient growth") if large else None,
    )
    out, rep = result.to_json(), result.report
    if args.json:
        print(dumps(out, indent=2))
        return 0
    rows, cols = result.operator_shape
    print(
        f"{problem.law.name} on {problem.plant.name}, M = {problem.samples}, "
        f"{'cyclic' if problem.cyclic else 'reset'}: operator {rows} x {cols}"
    )
    print(
        f"spectral radius {rep.spectral_radius:.6f}   sigma_max {rep.sigma_max:.6f}   "
        f"|l2/l1| {rep.second_ratio:.6f}"
    )
    print("largest eigenvalues: " + ", ".join(f"{complex(*e):.6f}" for e in out["eigenvalues"][:5]))
    growth = result.transient_growth
    print(
        f"transient growth max ||T^k|| = {growth['max_norm']:.4g} at k = {growth['at_power']} "
        f"({growth['method']}); eigenvector condition {rep.eigenvector_condition:.3g}"
    )
    if result.theorem_5_1_distance is not None:
        print(
            f"distance of the dominant eigenvector from eq. 5.15: {result.theorem_5_1_distance:.3g}"
        )
    return 0
