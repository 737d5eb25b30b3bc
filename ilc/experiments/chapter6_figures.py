"""Thesis chapter 6, figures: what the walking-learning runs draw (figs 6.1-6.16).

:func:`impulse_figures` draws a D-ILC impulse run (figs 6.1-6.5), :func:`pd_figures` a PD-ILC
run (figs 6.6-6.16) and :func:`plot_walk_learn` picks between them for ``ilc walk-learn``.
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.errors import InputError
from ilc.learn import analysis
from ilc.sim.hybrid import SimulationOptions, WalkResult, simulate_step
from ilc.sim.inputs import ZeroOrderHold
from ilc.walker.result import WalkLearnResult
from ilc.walker.trials import run_trial


def impulse_figures(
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
        return impulse_figures(result, fig_dir, "walk_learn", "6_1", "6_2")
    return pd_figures(result, fig_dir, "")


def pd_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> List[str]:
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
