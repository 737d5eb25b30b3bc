"""The plan of each ``ilc sweep`` kind (``gains``, ``walk-gains``, ``uncertainty``) from its
parsed arguments: ``(kind, settings, points, fn)``, every setting checked before a point runs.

``settings`` is what every point shares (written into the results file, so that a restart of
the same command resumes it), ``points`` the grid or Monte Carlo coordinates, ``fn`` the
function one point runs (:mod:`ilc.sweep.linear`, :mod:`ilc.sweep.walking`,
:mod:`ilc.sweep.uncertainty`).
"""

from __future__ import annotations

from ilc.errors import InputError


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
