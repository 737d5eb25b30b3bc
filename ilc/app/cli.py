"""The ``ilc`` command line (also ``python -m ilc``).

Subcommands print a human-readable table by default and one JSON object with ``--json``.
Errors in the input are reported in one line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from typing import List, Optional

import numpy as np

from ilc.core import paths
from ilc.core.resources import check_budget, parse_size
from ilc.errors import InputError

THESIS_X0 = (0.2, -0.4, -0.8, 2.1)  # thesis section 3.3.1


class UsageError(InputError):
    """Bad input from the command line: reported without a traceback."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``ilc walk: error: ...``) and exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def nonempty_path(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("must be a non-empty path")
    return text


def memory_size(text: str) -> int:
    try:
        return parse_size(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("max_memory", "must be")) from None


def keep_spec(text: str) -> Optional[int]:
    """``all`` -> None; ``last:N`` -> N."""
    if text == "all":
        return None
    head, _, tail = text.partition(":")
    if head == "last" and tail.isdigit() and int(tail) >= 1:
        return int(tail)
    raise argparse.ArgumentTypeError(f"must be 'all' or 'last:N' with N >= 1, got {text!r}")


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < 1 or str(value) != text.strip():
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def state_vector(text: str):
    """``q1,q2,dq1,dq2`` -> four finite floats."""
    import math

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be 4 comma-separated numbers q1,q2,dq1,dq2, got {text!r}") from None
    if len(values) != 4:
        raise argparse.ArgumentTypeError(f"must have 4 entries q1,q2,dq1,dq2, got {len(values)} in {text!r}")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def finite_float(text: str) -> float:
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def _walker_params(args) -> dict:
    import math

    if not -45.0 < args.slope_deg < 45.0:
        raise UsageError(f"--slope-deg must lie strictly between -45 and 45, got {args.slope_deg:g}")
    params = {"slope": math.radians(args.slope_deg)}
    if args.g is not None:
        params["g"] = args.g
    from generated import compass_gait

    compass_gait.param_vector(**params)  # range check with a clear message
    return params


def _complex_pairs(values):
    return [[float(v.real), float(v.imag)] for v in values]


def _vector_json(v):
    """A real vector as numbers; a complex one (complex dominant pair) as ``[re, im]`` pairs."""
    v = np.asarray(v)
    if np.iscomplexobj(v) and np.abs(v.imag).max() > 1e-12:
        return _complex_pairs(v)
    return [float(x) for x in np.real(v)]


def _finite_or_none(o):
    if isinstance(o, float) and not np.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _finite_or_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite_or_none(v) for v in o]
    return o


def dumps(obj, **kwargs) -> str:
    """Strict JSON: non-finite numbers (an infinite trial count, a diverged error) become null."""
    return json.dumps(_finite_or_none(obj), allow_nan=False, **kwargs)


def _step_json(s) -> dict:
    return {"index": s.index, "post_impact": s.x_post.tolist(), "pre_impact": s.x_pre.tolist(),
            "t_impact": s.t_impact, "step_length": s.step_length, "energy_pre": s.energy_pre,
            "energy_post": s.energy_post}


def _walk_progress(total: int):
    show = _progress_bar("walk")
    return lambda k: show(k + 1, total)


def _write_figures(out: dict, make) -> Optional[str]:
    """Run ``make()`` (a list of figure paths) into ``out["figures"]``; a failure is returned,
    not raised, so that the computed result is still printed."""
    try:
        out["figures"] = [str(p) for p in make()]
    except (InputError, OSError) as exc:
        out["figures"] = []
        return str(exc)
    return None


def _cmd_walk(args) -> int:
    from generated import compass_gait
    from ilc.sim.hybrid import SimulationOptions, walk, walk_memory_bytes

    plot_dir = None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")
    params = _walker_params(args)
    options = SimulationOptions(record_trajectory=plot_dir is not None)
    check_budget(walk_memory_bytes(compass_gait, args.steps, options, args.keep),
                 f"a walk of {args.steps} steps", args.max_memory, hint="use --keep last:N",
                 limit_name="--max-memory")
    progress = _walk_progress(args.steps) if args.steps >= 500 else None
    result = walk(compass_gait, np.array(args.x0), args.steps, params=params, options=options,
                  progress=progress, keep=args.keep, max_memory=args.max_memory)
    out = {
        "model": "compass_gait",
        "slope_deg": args.slope_deg,
        "params": compass_gait.params(**params),
        "x0": list(args.x0),
        "steps": [_step_json(s) for s in result.steps],
        "steps_completed": result.steps_completed,
        "interrupted": result.interrupted,
        "fell": result.fell,
        "fall_reason": result.fall_reason,
        "fall": None if result.fall is None else {"step": result.fall.step_index, "time": result.fall.time,
                                                  "reason": result.fall.reason},
    }
    figure_error = None
    if plot_dir is not None and result.steps:
        from ilc import plots

        tag = f"slope {args.slope_deg:g} deg"
        figure_error = _write_figures(out, lambda: [
            plots.stick_diagram(compass_gait, result, params, plot_dir / "walk_stick.png",
                                f"Passive compass gait, {tag}, {len(result.steps)} steps"),
            plots.phase_portrait(result, plot_dir / "walk_phase.png", f"One leg, {tag}")])
    if args.json:
        print(dumps(out, indent=2))
    else:
        print(f"{'step':>4} {'t_impact (s)':>12} {'length (m)':>10} {'E lost (J)':>10}  post-impact state")
        for s in result.steps:
            print(f"{s.index:>4} {s.t_impact:>12.6f} {s.step_length:>10.5f} {s.energy_pre - s.energy_post:>10.5f}  "
                  + " ".join(f"{v:+.6f}" for v in s.x_post))
        if result.fell:
            print(f"fell: {result.fall}")
        else:
            print(f"completed {result.steps_completed} steps without a fall")
        for f in out.get("figures", []):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc walk: error: {figure_error}", file=sys.stderr)
        return 2
    if result.interrupted:
        print(f"ilc walk: interrupted after {result.steps_completed} steps", file=sys.stderr)
        return 130
    return 0


def _cmd_fixed_point(args) -> int:
    import numpy as np

    from generated import compass_gait
    from ilc.sim.poincare import NoGaitError, fixed_point

    params = _walker_params(args)
    try:
        fp = fixed_point(compass_gait, np.array(args.guess), params=params)
    except NoGaitError as exc:
        raise UsageError(f"slope {args.slope_deg:g} deg: {exc}") from None
    out = {"state": fp.state.tolist(), "period": fp.period, "step_length": fp.step_length,
           "residual": fp.residual, "iterations": fp.iterations, "multipliers": _complex_pairs(fp.multipliers),
           "spectral_radius": fp.spectral_radius, "stable": fp.stable, "slope_deg": args.slope_deg}
    if args.json:
        print(dumps(out, indent=2))
    else:
        print(f"post-impact fixed point: {' '.join(f'{v:+.10f}' for v in fp.state)}")
        print(f"period {fp.period:.10f} s, step length {fp.step_length:.6f} m, residual {fp.residual:.1e}")
        print("multipliers: " + ", ".join(f"{m:.6f}" for m in fp.multipliers))
        print(f"{'stable' if fp.stable else 'unstable'} (spectral radius {fp.spectral_radius:.6f})")
    return 0


def _cmd_models(args) -> int:
    import generated

    out = []
    for name in generated.MODEL_NAMES:
        model = generated.get(name)
        out.append({
            "name": name,
            "description": model.description,
            "state": list(model.state_names),
            "inputs": list(model.input_names),
            "walker": model.is_walker,
            "functions": list(model.function_names),
            "parameters": [{"name": p.name, "default": p.default, "unit": p.unit, "range": p.range_text(),
                            "description": p.description} for p in model.parameters],
        })
    if args.json:
        print(dumps({"models": out}, indent=2))
        return 0
    for m in out:
        print(f"{m['name']}: {m['description']}")
        print(f"  state  {', '.join(m['state'])}")
        print(f"  inputs {', '.join(m['inputs'])}")
        print(f"  {'parameter':<10} {'default':>9}  {'unit':<10} {'range':<26} description")
        for p in m["parameters"]:
            print(f"  {p['name']:<10} {p['default']:>9g}  {p['unit']:<10} {p['range']:<26} {p['description']}")
        print(f"  functions: {', '.join(m['functions'])}")
        print()
    return 0


def _cmd_bench(args) -> int:
    from ilc.app import bench

    results = bench.run(quick=args.quick, only=args.only, log=(lambda s: None) if args.json else print)
    if args.json:
        print(dumps({"benchmarks": results}, indent=2))
    else:
        print(bench.format_table(results))
    return 0


EXPERIMENTS = ("chapter3", "chapter4", "chapter5", "chapter6")
DEFAULT_SAMPLES = {"siso": 20, "pendulum": 40}  # sections 4.6 and 4.7 (section 5.5 uses 20)


def gain_list(text: str):
    """``a`` or ``a,b``: a gain row (one entry per output)."""
    import math

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def _progress_bar(label: str, stream=None, every_s: float = 5.0):
    """``show(done, total)``: a bar on stderr, redrawn on a TTY (10 times a second at most),
    else a line every 10 % or every ``every_s`` seconds, whichever comes first."""
    import time

    stream = sys.stderr if stream is None else stream
    tty = getattr(stream, "isatty", lambda: False)()
    last = {"tenth": -1, "t": 0.0}

    def show(done: int, total: int) -> None:
        now, tenth = time.monotonic(), 10 * done // total
        due = (now - last["t"] >= (0.1 if tty else every_s)) or (not tty and tenth != last["tenth"])
        if not due and done != total:
            return
        last.update(tenth=tenth, t=now)
        filled = 30 * done // total
        line = f"[{label}] [{'#' * filled}{'.' * (30 - filled)}] {done}/{total}"
        stream.write(("\r" + line + ("\n" if done == total else "")) if tty else line + "\n")
        stream.flush()

    return show


def _check_ilc_memory(args, plant, samples: int) -> None:
    """Refuse, before building anything, a request that would not fit in memory."""
    from ilc.learn.operators import operator_memory_bytes
    from ilc.learn.runs import learn_memory_bytes

    need = operator_memory_bytes(plant.n, plant.p, plant.q, samples, args.cyclic)
    what = f"an operator for --samples {samples}"
    if getattr(args, "trials", None) is not None:
        need = max(need, learn_memory_bytes(plant.n, plant.p, plant.q, samples, args.trials,
                                            _keep_every(args.trials)))
        what = f"learning {args.trials} trials of {samples} samples"
    check_budget(need, what, args.max_memory, limit_name="--max-memory")


def _keep_every(trials: int) -> int:
    return max(1, trials // 500)  # full arrays of about 500 trials; RMS errors of all


def _ilc_setup(args):
    """Plant, law, samples and reference from the ``analyse``/``learn`` options."""
    from ilc.learn import laws, plants
    from ilc.learn.references import pd_tracking_reference
    from ilc.learn.runs import Reference

    if args.plant == "siso":
        plant = plants.siso()
    else:
        plant = plants.pendulum(args.input_convention)
    samples = args.samples if args.samples is not None else (20 if args.cyclic and args.plant == "pendulum"
                                                             else DEFAULT_SAMPLES[args.plant])
    _check_ilc_memory(args, plant, samples)
    for name in ("kp", "kd"):
        value = getattr(args, name)
        if value is not None and len(value) != plant.q:
            raise UsageError(f"--{name} needs {plant.q} value(s) for plant {args.plant} (one per output), "
                             f"got {len(value)}")
    law = laws.make_law(args.law, kp=args.kp, kd=args.kd)
    if args.plant == "pendulum":
        reference = pd_tracking_reference(plant, samples)
    else:  # section 4.6: unit step of the input, from rest
        u = np.ones((samples, 1))
        reference = Reference(plant.simulate(np.zeros(1), u), u)
    return plant, law, samples, reference


def _cmd_analyse(args) -> int:
    from ilc.learn import analysis
    from ilc.learn.operators import input_error_operator, theorem_5_1_eigenvector

    plant, law, samples, _ = _ilc_setup(args)
    large = samples * plant.p >= 300
    if large:
        print(f"[analyse] building the {'cyclic' if args.cyclic else 'reset'} operator for M = {samples}",
              file=sys.stderr)
    t = input_error_operator(plant, law, samples, cyclic=args.cyclic)
    first_input = plant.n if args.cyclic else 0
    if large:
        print(f"[analyse] eigen-decomposition of a {t.shape[0]} x {t.shape[1]} operator", file=sys.stderr)
    rep = analysis.analyse(t, block=plant.p, first_input=first_input)
    method = analysis.transient_growth_method(t.shape[0], args.max_power)
    show = _progress_bar("analyse: transient growth") if t.shape[0] >= 300 else None
    growth, growth_k = analysis.transient_growth(t, max_power=args.max_power, progress=show)
    out = {
        "plant": plant.name, "law": law.name, "samples": samples, "cyclic": args.cyclic,
        "operator_shape": list(t.shape),
        "spectral_radius": rep.spectral_radius,
        "eigenvalues": analysis.top(rep.eigenvalues, 10),
        "sigma_max": rep.sigma_max,
        "dominant_eigenvector": _vector_json(rep.dominant_eigenvector),
        "second_ratio": rep.second_ratio,
        "trials_to_1e-10": rep.trials_to(1e-10),
        "trials_to_align_1e-10": rep.trials_to_align(1e-10),
        "eigenvalues_from_diagonal_blocks": rep.structured,
        "eigenvector_condition": rep.eigenvector_condition,
        "transient_growth": {"max_norm": growth, "at_power": growth_k, "method": method},
    }
    if args.cyclic and plant.p == 1:
        v51 = theorem_5_1_eigenvector(plant, samples)
        out["theorem_5_1_distance"] = float(min(np.linalg.norm(v51 - np.real(rep.dominant_eigenvector)),
                                                np.linalg.norm(v51 + np.real(rep.dominant_eigenvector))))
    if not rep.structured and t.shape[0] <= 40:  # structured eigenvalues are exact already
        hp = analysis.high_precision_eigenvalues(t)
        out["high_precision_max_deviation"] = float(np.max(np.abs(np.abs(hp[:10]) - np.abs(rep.eigenvalues[:10]))))
    if args.json:
        print(dumps(out, indent=2))
    else:
        print(f"{law.name} on {plant.name}, M = {samples}, {'cyclic' if args.cyclic else 'reset'}: "
              f"operator {t.shape[0]} x {t.shape[1]}")
        print(f"spectral radius {rep.spectral_radius:.6f}   sigma_max {rep.sigma_max:.6f}   "
              f"|l2/l1| {rep.second_ratio:.6f}")
        print("largest eigenvalues: " + ", ".join(f"{complex(*e):.6f}" for e in out["eigenvalues"][:5]))
        print(f"transient growth max ||T^k|| = {growth:.4g} at k = {growth_k}; eigenvector condition "
              f"{rep.eigenvector_condition:.3g}")
        if "theorem_5_1_distance" in out:
            print(f"distance of the dominant eigenvector from eq. 5.15: {out['theorem_5_1_distance']:.3g}")
    return 0


def _cmd_learn(args) -> int:
    from ilc.learn.runs import learn

    plot_dir = None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")
    plant, law, samples, reference = _ilc_setup(args)
    show = _progress_bar("learn") if args.trials >= 20000 else None
    hist = learn(plant, law, reference, args.trials, cyclic=args.cyclic, keep_every=_keep_every(args.trials),
                 max_memory=args.max_memory,
                 progress=None if show is None else (lambda k, _rms: show(k + 1, args.trials)))
    out = {"plant": plant.name, "law": law.name, "samples": samples, "cyclic": args.cyclic,
           "trials_completed": hist.trials, "rms_input_error": hist.rms_input_error.tolist(),
           "rms_state_error": hist.rms_state_error.tolist(),
           "rms_initial_state_error": hist.rms_initial_state_error.tolist(),
           "diverged": hist.diverged, "message": hist.message or None}
    figure_error = None
    if plot_dir is not None:
        from ilc import plots

        figure_error = _write_figures(out, lambda: [
            plots.series({"input": hist.rms_input_error, "state": hist.rms_state_error},
                         plot_dir / "learn_rms.png", f"RMS errors: {law.name}, {plant.name}", "trial",
                         "RMS error", logy=True),
            plots.tracking(hist, plot_dir / "learn_tracking.png", f"Tracking after {hist.trials} trials")])
    if args.json:
        print(dumps(out))
    else:
        k = hist.trials
        print(f"{law.name} on {plant.name}, M = {samples}, {'cyclic' if args.cyclic else 'reset'}, {k} trials")
        for i in sorted({0, k // 10, k // 2, k - 1}):
            print(f"  trial {i + 1:>6}: RMS input error {hist.rms_input_error[i]:.3e}, "
                  f"RMS state error {hist.rms_state_error[i]:.3e}")
        for f in out.get("figures", []):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc learn: error: {figure_error}", file=sys.stderr)
        return 2
    if hist.diverged:
        print(f"ilc learn: {hist.message}", file=sys.stderr)
        return 1
    return 0


def _cmd_walk_learn(args) -> int:
    from generated import compass_gait
    from ilc.walker.checkpoint import CheckpointError
    from ilc.walker.job import Interrupted, run

    if args.method == "d-impulse" and args.gains is not None:
        raise UsageError("--gains applies to --method pd (section 6.1 has one gain matrix, eq. 6.3)")
    plot_dir = None if args.plot_dir is None else paths.output_dir(args.plot_dir, "--plot-dir")
    if args.checkpoint is not None:
        paths.output_file(args.checkpoint, "--checkpoint")
    try:
        out = run(compass_gait, args.method, args.steps, gains=args.gains or "designed", slope_deg=args.slope_deg,
                  kd_scale=args.kd_scale, mass_error=args.mass_error, checkpoint=args.checkpoint, progress=True,
                  keep_run=plot_dir is not None, max_memory=args.max_memory)
    except CheckpointError as exc:
        raise UsageError(str(exc)) from None
    except Interrupted as exc:
        print(f"ilc walk-learn: {exc}", file=sys.stderr)
        return 130
    figure_error = None
    if plot_dir is not None:
        from ilc.experiments import chapter6

        figure_error = _write_figures(out, lambda: chapter6.plot_walk_learn(out, plot_dir))
    out.pop("_run", None)
    out.pop("_reference", None)
    if args.json:
        print(dumps(out))
    else:
        rms = out["rms_state_error"]
        print(f"{args.method}: {out['steps_completed']} steps, fell: {out['fell']}"
              + (f" ({out.get('fall_reason')})" if out["fell"] else ""))
        if rms:
            print(f"RMS state error: first {rms[0]:.3e}, last {rms[-1]:.3e}")
        if out.get("final_torque") is not None:
            print(f"final torque (impulse, N m s): {out['final_torque']}")
        if out.get("final_rms_input_error") is not None:
            print(f"final RMS input error: {out['final_rms_input_error']:.3e}; learning operator spectral radius "
                  f"{out['learning_operator_spectral_radius']:.4f}")
        if out["fixed_point_multipliers"]:
            print("learned gait multipliers: " + ", ".join(f"{complex(*m):.4f}" for m in out["fixed_point_multipliers"]))
        print(f"converged: {out['converged']}")
        for f in out.get("figures", []):
            print(f"wrote {f}")
    if figure_error:
        print(f"ilc walk-learn: error: {figure_error}", file=sys.stderr)
        return 2
    if out.get("learning_operator_spectral_radius", 0) > 1:
        print(f"ilc walk-learn: warning: the linearised learning loop has spectral radius "
              f"{out['learning_operator_spectral_radius']:.5f} > 1; learning is not expected to converge",
              file=sys.stderr)
    if out["fell"] or (out.get("message") and "diverged" in out["message"]):
        print(f"ilc walk-learn: {out.get('message') or 'the walker fell: ' + str(out.get('fall_reason'))}",
              file=sys.stderr)
        return 1
    return 0


def _cmd_reproduce(args) -> int:
    from ilc.app.reproduce import run

    out_dir = paths.output_dir(args.out, "--out")
    records = run(out_dir, quick=args.quick)
    ok = sum(r["ok"] for r in records)
    print(f"{ok} of {len(records)} results reproduced; report: {out_dir / 'report.html'}, "
          f"{out_dir / 'report.md'}, {out_dir / 'results.json'}")
    for r in records:
        if not r["ok"]:
            print(f"  FAILED [{r['section']}] {r['quantity']}: {r['reproduced']} ({r.get('note', '')})")
    return 0 if ok == len(records) else 1


def _cmd_experiment(args) -> int:
    import importlib

    plot_dir = paths.output_dir(args.plot_dir, "--plot-dir")
    module = importlib.import_module(f"ilc.experiments.{args.name}")
    records = module.run(plot_dir, quick=args.quick)
    if args.json:
        print(dumps({"experiment": args.name, "results": records}, indent=2))
    else:
        for r in records:
            thesis = "-" if r["thesis"] is None else r["thesis"]
            print(f"[{'ok' if r['ok'] else 'FAIL'}] {r['section']:>6}  {r['quantity']}: {r['reproduced']} "
                  f"(thesis: {thesis})")
        print(f"figures in {args.plot_dir}")
    return 0 if all(r["ok"] for r in records) else 1


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="ilc", description="Iterative learning control for walking robots.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("models", help="list the generated models and their parameters")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_models)

    def memory_option(p):
        p.add_argument("--max-memory", type=memory_size, default=None, metavar="SIZE",
                       help="refuse requests estimated above SIZE (e.g. 4G; default half the available memory)")

    def walker_options(p):
        p.add_argument("--slope-deg", type=finite_float, required=True,
                       help="ground slope in degrees; negative is downhill (the thesis slope is -3)")
        p.add_argument("--g", type=finite_float, default=None, help="gravity (default 9.81)")
        p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("walk", help="passive walking of the compass gait (thesis chapter 3)")
    walker_options(p)
    p.add_argument("--steps", type=positive_int, required=True, help="number of steps")
    p.add_argument("--x0", type=state_vector, default=list(THESIS_X0),
                   help="post-impact initial state q1,q2,dq1,dq2 (default: the thesis' 0.2,-0.4,-0.8,2.1)")
    p.add_argument("--plot-dir", type=nonempty_path, default=None,
                   help="write a stick diagram and a phase portrait here")
    p.add_argument("--keep", type=keep_spec, default=None, metavar="all|last:N",
                   help="steps to keep and print (default all; last:N for long walks)")
    memory_option(p)
    p.set_defaults(func=_cmd_walk)

    p = sub.add_parser("fixed-point", help="periodic passive gait by Newton, with its multipliers")
    walker_options(p)
    p.add_argument("--guess", type=state_vector, default=list(THESIS_X0),
                   help="initial guess q1,q2,dq1,dq2 (default: the thesis initial state)")
    p.set_defaults(func=_cmd_fixed_point)

    def ilc_options(p):
        p.add_argument("--plant", choices=("pendulum", "siso"), required=True)
        p.add_argument("--law", required=True, help="p, d, pd or pdm (eqs. 2.12, 4.4, 5.21, 6.4)")
        p.add_argument("--kd", type=gain_list, default=None, help="D gain row, e.g. 0.5 or 0,0.5")
        p.add_argument("--kp", type=gain_list, default=None, help="P gain row")
        p.add_argument("--samples", type=positive_int, default=None,
                       help="samples per trial M (default: siso 20, pendulum 40, cyclic pendulum 20)")
        p.add_argument("--cyclic", action="store_true", help="no reset: errors carry over (eq. 5.34)")
        p.add_argument("--input-convention", choices=("thesis", "physical"), default="thesis",
                       help="pendulum input matrix [0, 1] (thesis, default) or [0, 1/(m L^2)]")
        p.add_argument("--json", action="store_true", help="print JSON")
        memory_option(p)

    p = sub.add_parser("analyse", help="eigen-analysis of a law's error operator (chapters 4-5)")
    ilc_options(p)
    p.add_argument("--max-power", type=positive_int, default=3000, help="powers for the transient growth")
    p.set_defaults(func=_cmd_analyse)

    p = sub.add_parser("learn", help="simulate ILC trials, with reset or cyclic")
    ilc_options(p)
    p.add_argument("--trials", type=positive_int, required=True)
    p.add_argument("--plot-dir", type=nonempty_path, default=None, help="write RMS and tracking figures here")
    p.set_defaults(func=_cmd_learn)

    p = sub.add_parser("walk-learn", help="cyclic ILC teaches the compass gait to walk (thesis chapter 6)")
    p.add_argument("--method", choices=("d-impulse", "pd"), required=True)
    p.add_argument("--steps", type=positive_int, required=True)
    p.add_argument("--gains", choices=("thesis", "designed"), default=None,
                   help="pd: the section 6.3 gains or gains designed on the linearised learning loop (default)")
    p.add_argument("--slope-deg", type=finite_float, default=None,
                   help="d-impulse: the ground slope (default 0); pd: the slope the continuation starts "
                        "from (default -3; 0 starts on flat ground)")
    p.add_argument("--kd-scale", type=finite_float, default=1.0, help="scale Kd (fig. 6.5 uses 0.1)")
    p.add_argument("--mass-error", type=finite_float, default=0.0,
                   help="the simulated robot's masses are (1 + F) times the model's (model-free learning)")
    p.add_argument("--checkpoint", type=nonempty_path, default=None,
                   help="save the learning state in this file and resume from it")
    memory_option(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot-dir", type=nonempty_path, default=None,
                   help="write the chapter 6 figures of this run here")
    p.set_defaults(func=_cmd_walk_learn)

    p = sub.add_parser("reproduce", help="the main job: every thesis experiment of chapters 3-6, with a report")
    p.add_argument("--out", type=nonempty_path, required=True,
                   help="output folder: new, empty, or an earlier report of this program (replaced atomically)")
    p.add_argument("--quick", action="store_true", help="fewer trials and steps (under a minute)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("experiment", help="run one chapter's thesis experiments: figures and results")
    p.add_argument("name", choices=EXPERIMENTS)
    p.add_argument("--plot-dir", type=nonempty_path, required=True,
                   help="where the figures go (named after the thesis figures)")
    p.add_argument("--quick", action="store_true", help="fewer steps")
    p.add_argument("--json", action="store_true", help="print the result records as JSON")
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("bench", help="time compiled code against the baselines a user would write")
    p.add_argument("--json", action="store_true", help="print JSON: {\"benchmarks\": [...]}")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (for smoke tests)")
    p.add_argument("--only", action="append", metavar="NAME", help="run only this benchmark (repeatable)")
    p.set_defaults(func=_cmd_bench)
    return parser


def _sigterm_as_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: Optional[List[str]] = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        print(f"ilc {args.command}: error: unrecognized arguments: {' '.join(extra)} "
              f"(see ilc {args.command} --help)", file=sys.stderr)
        return 2
    import threading

    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _sigterm_as_interrupt) if in_main else None  # ends like ^C
    try:
        status = args.func(args)
        sys.stdout.flush()  # inside the try: a closed pipe is handled here, not at exit
        return status
    except InputError as exc:
        print(f"ilc {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # library validation not yet typed as InputError
        print(f"ilc {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment (disk, permissions), not a bug: one line
        if isinstance(exc, BrokenPipeError):
            return _quiet_broken_pipe()
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"ilc {args.command}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ilc {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)


def _quiet_broken_pipe() -> int:
    """A reader that closed the pipe early (``ilc ... | head``) is not an error."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
