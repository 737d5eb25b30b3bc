"""What each ``ilc`` subcommand does: check its output paths, run its job, print the result.

Commands compute nothing themselves: the jobs (:mod:`ilc.app.jobs`, :mod:`ilc.walker.job`,
:mod:`ilc.app.reproduce`) do. Output paths are checked before a job starts, figures are
written after its result exists, and a failed figure never loses the printed result. Exit
status: 0 done, 1 the run itself failed (a fall, divergence, a result that is not
reproduced), 2 bad input (raised as :class:`~ilc.errors.InputError`), 130 interrupted.
"""

from __future__ import annotations

import sys
from typing import Callable, Dict, List, Optional

from ilc.app import jobs
from ilc.core import paths
from ilc.core.jsonio import dumps
from ilc.core.progress import progress_bar
from ilc.errors import InputError


def _plot_dir(args):
    return None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")


def _write_figures(out: Dict, make: Callable[[], List]) -> Optional[str]:
    """``out["figures"] = make()``; a failure is returned, not raised, so that the computed
    result is still printed."""
    try:
        out["figures"] = [str(p) for p in make()]
    except (InputError, OSError) as exc:
        out["figures"] = []
        return str(exc)
    return None


def _finish(command: str, out: Dict, figure_error: Optional[str], as_json: bool) -> Optional[int]:
    """Say which figures were written (in JSON they are listed already); exit 2 if one failed."""
    if not as_json:
        for f in out.get("figures", []):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc {command}: error: {figure_error}", file=sys.stderr)
        return 2
    return None


def cmd_walk(args) -> int:
    import generated
    from ilc.core.resources import check_budget
    from ilc.sim.hybrid import SimulationOptions, walk_memory_bytes

    plot_dir = _plot_dir(args)
    options = SimulationOptions(record_trajectory=plot_dir is not None)
    check_budget(
        walk_memory_bytes(generated.compass_gait, args.steps, options, args.keep),
        f"a walk of {args.steps} steps",
        args.max_memory,
        hint="use --keep last:N",
        limit_name="--max-memory",
    )
    show = progress_bar("walk") if args.steps >= 500 else None
    result = jobs.walk_job(
        args.slope_deg,
        args.steps,
        args.x0,
        args.g,
        keep=args.keep,
        record=plot_dir is not None,
        max_memory=args.max_memory,
        progress=None if show is None else (lambda k: show(k + 1, args.steps)),
    )
    out = result.to_json()
    figure_error = None
    if plot_dir is not None and result.walk.steps:
        from ilc import plots

        tag = f"slope {args.slope_deg:g} deg"
        figure_error = _write_figures(
            out,
            lambda: [
                plots.stick_diagram(
                    generated.compass_gait,
                    result.walk,
                    result.params,
                    plot_dir / "walk_stick.png",
                    f"Passive compass gait, {tag}, {len(result.walk.steps)} steps",
                ),
                plots.phase_portrait(result.walk, plot_dir / "walk_phase.png", f"One leg, {tag}"),
            ],
        )
    if args.json:
        print(dumps(out, indent=2))
    else:
        print(
            f"{'step':>4} {'t_impact (s)':>12} {'length (m)':>10} {'E lost (J)':>10}  "
            "post-impact state"
        )
        for s in result.walk.steps:
            print(
                f"{s.index:>4} {s.t_impact:>12.6f} {s.step_length:>10.5f} "
                f"{s.energy_pre - s.energy_post:>10.5f}  " + " ".join(f"{v:+.6f}" for v in s.x_post)
            )
        if result.fell:
            print(f"fell: {result.walk.fall}")
        else:
            print(f"completed {result.walk.steps_completed} steps without a fall")
    status = _finish("walk", out, figure_error, args.json)
    if status is not None:
        return status
    if result.interrupted:
        print(f"ilc walk: interrupted after {result.walk.steps_completed} steps", file=sys.stderr)
        return 130
    return 0


def cmd_fixed_point(args) -> int:
    result = jobs.fixed_point_job(args.slope_deg, args.guess, args.g)
    fp = result.fixed_point
    if args.json:
        print(dumps(result.to_json(), indent=2))
        return 0
    print(f"post-impact fixed point: {' '.join(f'{v:+.10f}' for v in fp.state)}")
    print(
        f"period {fp.period:.10f} s, step length {fp.step_length:.6f} m, residual {fp.residual:.1e}"
    )
    print("multipliers: " + ", ".join(f"{m:.6f}" for m in fp.multipliers))
    print(f"{'stable' if fp.stable else 'unstable'} (spectral radius {fp.spectral_radius:.6f})")
    return 0


def cmd_models(args) -> int:
    result = jobs.models_job()
    if args.json:
        print(dumps(result.to_json(), indent=2))
        return 0
    for m in result.models:
        print(f"{m['name']}: {m['description']}")
        print(f"  state  {', '.join(m['state'])}")
        print(f"  inputs {', '.join(m['inputs'])}")
        print(f"  {'parameter':<10} {'default':>9}  {'unit':<10} {'range':<26} description")
        for p in m["parameters"]:
            print(
                f"  {p['name']:<10} {p['default']:>9g}  {p['unit']:<10} {p['range']:<26} "
                f"{p['description']}"
            )
        print(f"  functions: {', '.join(m['functions'])}")
        print()
    return 0


def cmd_bench(args) -> int:
    from ilc.app import bench

    results = bench.run(
        quick=args.quick, only=args.only, log=(lambda s: None) if args.json else print
    )
    if args.json:
        print(dumps({"benchmarks": results}, indent=2))
    else:
        print(bench.format_table(results))
    return 0


def _problem(args, trials=None):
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
    )


def cmd_analyse(args) -> int:
    problem = _problem(args)
    large = problem.samples * problem.plant.p >= 300
    result = jobs.analyse_job(
        problem,
        args.max_power,
        log=(lambda text: print(f"[analyse] {text}", file=sys.stderr)) if large else None,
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


def cmd_learn(args) -> int:
    plot_dir = _plot_dir(args)
    problem = _problem(args, trials=args.trials)
    show = progress_bar("learn") if args.trials >= 20000 else None
    result = jobs.learn_job(
        problem,
        args.trials,
        max_memory=args.max_memory,
        progress=None if show is None else (lambda k, _: show(k + 1, args.trials)),
    )
    hist, out = result.history, result.to_json()
    figure_error = None
    if plot_dir is not None:
        from ilc import plots

        name = f"{problem.law.name}, {problem.plant.name}"
        figure_error = _write_figures(
            out,
            lambda: [
                plots.series(
                    {"input": hist.rms_input_error, "state": hist.rms_state_error},
                    plot_dir / "learn_rms.png",
                    f"RMS errors: {name}",
                    "trial",
                    "RMS error",
                    logy=True,
                ),
                plots.tracking(
                    hist, plot_dir / "learn_tracking.png", f"Tracking after {hist.trials} trials"
                ),
            ],
        )
    if args.json:
        print(dumps(out))
    else:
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
    status = _finish("learn", out, figure_error, args.json)
    if status is not None:
        return status
    if result.diverged:
        print(f"ilc learn: {hist.message}", file=sys.stderr)
        return 1
    return 0


def cmd_walk_learn(args) -> int:
    import generated
    from ilc.walker.job import Interrupted, run

    if args.method == "d-impulse" and args.gains is not None:
        raise InputError(
            "--gains applies to --method pd (section 6.1 has one gain matrix, eq. 6.3)"
        )
    plot_dir = _plot_dir(args)
    if args.checkpoint is not None:
        paths.output_file(args.checkpoint, "--checkpoint")
    try:
        result = run(
            generated.compass_gait,
            args.method,
            args.steps,
            gains=args.gains or "designed",
            slope_deg=args.slope_deg,
            kd_scale=args.kd_scale,
            mass_error=args.mass_error,
            checkpoint=args.checkpoint,
            progress=True,
            keep_run=plot_dir is not None,
            max_memory=args.max_memory,
        )
    except Interrupted as exc:
        print(f"ilc walk-learn: {exc}", file=sys.stderr)
        return 130
    out = result.to_json()
    figure_error = None
    if plot_dir is not None:
        from ilc.experiments import chapter6

        figure_error = _write_figures(out, lambda: chapter6.plot_walk_learn(result, plot_dir))
    if args.json:
        print(dumps(out))
    else:
        _print_walk_learn(args.method, result)
    status = _finish("walk-learn", out, figure_error, args.json)
    if status is not None:
        return status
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


def _print_walk_learn(method: str, r) -> None:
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
    print(f"converged: {r.converged}")


def cmd_reproduce(args) -> int:
    from ilc.app.reproduce import run

    out_dir = paths.output_dir(args.out, "--out")
    records = run(out_dir, quick=args.quick)
    ok = sum(r["ok"] for r in records)
    print(
        f"{ok} of {len(records)} results reproduced; report: {out_dir / 'report.html'}, "
        f"{out_dir / 'report.md'}, {out_dir / 'results.json'}"
    )
    for r in records:
        if not r["ok"]:
            print(
                f"  FAILED [{r['section']}] {r['quantity']}: {r['reproduced']} "
                f"({r.get('note', '')})"
            )
    return 0 if ok == len(records) else 1


def cmd_experiment(args) -> int:
    import importlib

    plot_dir = paths.output_dir(args.plot_dir, "--plot-dir")
    module = importlib.import_module(f"ilc.experiments.{args.name}")
    records = module.run(plot_dir, quick=args.quick)
    if args.json:
        print(dumps({"experiment": args.name, "results": records}, indent=2))
    else:
        for r in records:
            thesis = "-" if r["thesis"] is None else r["thesis"]
            print(
                f"[{'ok' if r['ok'] else 'FAIL'}] {r['section']:>6}  {r['quantity']}: "
                f"{r['reproduced']} (thesis: {thesis})"
            )
        print(f"figures in {plot_dir}")
    return 0 if all(r["ok"] for r in records) else 1
