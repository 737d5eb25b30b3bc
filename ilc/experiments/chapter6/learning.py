"""Thesis chapter 6, learning to walk: the modified PD-ILC of eq. 6.4 on the compass gait.

The section 6.3 gains and the designed gains learn the flat-ground reference from zero torque
(figs 6.6-6.17); the observed rate against the learning operator's, the basin of initial torque
errors, a robot whose masses are 15 % off the model and a start on flat ground. Every study
takes the chapter's shared :class:`~ilc.experiments.chapter6.gains.Setup`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.experiments.chapter6.figures import learned_gait_animation, pd_figures, rms_series
from ilc.experiments.chapter6.gains import (
    Setup,
)
from ilc.experiments.chapter6.impulse import largest_multiplier
from ilc.experiments.records import Record, record
from ilc.walker.pd_ilc import feedback_fade, pd_ilc, torque_basin
from ilc.walker.run import WalkLearnSpec, run_spec


def _prepared(setup: Setup) -> tuple:
    """Chapter 6's law with the designed gains: ``(reference, kp, kd)`` for ``prepared=``."""
    return setup.reference, setup.kp, setup.kd


def thesis_gains_run_study(setup: Setup, fig_dir: Path) -> list[Record]:
    """Learning with the section 6.3 gains, same start and continuation (fig. 6.17)."""
    spec = WalkLearnSpec.defaults_for(
        compass_gait, steps=setup.steps // 2, gains="thesis", continuation_steps=setup.continuation
    )
    prepared = (setup.reference, setup.kp_thesis, setup.kd_thesis)
    res = run_spec(compass_gait, spec, prepared=prepared, keep_run=True)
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
            check=not res.converged,
            what="the run does not converge (a fall, or no 1e4-fold drop of the RMS state error "
            "to < 1e-8), as the linearised loop predicts",
            note="disagrees with the thesis, whose errors with these gains 'have minimized after "
            "1000 steps' about its own reference; about ours the spectral radius of their "
            "whole learning loop exceeds 1, so they do not learn it",
        )
    ]
    plots.loglog(
        rms_series(res.run),
        fig_dir / "fig_6_17_rms_thesis_gains.png",
        "Fig. 6.17: RMS errors with the section 6.3 gains",
    )
    return out


def headline_study(setup: Setup, fig_dir: Path) -> list[Record]:
    """The headline run: designed gains, zero torque, slope continuation (figs 6.6-6.16)."""
    spec = WalkLearnSpec.defaults_for(
        compass_gait, steps=setup.steps, continuation_steps=setup.continuation
    )
    head = run_spec(compass_gait, spec, prepared=_prepared(setup), keep_run=True)
    pd_figures(head, fig_dir, "")
    learned_gait_animation(head, fig_dir / "anim_6_learned_flat.gif")
    red = head.state_error_reduction
    radius = largest_multiplier(head, float("inf"))
    return [
        record(
            f"headline: RMS state error reduction over {setup.steps} steps from zero torque",
            "6.3",
            None,
            float(f"{red:.3e}"),
            check=head.converged and red >= 1e4,
            what="converged: the RMS state error fell >= 1e4-fold to < 1e-8, without a fall",
            note="the thesis: modified cyclic PD-ILC learns the torques of a steady gait "
            f"(figs 6.6-6.14); ours from zero torque, {head.strategy}",
        ),
        record(
            "headline: learned feedforward gait's largest multiplier",
            "6.3",
            None,
            round(radius, 4),
            check=radius < 1.0,
            what="every multiplier of the learned gait's step map inside the unit circle",
            note="feedforward alone, no feedback: a stable fixed point, the thesis' 'stable "
            "gait' (figs 6.15, 6.16)",
        ),
    ]


def prediction_study(setup: Setup, fig_dir: Path) -> list[Record]:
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
        "step k (from 0.99 u*)",
        "RMS state error (q: rad, dq: rad/s)",
        logy=True,
        styles={"predicted (spectral radius)^k": {"ls": "--", "color": "k", "zorder": 5}},
    )
    return [
        record(
            "near the reference: observed per-step rate vs the operator's spectral radius",
            "6.3",
            None,
            [round(observed, 4), round(nominal, 4)],
            check=abs(observed - nominal) < 0.02,
            what="the observed rate (steps 60-120 from 0.99 u*) within 0.02 of the predicted",
            note="[observed, predicted]: the linearised learning loop predicts how fast "
            "learning converges near the reference",
        )
    ]


def basin_study(setup: Setup, quick: bool = False) -> list[Record]:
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
            check=largest >= 0.5,
            what="learning still converges from an initial torque error of 50 % of u*",
            note="bisection; start at x*(1), feedforward only; converged = RMS state error "
            "< 1e-8 in 600 steps without a fall",
        )
    ]


def model_free_study(setup: Setup, fig_dir: Path) -> list[Record]:
    """The headline run on a robot whose masses are 15 % off the model (fig. 6.14b)."""
    spec = WalkLearnSpec.defaults_for(
        compass_gait, steps=setup.steps, continuation_steps=setup.continuation, mass_error=0.15
    )
    mf = run_spec(compass_gait, spec, prepared=_prepared(setup), keep_run=True)
    radius = largest_multiplier(mf, float("inf"))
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
            check=mf.converged,
            what="converged: the RMS state error fell >= 1e4-fold to < 1e-8, without a fall",
            note="learning needs no model: it converges on the wrong-mass robot",
        ),
        record(
            "model-free: learned gait's largest multiplier (robot 15 % heavier)",
            "6.3",
            None,
            round(radius, 4),
            check=radius < 1.0,
            what="every multiplier of the learned gait's step map inside the unit circle",
            note="the wrong-mass robot's learned gait is stable too",
        ),
    ]
    plots.loglog(
        rms_series(mf.run),
        fig_dir / "fig_6_14b_rms_model_free.png",
        "Model-free learning: masses 15 % off, RMS errors",
    )
    return out


def flat_start_study(setup: Setup) -> list[Record]:
    """The designed gains from zero torque directly on flat ground, without and with a fading
    reference PD feedback: both fall (why the headline uses a slope continuation)."""
    spec = WalkLearnSpec.defaults_for(compass_gait, steps=200, slope_deg=0.0)
    flat = run_spec(compass_gait, spec, prepared=_prepared(setup))
    fade = pd_ilc(
        compass_gait, setup.reference, 400, setup.kp, setup.kd, feedback=feedback_fade(100, 200)
    )
    return [
        record(
            "designed gains from zero torque directly on flat ground",
            "6.3",
            None,
            (f"fell at step {flat.steps_completed}" if flat.fell else "walked"),
            check=flat.fell,
            what="the walk falls within 200 steps",
            note="it falls, which is why the headline uses a slope continuation",
        ),
        record(
            "designed gains from zero torque on flat ground with fading reference PD feedback",
            "6.3",
            None,
            f"fell at step {fade.steps_completed}" if fade.fell else "walked",
            check=fade.fell,
            what="the walk falls within 400 steps",
            note="it falls too (feedback at full strength for 100 steps, then fading over 200)",
        ),
    ]
