"""Thesis chapter 6: cyclic ILC teaches the compass gait to walk (figs 6.1-6.17)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.sim.hybrid import SimulationOptions, WalkResult, simulate_step
from ilc.sim.inputs import ZeroOrderHold
from ilc.walker import walking_ilc as W
from ilc.walker.job import reference_and_gains
from ilc.walker.job import run as walk_learn

SLOPE_DEG = -3.0


def _impulse_figures(out: Dict, fig_dir: Path, tag: str, fig_torque: str, fig_phase: str = None) -> List[str]:
    res = out["_run"]
    figs = [str(plots.series({"ankle impulse": res.torques[:, 0], "hip impulse": res.torques[:, 1]},
                             fig_dir / f"fig_{fig_torque}_torques_{tag}.png",
                             f"Fig. {fig_torque.replace('_', '.')}: cyclic D-ILC impulses, {tag}", "step",
                             "impulse (N m s)"))]
    if fig_phase and res.steps:
        last = WalkResult(res.steps[-10:])
        for i, s in enumerate(last.steps):
            s.index = i
        figs.append(str(plots.phase_portrait(last, fig_dir / f"fig_{fig_phase}_phase_{tag}.png",
                                             f"Fig. {fig_phase.replace('_', '.')}: last 10 steps, {tag}")))
    return figs


def plot_walk_learn(out: Dict, plot_dir) -> List[str]:
    """Figures of one ``ilc walk-learn`` run (what ``--plot-dir`` writes)."""
    fig_dir = Path(plot_dir)
    if out["method"] == "d-impulse":
        return _impulse_figures(out, fig_dir, "walk_learn", "6_1", "6_2")
    return _pd_figures(out, fig_dir, "")


def _pd_figures(out: Dict, fig_dir: Path, suffix: str) -> List[str]:
    res, ref = out["_run"], out["_reference"]
    figs = []
    m = ref.samples
    k = np.arange(1, res.steps_completed + 1)
    last_u = res.u[-1]
    for j, (joint, f_torque, f_err, f_rate) in enumerate((("ankle", "6_6", "6_10", "6_11"),
                                                            ("hip", "6_7", "6_12", "6_13"))):
        figs.append(str(plots.series({"reference u*": ref.u[:, j], "first step": res.u[0][:, j],
                                      f"step {res.steps_completed}": last_u[:, j]},
                                     fig_dir / f"fig_{f_torque}_{joint}_torque{suffix}.png",
                                     f"Fig. {f_torque.replace('_', '.')}: tracking the {joint} torque", "sample i",
                                     "torque (N m)", marker="o-")))
        du = ref.u[None, :, j] - res.u[:, :, j]
        figs.append(str(plots.component_evolution(k, du, range(m), fig_dir / f"fig_{f_err}_{joint}_input_error"
                                                  f"{suffix}.png", f"Fig. {f_err.replace('_', '.')}: {joint} "
                                                  "input error per sample", "|du(i, k)|")))
        figs.append(str(plots.component_evolution(k[1:], analysis.per_sample_rates(du), range(0, m, 2),
                                                  fig_dir / f"fig_{f_rate}_{joint}_rates{suffix}.png",
                                                  f"Fig. {f_rate.replace('_', '.')}: {joint} input error rates",
                                                  "rate", logy=False,
                                                  hlines={"operator": out["learning_operator_spectral_radius"]})))
    # Angles at the samples of the last step against the reference (figs 6.8, 6.9).
    trial = W.run_trial(compass_gait, res.x0[-1], last_u, ref, {"slope": 0.0})
    for j, (name, fig) in enumerate((("stance foot angle q1", "6_8"), ("hip joint angle q2", "6_9"))):
        figs.append(str(plots.series({"reference": ref.x[:, j], f"step {res.steps_completed}": trial.x_samples[:, j]},
                                     fig_dir / f"fig_{fig}_angle_q{j + 1}{suffix}.png",
                                     f"Fig. {fig.replace('_', '.')}: tracking the {name}", "sample i", "rad",
                                     marker="o-")))
    figs.append(str(plots.loglog({"state": res.rms_state_error, "input": res.rms_input_error},
                                 fig_dir / f"fig_6_14_rms_loglog{suffix}.png",
                                 "Fig. 6.14: RMS state and input errors (log-log)")))
    step = simulate_step(compass_gait, res.x0[-1], ZeroOrderHold(last_u, ref.sample_time, after="hold"),
                         {"slope": 0.0}, SimulationOptions(record_trajectory=True))
    for j, (name, fig) in enumerate((("ankle (stance leg)", "6_15"), ("hip", "6_16"))):
        figs.append(str(plots.phase_xy(step.x[:, j], step.x[:, 2 + j], fig_dir / f"fig_{fig}_phase_{j}{suffix}.png",
                                       f"Fig. {fig.replace('_', '.')}: {name} joint, last step", f"q{j + 1} (rad)",
                                       f"dq{j + 1} (rad/s)")))
    return figs


def run(fig_dir, quick: bool = False) -> List[Dict]:
    fig_dir = Path(fig_dir)
    cg = compass_gait
    out: List[Dict] = []

    # Section 6.1: impulses.
    printed_steps = {"flat": (20, "6.1.1"), "slope": (40, "6.1.2")}
    for tag, slope, scale, f_torque, f_phase in (("flat", 0.0, 1.0, "6_1", "6_2"), ("slope", SLOPE_DEG, 1.0, "6_3", "6_4"),
                                                  ("slope_kd_0.1", SLOPE_DEG, 0.1, "6_5", None)):
        res = walk_learn(cg, "d-impulse", 500, slope_deg=slope, kd_scale=scale, keep_run=True)
        _impulse_figures(res, fig_dir, tag, f_torque, f_phase)
        if tag in printed_steps:
            torques = res["_run"].torques
            final = torques[-1]
            off = np.max(np.abs(torques - final), axis=1) > 0.01 * np.max(np.abs(final))
            settled = int(np.nonzero(off)[0][-1]) + 2 if off.any() else 1
            printed, sec = printed_steps[tag]
            out.append(record(f"D-ILC impulses, {tag}: steps until the torques stay within 1 % of their final value",
                              sec, printed, settled, None, res["converged"],
                              "the thesis reads 'steady state' off its figure; ours is measured (1 % band)"))
        mult = res["fixed_point_multipliers"]
        radius = max(math.hypot(*m) for m in mult) if mult else None
        out.append(record(f"D-ILC impulses, {tag}: converged to a periodic gait (torque constant to 1e-9)", "6.1",
                          None, res["converged"], None, res["converged"],
                          f"final impulse {np.round(res['final_torque'], 5).tolist()} N m s" if res["final_torque"]
                          else ""))
        if radius is not None:
            out.append(record(f"D-ILC impulses, {tag}: learned gait's largest multiplier", "6.1", None,
                              round(radius, 4), 1.0, radius < 1.0, "a stable fixed point of the step map"))

    # Sections 6.2-6.3: modified PD-ILC.
    reference, kp_th, kd_th = reference_and_gains(cg, "thesis")
    rho_ref = float(np.max(np.abs(reference.multipliers)))
    out.append(record("PD reference gait: closed-loop multiplier (Newton fixed point)", "6.3", None, round(rho_ref, 4),
                      1.0, rho_ref < 1.0, "PD (5, 1) + gravity-difference feedforward at 0.1 s, tracking the passive "
                      "-3 deg gait; exactly periodic"))
    op_th = W.learning_operator(cg, reference, kp_th, kd_th)
    rho_th = W.spectral_radius(op_th)
    ankle_th, hip_th = W.input_block_radii(op_th, cg.n_x, cg.n_u)
    out.append(record("section 6.3 gains: spectral radius of the whole linearised learning loop", "6.3", None,
                      round(rho_th, 5), None, rho_th > 1.0,
                      "about our reference the full loop (state and both torques) sits just outside the unit circle, "
                      "so these gains cannot learn it (ok: that is what the run below shows)"))
    for joint, printed, value in (("ankle", 0.9951, ankle_th), ("hip", 0.9952, hip_th)):
        out.append(record(f"section 6.3 gains: spectral radius of the {joint} input-error block", "6.3", printed,
                          round(value, 5), None, value < 1.0,
                          "differs on purpose: the thesis' value is about its own, unpublished reference gait; "
                          "ok: below 1, as in the thesis"))
    kp, kd, worst, nominal = W.design_gains(cg, reference)
    out.append(record("designed gains: spectral radius (nominal / worst of +-15 % masses)", "6.3", None,
                      [round(nominal, 4), round(worst, 4)], 1.0, worst < 1.0))
    op = W.learning_operator(cg, reference, kp, kd)
    for joint, printed, value in zip(("ankle", "hip"), (1016, 1040), W.input_block_radii(op, cg.n_x, cg.n_u)):
        five_tau = 5.0 / -math.log(value)
        out.append(record(f"designed gains: steps for 5 time constants of the {joint} input error", "6.3", printed,
                          round(five_tau, 1), None, five_tau < printed,
                          "differs on purpose: the designed gains converge much faster than the section 6.3 ones"))
    steps = 1200 if quick else 4000
    cont = 300 if quick else 1000
    thesis_run = walk_learn(cg, "pd", steps // 2, gains="thesis", continuation_steps=cont, prepared=(reference, kp_th,
                                                                                                    kd_th), keep_run=True)
    out.append(record("section 6.3 gains, same start and continuation: outcome", "6.3", None,
                      (f"fell at step {thesis_run['steps_completed']}" if thesis_run["fell"]
                       else f"RMS state error {thesis_run['rms_state_error'][-1]:.2e}"), None,
                      not thesis_run["converged"], "ok: as the linearised loop predicts, these gains do not learn "
                      "this reference"))
    plots.loglog({"state": thesis_run["_run"].rms_state_error, "input": thesis_run["_run"].rms_input_error},
                 fig_dir / "fig_6_17_rms_thesis_gains.png", "Fig. 6.17: RMS errors with the section 6.3 gains")
    head = walk_learn(cg, "pd", steps, continuation_steps=cont, prepared=(reference, kp, kd), keep_run=True)
    _pd_figures(head, fig_dir, "")
    red = head["state_error_reduction"]
    out.append(record(f"headline: RMS state error reduction over {steps} steps from zero torque", "6.3", None,
                      float(f"{red:.3e}"), 1e4, head["converged"] and red >= 1e4, head["strategy"]))
    mult = head["fixed_point_multipliers"]
    radius = max(math.hypot(*m) for m in mult) if mult else float("inf")
    out.append(record("headline: learned feedforward gait's largest multiplier", "6.3", None, round(radius, 4), 1.0,
                      radius < 1.0, "feedforward alone, no feedback: a stable fixed point"))

    # Predicted against observed convergence near the reference.
    near = W.pd_ilc(cg, reference, 150, kp, kd, u_init=0.99 * reference.u)
    rms = near.rms_state_error
    observed = float((rms[120] / rms[60]) ** (1 / 60))
    out.append(record("near the reference: observed per-step rate vs the operator's spectral radius", "6.3",
                      None, [round(observed, 4), round(nominal, 4)], 0.02, abs(observed - nominal) < 0.02))
    plots.series({"observed RMS state error": rms, "predicted (spectral radius)^k": rms[0] * nominal ** np.arange(len(rms))},
                 fig_dir / "fig_6_predicted_vs_observed.png", "Predicted against observed convergence", "step",
                 "RMS state error", logy=True)

    largest = W.torque_basin(cg, reference, kp, kd, steps=600, resolution=1 / 8 if quick else 1 / 64)
    out.append(record("basin: largest initial torque error (fraction of u*) that still converges on flat ground",
                      "6.3", None, largest, None, largest >= 0.5,
                      "bisection; start at x*(1), feedforward only; converged = RMS state error < 1e-8 in 600 steps "
                      "without a fall"))

    mf = walk_learn(cg, "pd", steps, continuation_steps=cont, mass_error=0.15, prepared=(reference, kp, kd),
                    keep_run=True)
    out.append(record("model-free: masses 15 % off the model, same gains and reference", "6.3", None,
                      (f"reduction {mf['state_error_reduction']:.2e}" if not mf["fell"]
                       else f"fell at step {mf['steps_completed']}"), 1e4, mf["converged"],
                      "learning needs no model: it converges on the wrong-mass robot"))
    mult = mf["fixed_point_multipliers"]
    radius = max(math.hypot(*m) for m in mult) if mult else float("inf")
    out.append(record("model-free: learned gait's largest multiplier (robot 15 % heavier)", "6.3", None,
                      round(radius, 4), 1.0, radius < 1.0, "the wrong-mass robot's learned gait is stable too"))
    plots.loglog({"state": mf["_run"].rms_state_error, "input": mf["_run"].rms_input_error},
                 fig_dir / "fig_6_14b_rms_model_free.png", "Model-free learning: masses 15 % off, RMS errors")
    flat = walk_learn(cg, "pd", 200, slope_deg=0.0, prepared=(reference, kp, kd))
    out.append(record("designed gains from zero torque directly on flat ground", "6.3", None,
                      (f"fell at step {flat['steps_completed']}" if flat["fell"] else "walked"), None, flat["fell"],
                      "ok: it falls, which is why the headline uses a slope continuation"))
    fade = W.pd_ilc(cg, reference, 400, kp, kd, feedback=W.feedback_fade(100, 200))
    out.append(record("designed gains from zero torque on flat ground with fading reference PD feedback", "6.3", None,
                      f"fell at step {fade.steps_completed}" if fade.fell else "walked", None, fade.fell,
                      "ok: it falls too (feedback at full strength for 100 steps, then fading over 200)"))
    return out
