"""``ilc walk``: passive walking of any walker: the parser, and the handler that checks the
output paths, walks (:func:`ilc.cli.passive_walks.walk_job`), prints the table of steps, then
draws the figures and the ``--animate`` GIF.

The GIF re-simulates (at most) the last :data:`ANIMATE_STEPS` steps with their trajectories
recorded (:func:`ilc.plots.animation.animate_walk`).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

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
from ilc.cli.output import (
    animation_path,
    finish,
    interrupts_deferred,
    join_errors,
    plot_dir,
    write_animation,
    write_figures,
)
from ilc.core import jsonio
from ilc.errors import InputError

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

NAME = "walk"
SUMMARY = "passive walking of any walker (the compass gait of thesis chapter 3 by default)"
ORDER = 20
ANIMATE_STEPS = 10  # at most the last 10 steps go into the GIF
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
    """``ilc walk``: passive walking of a walker, a table of steps, optional figures and
    animation.

    The steps are printed (or written as JSON) one at a time, so that the output needs no
    more memory than a step; an interrupt while they are printed ends the output validly
    with the steps printed so far (JSON: ``"interrupted": true``), and draws no figure.

    Returns
    -------
    int
        0, 1 for a fall (its steps are printed), 2 for a failed figure or animation, 130 when
        interrupted.
    """
    from ilc.cli.walkers import walker

    if args.rtol is not None and (args.plot_dir is not None or args.animate is not None):
        raise InputError(
            "--plot-dir and --animate record trajectories, which the fixed-step RK4 does: "
            "drop --rtol for figures"
        )
    figures_dir = plot_dir(args)
    gif = animation_path(args)
    robot = walker(args.model)
    result = _walk(args, robot, record=figures_dir is not None)
    with interrupts_deferred() as stopped:
        out, figure_error, printed = _output(args, robot, result, figures_dir, gif, stopped)
    status = finish(NAME, out, figure_error, args.json)
    if status is not None:
        return status
    return _status(result, printed, stopped())


def _output(args, robot: WalkerModel, result, figures_dir, gif, stopped):
    """Print the steps (a table or JSON) until ``stopped()``, then draw the figures unless
    stopped; returns the record of figures, a figure failure and the steps printed."""
    out: dict = {}
    failure: list[str | None] = [None]
    printed = [0]

    def figures() -> None:
        if stopped():
            return
        failure[0] = _walk_figures(out, robot, result, figures_dir, args.slope_deg)
        if gif is not None:
            failure[0] = join_errors(failure[0], _walk_animation(out, robot, result, args, gif))

    def steps(records):
        for record in records:
            if stopped():
                break
            yield record
            printed[0] += 1
        if stopped():
            out["interrupted"] = True
        figures()

    if args.json:
        out.update(result.summary(steps(result.step_records())))
        out.update({"figures": []} if figures_dir is not None else {})
        out.update({"animation": None} if gif is not None else {})
        jsonio.write(out, sys.stdout.write, indent=2)
        sys.stdout.write("\n")
    else:
        for _ in steps(_walk_lines(result)):
            pass
    return out, failure[0], printed[0]


def _status(result, printed: int, stopped: bool) -> int:
    """130 when interrupted (walking or printing), 1 after a fall, else 0; says which."""
    kept = len(result.walk.steps)
    if stopped:
        print(
            f"ilc walk: interrupted while printing, after {printed} of {kept} steps",
            file=sys.stderr,
        )
        return 130
    if result.interrupted:
        print(f"ilc walk: interrupted after {result.walk.steps_completed} steps", file=sys.stderr)
        return 130
    if result.fell:
        print(f"ilc walk: the walker fell: {result.walk.fall}", file=sys.stderr)
        return 1
    return 0


def _walk(args: argparse.Namespace, robot: WalkerModel, record: bool):
    """The walk's memory checked against ``--max-memory``, then the walk (with a progress bar
    from 500 steps)."""
    from ilc.cli import passive_walks
    from ilc.core.progress import progress_bar
    from ilc.core.resources import check_budget
    from ilc.sim.hybrid import SimulationOptions, walk_memory_bytes

    options = SimulationOptions(record_trajectory=record, rtol=args.rtol)
    check_budget(
        walk_memory_bytes(robot, args.steps, options, args.keep),
        f"a walk of {args.steps} steps",
        args.max_memory,
        hint="use --keep last:N",
        limit_name="--max-memory",
    )
    show = progress_bar("walk") if args.steps >= 500 else None
    return passive_walks.walk_job(
        args.slope_deg,
        args.steps,
        args.x0,
        args.g,
        model=args.model,
        params=dict(args.param or []),
        keep=args.keep,
        roughness=args.terrain_roughness,
        seed=args.seed,
        record=record,
        max_memory=args.max_memory,
        rtol=args.rtol,
        progress=None if show is None else (lambda k: show(k + 1, args.steps)),
    )


def _walk_figures(out, robot: WalkerModel, result, plot_dir, slope_deg: float):
    """``ilc walk --plot-dir``: stick diagram and phase portraits; returns a failure."""
    if plot_dir is None or not result.walk.steps:
        return None
    from ilc import plots

    tag = f"slope {slope_deg:g} deg"
    n = len(result.walk.steps)
    return write_figures(
        out,
        lambda: [
            plots.stick_diagram(
                robot,
                result.walk,
                result.params,
                plot_dir / "walk_stick.png",
                f"Passive {robot.name}, {tag}, {n} steps",
            ),
            plots.phase_portrait(
                result.walk, plot_dir / "walk_phase.png", f"One leg, {tag}", n_q=robot.n_q
            ),
            plots.joint_phase_portraits(
                robot,
                result.walk,
                plot_dir / "walk_joints.png",
                f"Passive {robot.name}, every joint, {tag}, {n} steps",
            ),
        ],
    )


def _walk_animation(out, robot: WalkerModel, result, args, gif):
    """``ilc walk --animate``: the last steps re-walked with trajectories; returns a failure."""
    from ilc.cli.walkers import walker_params
    from ilc.sim.hybrid import SimulationOptions, walk

    last = result.walk.steps[-ANIMATE_STEPS:]
    recorded = last and last[0].x_start is not None
    clip = (
        walk(
            robot,
            last[0].x_start,
            len(last),
            params=walker_params(args.slope_deg, args.g, robot, dict(args.param or [])),
            options=SimulationOptions(record_trajectory=True),
        )
        if recorded
        else result.walk
    )
    return write_animation(
        out,
        robot,
        clip,
        result.params,
        gif,
        f"Passive {robot.name}, slope {args.slope_deg:g} deg, last {len(clip.steps)} steps",
    )


def _walk_lines(result):
    """The text table of a walk's steps, printed a line a step (yields after each step), and
    how it ended."""
    print(
        f"{'step':>4} {'t_impact (s)':>12} {'length (m)':>10} {'E lost (J)':>10}  post-impact state"
    )
    for s in result.walk.steps:
        print(
            f"{s.index:>4} {s.t_impact:>12.6f} {s.step_length:>10.5f} "
            f"{sum(e.energy_lost for e in s.events):>10.5f}  "
            + " ".join(f"{v:+.6f}" for v in s.x_post)
        )
        yield s
    if result.fell:
        print(f"fell: {result.walk.fall}")
    else:
        print(f"completed {result.walk.steps_completed} steps without a fall")
