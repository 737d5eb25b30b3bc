"""Thesis chapter 6: cyclic ILC teaches the compass gait to walk (figs 6.1-6.17).

:func:`run` runs the studies in order, each a function that returns its records and writes
its figures:

1. :func:`impulse_study`: section 6.1, D-ILC with impulses (flat, slope, slope with 0.1 Kd);
2. :func:`reference_study`: the PD reference gait of sections 6.2-6.3;
3. :func:`thesis_gains_study`: the section 6.3 gains on the linearised learning loop;
4. :func:`designed_gains_study`: the designed gains on it;
5. :func:`thesis_gains_run_study`: learning with the section 6.3 gains (fig. 6.17);
6. :func:`headline_study`: learning with the designed gains from zero torque (figs 6.6-6.16);
7. :func:`prediction_study`: the observed convergence rate against the operator's;
8. :func:`basin_study`: the largest initial torque error that still converges;
9. :func:`model_free_study`: learning on a robot whose masses are 15 % off the model;
10. :func:`flat_start_study`: starting on flat ground, without and with fading feedback.

The studies after the first share a :class:`Setup` (reference gait, both gain sets, run
lengths), made once by :func:`prepare`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.core.spectra import spectral_radius
from ilc.errors import InputError
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.sim.hybrid import SimulationOptions, WalkResult, simulate_step
from ilc.sim.inputs import ZeroOrderHold
from ilc.walker.job import reference_and_gains
from ilc.walker.job import run as walk_learn
from ilc.walker.learning_operator import design_gains, input_block_radii, learning_operator
from ilc.walker.pd_ilc import feedback_fade, pd_ilc, torque_basin
from ilc.walker.reference import WalkerReference
from ilc.walker.result import WalkLearnResult
from ilc.walker.trials import run_trial

SLOPE_DEG = -3.0


# -- figures -------------------------------------------------------------------------------------


def _impulse_figures(
    result: WalkLearnResult,
    fig_dir: Path,
    tag: str,
    fig_torque: str,
    fig_phase: Optional[str] = None,
) -> List[str]:
    res = result.run
    figs = [
        str(
            plots.series(
                {"ankle impulse": res.torques[:, 0], "hip impulse": res.torques[:, 1]},
                fig_dir / f"fig_{fig_torque}_torques_{tag}.png",
                f"Fig. {fig_torque.replace('_', '.')}: cyclic D-ILC impulses, {tag}",
                "step",
                "impulse (N m s)",
            )
        )
    ]
    if fig_phase and res.steps:
        last = WalkResult(res.steps[-10:])
        for i, s in enumerate(last.steps):
            s.index = i
        figs.append(
            str(
                plots.phase_portrait(
                    last,
                    fig_dir / f"fig_{fig_phase}_phase_{tag}.png",
                    f"Fig. {fig_phase.replace('_', '.')}: last 10 steps, {tag}",
                )
            )
        )
    return figs


def plot_walk_learn(result: WalkLearnResult, plot_dir) -> List[str]:
    """Figures of one ``ilc walk-learn`` run (what ``--plot-dir`` writes).

    Parameters
    ----------
    result : WalkLearnResult
        From :func:`ilc.walker.job.run` with ``keep_run=True``.
    plot_dir : str or Path
        An existing folder.

    Returns
    -------
    list of str
        The figure files written.

    Raises
    ------
    ilc.errors.InputError
        ``result`` holds no run (it was computed without ``keep_run=True``).
    """
    if result.run is None or (result.method == "pd" and result.reference is None):
        raise InputError("plot_walk_learn needs a result computed with keep_run=True")
    fig_dir = Path(plot_dir)
    if result.method == "d-impulse":
        return _impulse_figures(result, fig_dir, "walk_learn", "6_1", "6_2")
    return _pd_figures(result, fig_dir, "")


def _pd_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> List[str]:
    res, ref = result.run, result.reference
    figs = []
    m = ref.samples
    k = np.arange(1, res.steps_completed + 1)
    last_u = res.u[-1]
    for j, (joint, f_torque, f_err, f_rate) in enumerate(
        (("ankle", "6_6", "6_10", "6_11"), ("hip", "6_7", "6_12", "6_13"))
    ):
        figs.append(
            str(
                plots.series(
                    {
                        "reference u*": ref.u[:, j],
                        "first step": res.u[0][:, j],
                        f"step {res.steps_completed}": last_u[:, j],
                    },
                    fig_dir / f"fig_{f_torque}_{joint}_torque{suffix}.png",
                    f"Fig. {f_torque.replace('_', '.')}: tracking the {joint} torque",
                    "sample i",
                    "torque (N m)",
                    marker="o-",
                )
            )
        )
        du = ref.u[None, :, j] - res.u[:, :, j]
        figs.append(
            str(
                plots.component_evolution(
                    k,
                    du,
                    range(m),
                    fig_dir / f"fig_{f_err}_{joint}_input_error{suffix}.png",
                    f"Fig. {f_err.replace('_', '.')}: {joint} input error per sample",
                    "|du(i, k)|",
                )
            )
        )
        figs.append(
            str(
                plots.component_evolution(
                    k[1:],
                    analysis.per_sample_rates(du),
                    range(0, m, 2),
                    fig_dir / f"fig_{f_rate}_{joint}_rates{suffix}.png",
                    f"Fig. {f_rate.replace('_', '.')}: {joint} input error rates",
                    "rate",
                    logy=False,
                    hlines={"operator": result.learning_operator_spectral_radius},
                )
            )
        )
    # Angles at the samples of the last step against the reference (figs 6.8, 6.9).
    trial = run_trial(compass_gait, res.x0[-1], last_u, ref, {"slope": 0.0})
    for j, (name, fig) in enumerate(
        (("stance foot angle q1", "6_8"), ("hip joint angle q2", "6_9"))
    ):
        figs.append(
            str(
                plots.series(
                    {
                        "reference": ref.x[:, j],
                        f"step {res.steps_completed}": trial.x_samples[:, j],
                    },
                    fig_dir / f"fig_{fig}_angle_q{j + 1}{suffix}.png",
                    f"Fig. {fig.replace('_', '.')}: tracking the {name}",
                    "sample i",
                    "rad",
                    marker="o-",
                )
            )
        )
    figs.append(
        str(
            plots.loglog(
                {"state": res.rms_state_error, "input": res.rms_input_error},
                fig_dir / f"fig_6_14_rms_loglog{suffix}.png",
                "Fig. 6.14: RMS state and input errors (log-log)",
            )
        )
    )
    step = simulate_step(
        compass_gait,
        res.x0[-1],
        ZeroOrderHold(last_u, ref.sample_time, after="hold"),
        {"slope": 0.0},
        SimulationOptions(record_trajectory=True),
    )
    for j, (name, fig) in enumerate((("ankle (stance leg)", "6_15"), ("hip", "6_16"))):
        figs.append(
            str(
                plots.phase_xy(
                    step.x[:, j],
                    step.x[:, 2 + j],
                    fig_dir / f"fig_{fig}_phase_{j}{suffix}.png",
                    f"Fig. {fig.replace('_', '.')}: {name} joint, last step",
                    f"q{j + 1} (rad)",
                    f"dq{j + 1} (rad/s)",
                )
            )
        )
    return figs


def _largest_multiplier(result: WalkLearnResult, default=None):
    mult = result.fixed_point_multipliers
    return max(math.hypot(*m) for m in mult) if mult else default


# -- section 6.1 ---------------------------------------------------------------------------------


def impulse_study(fig_dir: Path) -> List[Dict]:
    """Section 6.1: cyclic D-ILC with impulses, 500 steps on flat ground, on the slope, and on
    the slope with 0.1 Kd (figs 6.1-6.5)."""
    out: List[Dict] = []
    printed_steps = {"flat": (20, "6.1.1"), "slope": (40, "6.1.2")}
    for tag, slope, scale, f_torque, f_phase in (
        ("flat", 0.0, 1.0, "6_1", "6_2"),
        ("slope", SLOPE_DEG, 1.0, "6_3", "6_4"),
        ("slope_kd_0.1", SLOPE_DEG, 0.1, "6_5", None),
    ):
        res = walk_learn(
            compass_gait, "d-impulse", 500, slope_deg=slope, kd_scale=scale, keep_run=True
        )
        _impulse_figures(res, fig_dir, tag, f_torque, f_phase)
        if tag in printed_steps:
            torques = res.run.torques
            final = torques[-1]
            off = np.max(np.abs(torques - final), axis=1) > 0.01 * np.max(np.abs(final))
            settled = int(np.nonzero(off)[0][-1]) + 2 if off.any() else 1
            printed, sec = printed_steps[tag]
            out.append(
                record(
                    f"D-ILC impulses, {tag}: steps until the torques stay within 1 % "
                    "of their final value",
                    sec,
                    printed,
                    settled,
                    None,
                    res.converged,
                    "the thesis reads 'steady state' off its figure; ours is measured (1 % band)",
                )
            )
        radius = _largest_multiplier(res)
        out.append(
            record(
                f"D-ILC impulses, {tag}: converged to a periodic gait (torque constant to 1e-9)",
                "6.1",
                None,
                res.converged,
                None,
                res.converged,
                f"final impulse {np.round(res.final_torque, 5).tolist()} N m s"
                if res.final_torque
                else "",
            )
        )
        if radius is not None:
            out.append(
                record(
                    f"D-ILC impulses, {tag}: learned gait's largest multiplier",
                    "6.1",
                    None,
                    round(radius, 4),
                    1.0,
                    radius < 1.0,
                    "a stable fixed point of the step map",
                )
            )
    return out


# -- sections 6.2-6.3 ----------------------------------------------------------------------------


@dataclass
class Setup:
    """What the PD-ILC studies share.

    Attributes
    ----------
    reference : WalkerReference
        The reference gait (``M`` samples).
    kp_thesis, kd_thesis : ndarray, shape (2, 4)
        The section 6.3 gains.
    kp, kd : ndarray, shape (2, 4)
        The designed gains.
    worst, nominal : float
        The designed gains' spectral radius: worst over +-15 % masses, and nominal.
    steps, continuation : int
        Learning steps of the long runs, and steps of their slope continuation.
    """

    reference: WalkerReference
    kp_thesis: np.ndarray
    kd_thesis: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    worst: float
    nominal: float
    steps: int
    continuation: int


def prepare(quick: bool = False) -> Setup:
    """The reference gait, the section 6.3 and the designed gains, and the run lengths."""
    reference, kp_th, kd_th = reference_and_gains(compass_gait, "thesis")
    kp, kd, worst, nominal = design_gains(compass_gait, reference)
    return Setup(
        reference,
        kp_th,
        kd_th,
        kp,
        kd,
        worst,
        nominal,
        1200 if quick else 4000,
        300 if quick else 1000,
    )


def reference_study(setup: Setup) -> List[Dict]:
    """The reference gait's closed-loop multiplier."""
    rho_ref = float(np.max(np.abs(setup.reference.multipliers)))
    return [
        record(
            "PD reference gait: closed-loop multiplier (Newton fixed point)",
            "6.3",
            None,
            round(rho_ref, 4),
            1.0,
            rho_ref < 1.0,
            "PD (5, 1) + gravity-difference feedforward at 0.1 s, tracking the passive "
            "-3 deg gait; exactly periodic",
        )
    ]


def thesis_gains_study(setup: Setup) -> List[Dict]:
    """The section 6.3 gains on the linearised learning loop: whole and per-input radii."""
    cg = compass_gait
    op_th = learning_operator(cg, setup.reference, setup.kp_thesis, setup.kd_thesis)
    rho_th = spectral_radius(op_th)
    ankle_th, hip_th = input_block_radii(op_th, cg.n_x, cg.n_u)
    out = [
        record(
            "section 6.3 gains: spectral radius of the whole linearised learning loop",
            "6.3",
            None,
            round(rho_th, 5),
            None,
            rho_th > 1.0,
            "about our reference the full loop (state and both torques) sits just outside "
            "the unit circle, so these gains cannot learn it (ok: that is what the run "
            "below shows)",
        )
    ]
    for joint, printed, value in (("ankle", 0.9951, ankle_th), ("hip", 0.9952, hip_th)):
        out.append(
            record(
                f"section 6.3 gains: spectral radius of the {joint} input-error block",
                "6.3",
                printed,
                round(value, 5),
                None,
                value < 1.0,
                "differs on purpose: the thesis' value is about its own, unpublished "
                "reference gait; ok: below 1, as in the thesis",
            )
        )
    return out


def designed_gains_study(setup: Setup) -> List[Dict]:
    """The designed gains: their radii and the steps for 5 time constants per input."""
    cg = compass_gait
    out = [
        record(
            "designed gains: spectral radius (nominal / worst of +-15 % masses)",
            "6.3",
            None,
            [round(setup.nominal, 4), round(setup.worst, 4)],
            1.0,
            setup.worst < 1.0,
        )
    ]
    op = learning_operator(cg, setup.reference, setup.kp, setup.kd)
    for joint, printed, value in zip(
        ("ankle", "hip"), (1016, 1040), input_block_radii(op, cg.n_x, cg.n_u)
    ):
        five_tau = 5.0 / -math.log(value)
        out.append(
            record(
                f"designed gains: steps for 5 time constants of the {joint} input error",
                "6.3",
                printed,
                round(five_tau, 1),
                None,
                five_tau < printed,
                "differs on purpose: the designed gains converge much faster than the "
                "section 6.3 ones",
            )
        )
    return out


def thesis_gains_run_study(setup: Setup, fig_dir: Path) -> List[Dict]:
    """Learning with the section 6.3 gains, same start and continuation (fig. 6.17)."""
    res = walk_learn(
        compass_gait,
        "pd",
        setup.steps // 2,
        gains="thesis",
        continuation_steps=setup.continuation,
        prepared=(setup.reference, setup.kp_thesis, setup.kd_thesis),
        keep_run=True,
    )
    out = [
        record(
            "section 6.3 gains, same start and continuation: outcome",
            "6.3",
            None,
            (
                f"fell at step {res.steps_completed}"
                if res.fell
                else f"RMS state error {res.rms_state_error[-1]:.2e}"
            ),
            None,
            not res.converged,
            "ok: as the linearised loop predicts, these gains do not learn this reference",
        )
    ]
    plots.loglog(
        {"state": res.run.rms_state_error, "input": res.run.rms_input_error},
        fig_dir / "fig_6_17_rms_thesis_gains.png",
        "Fig. 6.17: RMS errors with the section 6.3 gains",
    )
    return out


def headline_study(setup: Setup, fig_dir: Path) -> List[Dict]:
    """The headline run: designed gains, zero torque, slope continuation (figs 6.6-6.16)."""
    head = walk_learn(
        compass_gait,
        "pd",
        setup.steps,
        continuation_steps=setup.continuation,
        prepared=(setup.reference, setup.kp, setup.kd),
        keep_run=True,
    )
    _pd_figures(head, fig_dir, "")
    red = head.state_error_reduction
    radius = _largest_multiplier(head, float("inf"))
    return [
        record(
            f"headline: RMS state error reduction over {setup.steps} steps from zero torque",
            "6.3",
            None,
            float(f"{red:.3e}"),
            1e4,
            head.converged and red >= 1e4,
            head.strategy,
        ),
        record(
            "headline: learned feedforward gait's largest multiplier",
            "6.3",
            None,
            round(radius, 4),
            1.0,
            radius < 1.0,
            "feedforward alone, no feedback: a stable fixed point",
        ),
    ]


def prediction_study(setup: Setup, fig_dir: Path) -> List[Dict]:
    """Predicted against observed convergence near the reference (from 0.99 u*)."""
    near = pd_ilc(
        compass_gait, setup.reference, 150, setup.kp, setup.kd, u_init=0.99 * setup.reference.u
    )
    rms = near.rms_state_error
    observed = float((rms[120] / rms[60]) ** (1 / 60))
    nominal = setup.nominal
    plots.series(
        {
            "observed RMS state error": rms,
            "predicted (spectral radius)^k": rms[0] * nominal ** np.arange(len(rms)),
        },
        fig_dir / "fig_6_predicted_vs_observed.png",
        "Predicted against observed convergence",
        "step",
        "RMS state error",
        logy=True,
    )
    return [
        record(
            "near the reference: observed per-step rate vs the operator's spectral radius",
            "6.3",
            None,
            [round(observed, 4), round(nominal, 4)],
            0.02,
            abs(observed - nominal) < 0.02,
        )
    ]


def basin_study(setup: Setup, quick: bool = False) -> List[Dict]:
    """The largest initial torque error that still converges on flat ground (bisection)."""
    largest = torque_basin(
        compass_gait,
        setup.reference,
        setup.kp,
        setup.kd,
        steps=600,
        resolution=1 / 8 if quick else 1 / 64,
    )
    return [
        record(
            "basin: largest initial torque error (fraction of u*) that still converges on "
            "flat ground",
            "6.3",
            None,
            largest,
            None,
            largest >= 0.5,
            "bisection; start at x*(1), feedforward only; converged = RMS state error "
            "< 1e-8 in 600 steps without a fall",
        )
    ]


def model_free_study(setup: Setup, fig_dir: Path) -> List[Dict]:
    """The headline run on a robot whose masses are 15 % off the model (fig. 6.14b)."""
    mf = walk_learn(
        compass_gait,
        "pd",
        setup.steps,
        continuation_steps=setup.continuation,
        mass_error=0.15,
        prepared=(setup.reference, setup.kp, setup.kd),
        keep_run=True,
    )
    radius = _largest_multiplier(mf, float("inf"))
    out = [
        record(
            "model-free: masses 15 % off the model, same gains and reference",
            "6.3",
            None,
            (
                f"reduction {mf.state_error_reduction:.2e}"
                if not mf.fell
                else f"fell at step {mf.steps_completed}"
            ),
            1e4,
            mf.converged,
            "learning needs no model: it converges on the wrong-mass robot",
        ),
        record(
            "model-free: learned gait's largest multiplier (robot 15 % heavier)",
            "6.3",
            None,
            round(radius, 4),
            1.0,
            radius < 1.0,
            "the wrong-mass robot's learned gait is stable too",
        ),
    ]
    plots.loglog(
        {"state": mf.run.rms_state_error, "input": mf.run.rms_input_error},
        fig_dir / "fig_6_14b_rms_model_free.png",
        "Model-free learning: masses 15 % off, RMS errors",
    )
    return out


def flat_start_study(setup: Setup) -> List[Dict]:
    """The designed gains from zero torque directly on flat ground, without and with a fading
    reference PD feedback: both fall (why the headline uses a slope continuation)."""
    flat = walk_learn(
        compass_gait, "pd", 200, slope_deg=0.0, prepared=(setup.reference, setup.kp, setup.kd)
    )
    fade = pd_ilc(
        compass_gait, setup.reference, 400, setup.kp, setup.kd, feedback=feedback_fade(100, 200)
    )
    return [
        record(
            "designed gains from zero torque directly on flat ground",
            "6.3",
            None,
            (f"fell at step {flat.steps_completed}" if flat.fell else "walked"),
            None,
            flat.fell,
            "ok: it falls, which is why the headline uses a slope continuation",
        ),
        record(
            "designed gains from zero torque on flat ground with fading reference PD feedback",
            "6.3",
            None,
            f"fell at step {fade.steps_completed}" if fade.fell else "walked",
            None,
            fade.fell,
            "ok: it falls too (feedback at full strength for 100 steps, then fading over 200)",
        ),
    ]


def run(fig_dir, quick: bool = False) -> List[Dict]:
    """All chapter 6 studies in order; their records, concatenated."""
    fig_dir = Path(fig_dir)
    out = impulse_study(fig_dir)
    setup = prepare(quick)
    out += reference_study(setup)
    out += thesis_gains_study(setup)
    out += designed_gains_study(setup)
    out += thesis_gains_run_study(setup, fig_dir)
    out += headline_study(setup, fig_dir)
    out += prediction_study(setup, fig_dir)
    out += basin_study(setup, quick)
    out += model_free_study(setup, fig_dir)
    out += flat_start_study(setup)
    return out
