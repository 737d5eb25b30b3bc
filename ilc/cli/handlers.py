"""What each ``ilc`` subcommand does: check its output paths, run its job, print the result.

Commands compute nothing themselves: the jobs (:mod:`ilc.cli.jobs`, :mod:`ilc.walker.job`,
:mod:`ilc.report.reproduce`) do. Output paths are checked before a job starts, figures are
written after its result exists, and a failed figure never loses the printed result. Exit
status: 0 done, 1 the run itself failed (a fall, divergence, a result that is not
reproduced), 2 bad input (raised as :class:`~ilc.errors.InputError`), 130 interrupted.
"""

from __future__ import annotations

import sys
from typing import Callable

from ilc.cli import jobs, jobs_walk
from ilc.cli.output import finish as _finish
from ilc.cli.output import plot_dir as _plot_dir
from ilc.cli.output import write_figures as _write_figures
from ilc.core.jsonio import dumps
from ilc.core.progress import progress_bar


def cmd_fixed_point(args) -> int:
    """``ilc fixed-point``: the periodic passive gait by Newton, with its multipliers."""
    result = jobs_walk.fixed_point_job(
        args.slope_deg, args.guess, args.g, model=args.model, params=dict(args.param or [])
    )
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
    for event, t in result.event_times.items():
        print(f"{event}: at {t:.6f} s, energy lost {result.energy_lost[event]:.6f} J")
    return 0


def cmd_models(args) -> int:
    """``ilc models``: the generated models, their states, inputs and parameters."""
    result = jobs.models_job()
    if args.json:
        print(dumps(result.to_json(), indent=2))
        return 0
    for m in result.models:
        print(f"{m['name']}: {m['description']}")
        print(f"  state  {', '.join(m['state'])}")
        print(f"  inputs {', '.join(m['inputs'])}")
        if len(m["phases"]) > 1:
            cycle = " -> ".join(
                f"{ph['name']}" + "".join(f" -> [{e['name']}]" for e in ph["events"])
                for ph in m["phases"]
            )
            print(
                f"  cycle  {cycle} (locks: "
                + "; ".join(
                    f"{ph['name']} {', '.join(ph['locks']) or 'none'}" for ph in m["phases"]
                )
                + ")"
            )
        print(f"  {'parameter':<10} {'default':>9}  {'unit':<10} {'range':<26} description")
        for p in m["parameters"]:
            print(
                f"  {p['name']:<10} {p['default']:>9g}  {p['unit']:<10} {p['range']:<26} "
                f"{p['description']}"
            )
        print(f"  functions: {', '.join(m['functions'])}")
        print()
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


def _stage_log(label: str) -> Callable[[str], None]:
    """``log(text)`` printing ``[label] text (at T s)`` on stderr, T since the first stage."""
    import time

    start = []

    def log(text: str) -> None:
        start[:] = start or [time.perf_counter()]
        print(f"[{label}] {text} (at {time.perf_counter() - start[0]:.1f} s)", file=sys.stderr)

    return log


def cmd_analyse(args) -> int:
    """``ilc analyse``: eigen-analysis and transient growth of a law's error operator."""
    problem = _problem(args)
    large = problem.samples * problem.plant.p >= 300
    result = jobs.analyse_job(
        problem,
        args.max_power,
        log=_stage_log("analyse") if large else None,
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
    """``ilc learn``: simulated ILC trials (reset or cyclic), RMS errors, optional figures."""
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


def quiet_broken_pipe() -> int:
    """A reader that closed the pipe early (``ilc ... | head``) is not an error."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0
