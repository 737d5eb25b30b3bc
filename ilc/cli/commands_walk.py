"""The walking subcommands ``ilc walk`` and ``ilc walk-learn``: paths checked first, the job
run, the result printed, then figures and the ``--animate`` GIF.

The GIF is drawn by :func:`ilc.plots.animation.animate_walk` from a walk recorded with its
trajectories: ``walk`` re-simulates (at most) its last :data:`ANIMATE_STEPS` steps with
recording on, ``walk-learn`` walks :data:`LEARNED_STEPS` steps with the final learned torques
from the last post-impact state. Like a figure, a failed animation never loses the printed
result: it ends the command with exit status 2 after it.
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

from ilc.cli import jobs_walk
from ilc.cli.output import finish as _finish
from ilc.cli.output import plot_dir as _plot_dir
from ilc.cli.output import write_figures as _write_figures
from ilc.core import paths
from ilc.core.jsonio import dumps
from ilc.core.progress import progress_bar
from ilc.errors import InputError

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

ANIMATE_STEPS = 10  # walk: at most the last 10 steps go into the GIF
LEARNED_STEPS = 4  # walk-learn: steps walked with the learned torques for the GIF


def _animation_path(args):
    """The checked ``--animate`` path (a writable ``.gif``), or ``None``; before computing."""
    if args.animate is None:
        return None
    path = paths.output_file(args.animate, "--animate")
    if path.suffix.lower() != ".gif":
        raise InputError(f"--animate must name a .gif file, got {args.animate!r}")
    try:
        from ilc.plots import animation  # noqa: F401
    except ImportError as exc:
        raise InputError(
            f"--animate needs ilc.plots.animation, which cannot be loaded: {exc}"
        ) from None
    return path


def _write_animation(out, model: WalkerModel, walk, params, path, title):
    """``out["animation"]`` = the GIF of ``walk``; a failure is returned (as for figures)."""
    from ilc.plots import animation

    if not walk.steps:
        out["animation"] = None
        return f"--animate: no completed step to animate, {path} not written"
    try:
        written = animation.animate_walk(model, walk, params, path, title=title)
    except (InputError, OSError) as exc:
        out["animation"] = None
        return str(exc)
    out["animation"] = str(written)
    return None


def _errors(*errors):
    return "; ".join(e for e in errors if e) or None


def cmd_walk(args) -> int:
    """``ilc walk``: passive walking of a walker, a table of steps, optional figures and
    animation.

    Returns
    -------
    int
        0, 2 for a failed figure or animation, 130 when interrupted.
    """
    from ilc.core.resources import check_budget
    from ilc.sim.hybrid import SimulationOptions, walk_memory_bytes

    if args.rtol is not None and (args.plot_dir is not None or args.animate is not None):
        raise InputError(
            "--plot-dir and --animate record trajectories, which the fixed-step RK4 does: "
            "drop --rtol for figures"
        )
    plot_dir = _plot_dir(args)
    gif = _animation_path(args)
    robot = jobs_walk.walker(args.model)
    options = SimulationOptions(record_trajectory=plot_dir is not None, rtol=args.rtol)
    check_budget(
        walk_memory_bytes(robot, args.steps, options, args.keep),
        f"a walk of {args.steps} steps",
        args.max_memory,
        hint="use --keep last:N",
        limit_name="--max-memory",
    )
    show = progress_bar("walk") if args.steps >= 500 else None
    result = jobs_walk.walk_job(
        args.slope_deg,
        args.steps,
        args.x0,
        args.g,
        model=args.model,
        params=dict(args.param or []),
        keep=args.keep,
        roughness=args.terrain_roughness,
        seed=args.seed,
        record=plot_dir is not None,
        max_memory=args.max_memory,
        rtol=args.rtol,
        progress=None if show is None else (lambda k: show(k + 1, args.steps)),
    )
    out = result.to_json()
    figure_error = _walk_figures(out, robot, result, plot_dir, args.slope_deg)
    if gif is not None:
        figure_error = _errors(figure_error, _walk_animation(out, robot, result, args, gif))
    if args.json:
        print(dumps(out, indent=2))
    else:
        _print_walk(result)
    status = _finish("walk", out, figure_error, args.json)
    if status is not None:
        return status
    if result.interrupted:
        print(f"ilc walk: interrupted after {result.walk.steps_completed} steps", file=sys.stderr)
        return 130
    return 0


def _walk_figures(out, robot: WalkerModel, result, plot_dir, slope_deg: float):
    """``ilc walk --plot-dir``: stick diagram and phase portraits; returns a failure."""
    if plot_dir is None or not result.walk.steps:
        return None
    from ilc import plots

    tag = f"slope {slope_deg:g} deg"
    n = len(result.walk.steps)
    return _write_figures(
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
    from ilc.sim.hybrid import SimulationOptions, walk

    last = result.walk.steps[-ANIMATE_STEPS:]
    recorded = last and last[0].x_start is not None
    clip = (
        walk(
            robot,
            last[0].x_start,
            len(last),
            params=jobs_walk.walker_params(args.slope_deg, args.g, robot, dict(args.param or [])),
            options=SimulationOptions(record_trajectory=True),
        )
        if recorded
        else result.walk
    )
    return _write_animation(
        out,
        robot,
        clip,
        result.params,
        gif,
        f"Passive {robot.name}, slope {args.slope_deg:g} deg, last {len(clip.steps)} steps",
    )


def _print_walk(result) -> None:
    """The text table of a walk's steps and how it ended."""
    print(
        f"{'step':>4} {'t_impact (s)':>12} {'length (m)':>10} {'E lost (J)':>10}  post-impact state"
    )
    for s in result.walk.steps:
        print(
            f"{s.index:>4} {s.t_impact:>12.6f} {s.step_length:>10.5f} "
            f"{sum(e.energy_lost for e in s.events):>10.5f}  "
            + " ".join(f"{v:+.6f}" for v in s.x_post)
        )
    if result.fell:
        print(f"fell: {result.walk.fall}")
    else:
        print(f"completed {result.walk.steps_completed} steps without a fall")


def learned_walk(
    model: WalkerModel, result, mass_error: float = 0.0, steps: int = LEARNED_STEPS, params=None
):
    """``steps`` steps with the final learned torques from the last post-impact state, with
    trajectories (``result`` from ``run(..., keep_run=True)``).

    pd: the last step's torque samples held (``ZeroOrderHold(..., after="hold")``), with the
    feedback the run ended with (``result.learned_input``), on flat ground; d-impulse: the
    last impulse, on the slope it was learned on. Returns the ``WalkResult`` and the
    parameters it was walked with.
    """
    from ilc.sim.hybrid import SimulationOptions, walk
    from ilc.sim.inputs import Impulse, ZeroOrderHold
    from ilc.walker.run.setup import true_params

    run = result.run
    params = true_params(model, mass_error, params)
    if result.method == "pd":
        x0, slope = run.x0[-1], 0.0
        inputs = result.learned_input or ZeroOrderHold(
            run.u[-1], result.reference.sample_time, after="hold"
        )
    else:
        x0, slope = run.post_impact[-1], math.radians(result.slope_deg or 0.0)
        inputs = Impulse(result.final_torque)
    params = dict(params, slope=slope)
    recorded = walk(
        model, x0, steps, inputs, params, options=SimulationOptions(record_trajectory=True)
    )
    return recorded, model.params(**params)


def cmd_walk_learn(args) -> int:
    """``ilc walk-learn``: cyclic ILC teaches a walker to walk (thesis chapter 6).

    Returns
    -------
    int
        0, 1 after a fall or divergence, 2 for a failed figure, 130 when interrupted.
    """
    import generated
    from ilc.cli.walk_learn_args import walk_learn_spec
    from ilc.walker.run import Interrupted, run_spec

    model = generated.get(args.model)
    spec = walk_learn_spec(args, model)
    model.param_vector(**spec.params)  # names and ranges, before any computation
    plot_dir = _plot_dir(args)
    if args.checkpoint is not None:
        paths.output_file(args.checkpoint, "--checkpoint")
    gif = _animation_path(args)
    try:
        result = run_spec(
            model,
            spec,
            checkpoint=args.checkpoint,
            progress=True,
            keep_run=plot_dir is not None or gif is not None,
            max_memory=args.max_memory,
            log=lambda text: print(f"ilc walk-learn: {text}", file=sys.stderr),
        )
    except Interrupted as exc:
        print(f"ilc walk-learn: {exc}", file=sys.stderr)
        return 130
    out = result.to_json()
    figure_error = _walk_learn_figures(out, model, result, plot_dir, spec.params)
    if gif is not None:
        error = _learned_animation(out, model, result, args, gif)
        figure_error = _errors(figure_error, error)
    if args.json:
        print(dumps(out))
    else:
        print_walk_learn(args.method, result)
    status = _finish("walk-learn", out, figure_error, args.json)
    if status is not None:
        return status
    return _walk_learn_status(result)


def _walk_learn_figures(out, model: WalkerModel, result, plot_dir, params):
    """``--plot-dir``: chapter 6's figures for a walker that declares impulse learning (the
    compass gait), the learning figures for any other; returns a failure, if any."""
    if plot_dir is None:
        return None
    if not result.steps_completed:
        return "--plot-dir: no learning step completed, nothing to draw"
    from ilc.experiments.chapter6.figures import plot_walk_learn
    from ilc.experiments.learning.figures import walker_learning_figures

    def figures():
        if model.learning.impulse_learning:  # chapter 6's figures (both methods)
            return plot_walk_learn(result, plot_dir)
        return walker_learning_figures(model, result, plot_dir, params)

    return _write_figures(out, figures)


def _learned_animation(out, model: WalkerModel, result, args, gif):
    """``--animate``: the learned torques walked, as a GIF; returns a failure, if any."""
    if not result.steps_completed:
        out["animation"] = None
        return "--animate: no learning step completed"
    clip, walked = learned_walk(model, result, args.mass_error, params=dict(args.param or []))
    return _write_animation(
        out,
        model,
        clip,
        walked,
        gif,
        f"walk-learn {args.method}: learned torques, {len(clip.steps)} steps",
    )


def _walk_learn_status(result) -> int:
    """The exit status of a finished run (after a warning about an expanding loop)."""
    radius = getattr(result, "learning_operator_spectral_radius", None)
    if radius is not None and radius > 1:
        print(
            f"ilc walk-learn: warning: the linearised learning loop has spectral radius "
            f"{radius:.5f} > 1; learning is not expected to converge",
            file=sys.stderr,
        )
    if result.fell or result.diverged:
        print(
            f"ilc walk-learn: {result.message or 'the walker fell: ' + str(result.fall_reason)}",
            file=sys.stderr,
        )
        return 1
    return 0


def print_walk_learn(method: str, r) -> None:
    """The text summary of a walk-learn result, saying what ``converged`` is about."""
    rms = r.rms_state_error
    print(
        f"{method}: {r.steps_completed} steps, fell: {r.fell}"
        + (f" ({r.fall_reason})" if r.fell else "")
    )
    if len(rms):
        print(f"RMS state error: first {rms[0]:.3e}, last {rms[-1]:.3e}")
    if getattr(r, "final_torque", None) is not None:
        print(f"final torque (impulse, N m s): {r.final_torque}")
    if getattr(r, "final_rms_input_error", None) is not None:
        print(
            f"final RMS input error: {r.final_rms_input_error:.3e}; learning operator spectral "
            f"radius {r.learning_operator_spectral_radius:.4f}"
        )
    if r.fixed_point_multipliers:
        print(
            "learned gait multipliers: "
            + ", ".join(f"{complex(*m):.4f}" for m in r.fixed_point_multipliers)
        )
    if r.converged_what == "torques":
        if not r.converged:
            print("converged: False (torques: they have not settled)")
        elif len(rms) and rms[-1] < 1e-8:
            print("converged: torques (to the reference gait x*)")
        else:
            print("converged: torques (to a periodic gait that differs from x*)")
            print(
                "  the learned impulses settled and the walker repeats one gait; the RMS state "
                "error is its distance from the reference x*, which this method does not drive "
                "to zero"
            )
    elif r.converged_what:
        test = "fell by 1e4 to below 1e-8" if r.converged else "did not fall by 1e4 to below 1e-8"
        print(f"converged: {r.converged} ({r.converged_what}: {test})")
    else:
        print(f"converged: {r.converged}")
