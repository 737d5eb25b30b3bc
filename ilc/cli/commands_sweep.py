"""``ilc sweep gains|walk-gains|uncertainty`` and ``ilc plot-sweep``: many independent runs.

Each sweep builds its points, checks its settings and output path before computing anything
(by preparing its first point's problem), then runs the points on local processes or a Dask
cluster (:func:`ilc.sweep.run.run_sweep`), streaming rows to a Parquet file that a restart of
the same command resumes. ``plot-sweep`` draws a results file without running anything.
"""

from __future__ import annotations

import sys

from ilc.cli.argtypes import (
    add_subcommand,
    nonempty_path,
    param_assignment,
    positive_int,
    tolerance,
)
from ilc.cli.walk_learn_args import feedback_gains
from ilc.core.jsonio import dumps
from ilc.core.progress import progress_bar
from ilc.errors import InputError

EXECUTORS = ("local", "dask")


def _grid(text):
    """A grid axis as the command line gives it (parsed later, to name the flag)."""
    return str(text)


def add_parser(sub) -> None:
    """The ``sweep`` subcommands and ``plot-sweep``."""
    from generated import default_model

    p = add_subcommand(
        sub,
        "sweep",
        "many independent runs on local processes or a Dask cluster, streamed to Parquet",
        "Grids: a comma list (0.5,1,2) or start:stop:num (0:2:21, inclusive). A sweep "
        "started again with the same command skips the points its file already holds.",
    )
    kinds = p.add_subparsers(dest="sweep_kind", required=True, metavar="KIND")
    g = add_subcommand(kinds, "gains", "linear ILC stability maps over a (kp, kd) grid")
    from ilc.learn.plants import MODEL_PREFIX, plant_names

    g.add_argument(
        "--plant",
        required=True,
        help=f"{', '.join(plant_names())}, or {MODEL_PREFIX}NAME (linearised)",
    )
    g.add_argument("--sample-time", type=float, default=None, help="model:NAME: its Ts (s)")
    g.add_argument("--law", default="pd", help="the update law (ilc laws)")
    g.add_argument("--kp", type=_grid, required=True, help="kp scales: the gain k [1, ..., 1]")
    g.add_argument("--kd", type=_grid, required=True, help="kd scales, likewise")
    g.add_argument("--samples", type=positive_int, default=20, help="samples per trial M")
    g.add_argument("--cyclic", action="store_true", help="cyclic (no reset between trials)")
    g.add_argument("--input-convention", choices=("thesis", "physical"), default="thesis")
    g.add_argument("--max-power", type=positive_int, default=3000, help="transient growth k")
    w = add_subcommand(kinds, "walk-gains", "walk-learn over a grid of gain scalings")
    w.add_argument("--model", default=default_model(), help="any walker with inputs")
    w.add_argument("--kp-scale", type=_grid, required=True, help="scales of the designed Kp")
    w.add_argument("--kd-scale", type=_grid, required=True, help="scales of the designed Kd")
    w.add_argument("--steps", type=positive_int, required=True, help="learning steps per point")
    w.add_argument("--rtol", type=tolerance, default=None, help="error-controlled trials")
    w.add_argument("--reference", default=None, help="pd (compass gait), optimised or FILE")
    w.add_argument("--period", type=float, default=None, help="--reference optimised: T (s)")
    w.add_argument("--step-length", type=float, default=None, help="... and L (m)")
    w.add_argument(
        "--feedback-gains",
        type=feedback_gains,
        default=None,
        metavar="none|lqr|KP,KD",
        help="feedback about the reference (default none for the compass gait, lqr otherwise)",
    )
    u = add_subcommand(kinds, "uncertainty", "passive gaits and learning on perturbed robots")
    u.add_argument("--model", default=default_model(), help="any walker")
    u.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH",
        help="a parameter's range, relative (m_h=-20%%:+20%%) or absolute (m=4:6)",
    )
    u.add_argument("--points", type=positive_int, default=None, help="Monte Carlo points")
    u.add_argument("--grid", type=positive_int, default=None, help="grid points per parameter")
    u.add_argument("--seed", type=int, default=0, help="Monte Carlo and rough-ground seed")
    u.add_argument("--terrain-roughness", type=_grid, default="0", help="roughness values (m)")
    u.add_argument("--steps", type=int, default=400, help="learning steps (0: passive only)")
    u.add_argument("--slope-deg", type=float, default=-3.0, help="the passive gait's slope")
    for q in (g, w, u):
        q.add_argument("--out", type=nonempty_path, required=True, help="results (.parquet)")
        q.add_argument("--executor", choices=EXECUTORS, default="local")
        q.add_argument("--scheduler", default=None, help="dask: join tcp://HOST:PORT")
        q.add_argument("--workers", type=positive_int, default=None, help="processes")
        q.add_argument("--json", action="store_true", help="print the summary as JSON")
        if q is not g:
            q.add_argument("--param", type=param_assignment, action="append", default=None)
    p.set_defaults(func=cmd_sweep)

    pl = add_subcommand(sub, "plot-sweep", "heat map or scatter plot of a sweep's results")
    pl.add_argument("file", type=nonempty_path, help="a results file of ilc sweep")
    pl.add_argument("--out", type=nonempty_path, required=True, help="the figure (.png)")
    pl.add_argument("--x", default=None, help="the x column (default: the first coordinate)")
    pl.add_argument("--y", default=None, help="the y column (default: the second coordinate)")
    pl.add_argument("--z", default=None, help="the colour column (default by kind)")
    pl.set_defaults(func=cmd_plot_sweep)


def sweep_plan(args):
    """``(kind, settings, points, fn)`` of the parsed arguments, checked."""
    from ilc.sweep import grid

    if args.executor == "local" and args.scheduler is not None:
        raise InputError("--scheduler goes with --executor dask")
    kind = args.sweep_kind
    if kind == "gains":
        from ilc.sweep.linear import gains_point, law_gains, linear_settings

        settings = linear_settings(
            args.plant,
            args.law,
            args.samples,
            args.cyclic,
            args.input_convention,
            args.sample_time,
            max_power=args.max_power,
        )
        axes = {"kp": grid.parse_values(args.kp, "--kp"), "kd": grid.parse_values(args.kd, "--kd")}
        for gain in ("kp", "kd"):
            if gain not in law_gains(settings) and len(axes[gain]) > 1:
                raise InputError(f"law {args.law} takes no {gain}: give --{gain} one value")
        return kind, settings, grid.grid_points(axes), gains_point
    params = dict(args.param or [])
    if kind == "walk-gains":
        return _walk_gains_plan(args, params)
    return _uncertainty_plan(args, params)


def _walk_gains_plan(args, params):
    """``sweep walk-gains``: walk-learn's spec for the walker (eq. 6.4's law) over a grid."""
    import generated
    from ilc.sweep import grid
    from ilc.sweep.walking import walk_gains_point, walk_settings
    from ilc.walker.run.spec import WalkLearnSpec

    axes = {
        "kp_scale": grid.parse_values(args.kp_scale, "--kp-scale"),
        "kd_scale": grid.parse_values(args.kd_scale, "--kd-scale"),
    }
    robot = generated.get(args.model)
    if not robot.is_walker or not robot.n_u:
        raise InputError(f"walk-gains needs a walker with inputs; {args.model} is not one")
    spec = WalkLearnSpec.defaults_for(  # walk-learn's defaults, with eq. 6.4's law
        robot,
        law="pdm",
        reference=args.reference,
        period=args.period,
        step_length=args.step_length,
        feedback=args.feedback_gains,
        rtol=args.rtol,
        steps=args.steps,
        params=params,
    )
    settings = walk_settings(args.model, args.steps, spec, params)
    return "walk-gains", settings, grid.grid_points(axes), walk_gains_point


def _uncertainty_plan(args, params):
    """``sweep uncertainty``: perturbed robots (Monte Carlo or a grid) times roughness."""
    import generated
    from ilc.sweep import grid
    from ilc.sweep.uncertainty import ROUGHNESS, uncertainty_point, uncertainty_settings

    if args.steps < 0:
        raise InputError(f"--steps must be >= 0, got {args.steps}")
    if (args.points is None) == (args.grid is None) and args.vary:
        raise InputError("give either --points N (Monte Carlo) or --grid N (per parameter)")
    robot = generated.get(args.model)
    nominal = robot.params(**params)
    variations = [grid.parse_variation(text, nominal) for text in args.vary]
    roughness = grid.parse_values(args.terrain_roughness, "--terrain-roughness")
    if any(h < 0 for h in roughness):
        raise InputError("--terrain-roughness values must be >= 0")
    if not variations:
        robots = [{}]
    elif args.points is not None:
        robots = grid.monte_carlo_points(variations, args.points, args.seed)
    else:
        import numpy as np

        axes = {name: list(np.linspace(lo, hi, args.grid)) for name, lo, hi in variations}
        robots = grid.grid_points(axes)
    points = [dict(r, **{ROUGHNESS: h}) for h in roughness for r in robots]
    settings = uncertainty_settings(args.model, args.steps, args.slope_deg, args.seed)
    settings["params"] = params
    return "uncertainty", settings, points, uncertainty_point


def cmd_sweep(args) -> int:
    """``ilc sweep KIND``: run (or resume) the sweep; 0 when it finished, 130 if interrupted."""
    from ilc.sweep.run import run_sweep

    kind, settings, points, fn = sweep_plan(args)
    show = progress_bar(f"sweep {kind}")

    def progress(done, failed, total, rate):
        show(done, total, f"failed {failed}  {rate:.2f} points/s")

    try:
        result = run_sweep(
            kind,
            settings,
            points,
            fn,
            args.out,
            executor=args.executor,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=progress,
        )
    except KeyboardInterrupt:
        print(f"ilc sweep: interrupted; run the same command to resume {args.out}", file=sys.stderr)
        return 130
    out = result.to_json()
    if args.json:
        print(dumps(out, indent=2))
    else:
        print(
            f"{kind}: {out['done']} of {out['points']} points in {args.out} "
            f"({out.get('skipped', 0)} resumed, {out['failed']} failed)"
        )
    return 0


def cmd_plot_sweep(args) -> int:
    """``ilc plot-sweep FILE --out PNG``: the figure of a finished (or partial) sweep."""
    from ilc.plots.sweep import plot_sweep
    from ilc.sweep.store import read_sweep

    settings, table = read_sweep(args.file)
    path = plot_sweep(settings, table.to_pylist(), args.out, args.x, args.y, args.z)
    print(f"wrote {path}")
    return 0
