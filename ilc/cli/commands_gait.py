"""``ilc optimise-gait``: a periodic gait of any walker by collocation and IPOPT.

Output paths (``--out``, ``--plot-dir``) are checked before the solve. The JSON is
:meth:`ilc.gait.GaitResult.to_json`; ``--out`` saves the same JSON, which
:meth:`ilc.gait.GaitResult.load` reads back (and checks against its model). Exit status: 0
converged and replayed, 1 not converged or falling on replay (the result is still printed),
2 bad input or infeasible targets (IPOPT's status in the one-line message).
"""

from __future__ import annotations

import sys

from ilc.cli import jobs_walk
from ilc.cli.argtypes import (
    add_model_options,
    add_subcommand,
    memory_size,
    nonempty_path,
    positive_float,
    positive_int,
)
from ilc.cli.output import finish as _finish
from ilc.cli.output import plot_dir as _plot_dir
from ilc.cli.output import write_figures as _write_figures
from ilc.core import paths
from ilc.core.jsonio import dumps


def cmd_optimise_gait(args) -> int:
    """``ilc optimise-gait``: targets, cost and intervals from the arguments; see above."""
    from ilc.gait import GaitOptions, GaitTargets, optimise_gait

    out_file = None if args.out is None else paths.output_file(args.out, "--out")
    plot_dir = _plot_dir(args)
    robot = jobs_walk.walker(args.model)
    params = dict(args.param or [])
    robot.param_vector(**params)
    targets = GaitTargets(period=args.period, step_length=args.step_length, speed=args.speed)
    options = GaitOptions(intervals=args.intervals, cost=args.cost)
    result = optimise_gait(robot, params, targets, options, max_memory=args.max_memory)
    out = result.to_json()
    if out_file is not None:
        result.save(out_file)
        out["saved"] = str(out_file)
    figure_error = None
    if plot_dir is not None:
        from ilc.plots.gait import gait_figures

        paths.ensure_dir(plot_dir, "--plot-dir")
        tag = f"{robot.name}, T = {result.period:.3g} s, L = {result.step_length:.3g} m"
        figure_error = _write_figures(out, lambda: gait_figures(robot, result, plot_dir, tag))
    if args.json:
        print(dumps(out, indent=2))
    else:
        state = "converged" if result.converged else f"NOT converged ({result.status})"
        print(
            f"{robot.name}: {state} in {result.iterations} iterations, {result.solve_time_s:.2f} s"
        )
        print(
            f"cost ({result.cost_name}) {result.cost:.6g}, period {result.period:.6f} s, "
            f"step length {result.step_length:.6f} m, cost of transport "
            f"{result.cost_of_transport:.4g}, replay error {result.replay_error:.2e}"
        )
        print("start state x0: " + " ".join(f"{v:+.6f}" for v in result.x0))
        if out_file is not None:
            print(f"saved {out_file}")
    status = _finish("optimise-gait", out, figure_error, args.json)
    if status:
        return status
    if result.converged and not result.replays:
        print(
            "ilc optimise-gait: the optimised gait falls when the simulator replays it "
            "(replay_error inf): not usable as a reference",
            file=sys.stderr,
        )
    return 0 if result.converged and result.replays else 1


def add_parser(sub) -> None:
    """The ``optimise-gait`` subcommand and its options."""
    p = add_subcommand(
        sub,
        "optimise-gait",
        "a periodic gait of any walker by collocation through its impacts (IPOPT)",
        "Targets: --period and --step-length, or --speed. Prints the gait; --out saves it.",
    )
    add_model_options(p)
    p.add_argument(
        "--period",
        type=positive_float,
        default=None,
        help="step period (s) (default: free, with --speed)",
    )
    p.add_argument(
        "--step-length",
        type=positive_float,
        default=None,
        help="step length (m) (default: free, with --speed)",
    )
    p.add_argument(
        "--speed",
        type=positive_float,
        default=None,
        help="mean speed (m/s) (default: none; or --period and --step-length)",
    )
    p.add_argument(
        "--cost",
        choices=("torque-squared", "cost-of-transport"),
        default="torque-squared",
        help="torque-squared: integral of |u|^2 dt per period; cost-of-transport: positive "
        "work over m g times the distance (default torque-squared)",
    )
    p.add_argument(
        "--intervals",
        type=positive_int,
        default=20,
        help="collocation intervals per phase (default 20)",
    )
    p.add_argument(
        "--out", type=nonempty_path, default=None, help="save the gait as JSON (default: none)"
    )
    p.add_argument(
        "--plot-dir",
        type=nonempty_path,
        default=None,
        help="write torques, joint angles, a stick diagram and phase portraits here "
        "(default: no figures)",
    )
    p.add_argument(
        "--max-memory",
        type=memory_size,
        default=None,
        metavar="SIZE",
        help="refuse an NLP estimated above SIZE (e.g. 4G; default half the available memory)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_optimise_gait)
