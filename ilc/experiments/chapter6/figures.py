"""Thesis chapter 6, figures: what the walking-learning runs draw (figs 6.1-6.16).

:func:`impulse_figures` draws a D-ILC impulse run (figs 6.1-6.5), :func:`pd_figures` a PD-ILC
run (figs 6.6-6.16) and :func:`plot_walk_learn` picks between them for ``ilc walk-learn``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.errors import InputError
from ilc.learn import analysis
from ilc.plots.animation import animate_walk
from ilc.sim.hybrid import SimulationOptions, WalkResult, simulate_step, walk
from ilc.sim.inputs import ZeroOrderHold
from ilc.walker.run.result import WalkLearnResult
from ilc.walker.run.spec import CONTINUATION_STEPS
from ilc.walker.trials import run_trial

# Chapter 6's start of the slope continuation (degrees; the compass gait declares it too).
CONTINUATION_SLOPE_DEG = -3.0
# The reference in figs 6.6-6.9: dashed, on top of the learned curve it would hide under.
REFERENCE_STYLE = {"ls": "--", "color": "k", "lw": 1.4, "zorder": 5}
STATE_RMS = "state (q: rad, dq: rad/s)"
INPUT_RMS = "input (N m)"
# The learned torques stall about 1e-11 N m from u* (integration and event-location error):
# rates from torque errors below this fraction of the largest are noise and are not drawn.
WALKER_NOISE = 1e-9


def rms_series(run) -> dict:
    """The RMS state and input errors of a PD-ILC run, labelled with their units."""
    return {STATE_RMS: run.rms_state_error, INPUT_RMS: run.rms_input_error}


def impulse_figures(
    result: WalkLearnResult,
    fig_dir: Path,
    tag: str,
    fig_torque: str,
    fig_phase: str | None = None,
) -> list[str]:
    """Figures of a D-ILC impulse run: the impulses per step and the last 10 steps' phase portrait.

    Parameters
    ----------
    result : WalkLearnResult
        A ``"d-impulse"`` run computed with ``keep_run=True``.
    fig_dir : Path
        An existing folder.
    tag : str
        The run's name in the file names and titles (e.g. ``"flat"``).
    fig_torque, fig_phase : str
        Thesis figure numbers with ``_`` for ``.`` (e.g. ``"6_1"``); no phase portrait
        without ``fig_phase``.

    Returns
    -------
    list of str
        The figure files written.
    """
    res = result.run
    figs = [
        str(
            plots.series(
                {"ankle impulse": res.torques[:, 0], "hip impulse": res.torques[:, 1]},
                fig_dir / f"fig_{fig_torque}_torques_{tag}.png",
                f"Fig. {fig_torque.replace('_', '.')}: cyclic D-ILC impulses, {tag}",
                "step k",
                "impulse (N m s)",
                start=1,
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


def plot_walk_learn(result: WalkLearnResult, plot_dir) -> list[str]:
    """Figures of one ``ilc walk-learn`` run (what ``--plot-dir`` writes).

    Parameters
    ----------
    result : WalkLearnResult
        From :func:`ilc.walker.run.jobs.run_spec` with ``keep_run=True``.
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


def pd_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> list[str]:
    """Figures of a PD-ILC run (figs 6.6-6.16): torques, angles, errors, rates, phase planes.

    Parameters
    ----------
    result : WalkLearnResult
        A ``"pd"`` run computed with ``keep_run=True`` (it holds the run and the reference).
    fig_dir : Path
        An existing folder.
    suffix : str
        Appended to every file name (``""`` for ``ilc walk-learn``).

    Returns
    -------
    list of str
        The figure files written.
    """
    res = result.run
    figs = _joint_figures(result, fig_dir, suffix)
    figs += _angle_figures(result, fig_dir, suffix)
    figs.append(
        str(
            plots.loglog(
                rms_series(res),
                fig_dir / f"fig_6_14_rms_loglog{suffix}.png",
                "Fig. 6.14: RMS state and input errors (log-log)",
            )
        )
    )
    figs += _phase_figures(result, fig_dir, suffix)
    return figs


def _joint_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> list[str]:
    """Per joint: its torque against the reference, its input errors and their rates (figs
    6.6, 6.7 and 6.10-6.13)."""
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
                        "first step": res.u[0][:, j],
                        f"step {res.steps_completed}": last_u[:, j],
                        "reference u*": ref.u[:, j],
                    },
                    fig_dir / f"fig_{f_torque}_{joint}_torque{suffix}.png",
                    f"Fig. {f_torque.replace('_', '.')}: tracking the {joint} torque",
                    "sample i within the step",
                    f"{joint} torque u{j + 1} (N m)",
                    marker="o-",
                    styles={"reference u*": REFERENCE_STYLE},
                    integer_x=True,
                    start=1,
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
                    f"|du{j + 1}(i, k)| (N m)",
                    xlabel="step k",
                )
            )
        )
        figs.append(
            str(
                plots.rate_evolution(
                    k[1:],
                    analysis.per_sample_rates(du),
                    du,
                    range(0, m, 2),
                    fig_dir / f"fig_{f_rate}_{joint}_rates{suffix}.png",
                    f"Fig. {f_rate.replace('_', '.')}: {joint} input error rates",
                    result.learning_operator_spectral_radius,
                    "spectral radius of the learning operator "
                    f"({result.learning_operator_spectral_radius:.4f})",
                    xlabel="step k",
                    noise=WALKER_NOISE,
                )
            )
        )
    return figs


def _angle_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> list[str]:
    """The angles at the samples of the last step against the reference (figs 6.8, 6.9)."""
    res, ref = result.run, result.reference
    last_u = res.u[-1]
    figs = []
    trial = run_trial(compass_gait, res.x0[-1], last_u, ref, {"slope": 0.0})
    for j, (name, fig) in enumerate(
        (("stance foot angle q1", "6_8"), ("hip joint angle q2", "6_9"))
    ):
        figs.append(
            str(
                plots.series(
                    {
                        f"step {res.steps_completed}": trial.x_samples[:, j],
                        "reference": ref.x[:, j],
                    },
                    fig_dir / f"fig_{fig}_angle_q{j + 1}{suffix}.png",
                    f"Fig. {fig.replace('_', '.')}: tracking the {name}",
                    "sample i within the step",
                    f"q{j + 1} (rad)",
                    marker="o-",
                    styles={"reference": REFERENCE_STYLE},
                    integer_x=True,
                    start=1,
                )
            )
        )
    return figs


def _phase_figures(result: WalkLearnResult, fig_dir: Path, suffix: str) -> list[str]:
    """Phase planes of both joints over the last step (figs 6.15, 6.16)."""
    res, ref = result.run, result.reference
    last_u = res.u[-1]
    figs = []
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


def headline_figure(
    result: WalkLearnResult,
    path,
    continuation_steps: int = CONTINUATION_STEPS,
    slope_deg: float = CONTINUATION_SLOPE_DEG,
) -> Path:
    """The README's headline figure (docs/learning_to_walk.png): the RMS state and input
    errors of an ``ilc walk-learn --method pd`` run per step, the slope continuation shaded.

    Parameters
    ----------
    result : WalkLearnResult
        A ``"pd"`` run computed with ``keep_run=True``.
    path : str or Path
        The PNG to write.
    continuation_steps, slope_deg : int, float
        The slope continuation of the run: the ground flattens from ``slope_deg`` to flat over
        the first ``continuation_steps`` steps.

    Returns
    -------
    Path
        The file written.
    """
    if result.run is None:
        raise InputError("headline_figure needs a result computed with keep_run=True")
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for (label, y), colour in zip(
        rms_series(result.run).items(), ("tab:blue", "tab:orange"), strict=False
    ):
        ax.semilogy(np.arange(1, len(y) + 1), y, lw=1.4, color=colour, label=label)
    ax.axvspan(1, continuation_steps, color="0.88", zorder=0)
    ax.text(
        continuation_steps / 2,
        0.5,
        f"slope continuation:\nground flattens\nfrom {slope_deg:g} deg to flat",
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="center",
        fontsize=9,
        color="0.25",
    )
    ax.text(
        continuation_steps + 0.5 * (len(result.run.rms_state_error) - continuation_steps),
        0.5,
        "flat ground",
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="center",
        fontsize=9,
        color="0.25",
    )
    ax.set_xlim(0, len(result.run.rms_state_error))
    title = "A compass gait learns to walk on flat ground from zero torque (PD-ILC)"
    return plots.finish(fig, ax, path, title, "step k", "RMS error per step")


def learned_gait_animation(result: WalkLearnResult, path, steps: int = 4) -> Path:
    """A GIF of the learned feedforward gait of a ``"pd"`` run walking ``steps`` steps on flat
    ground: the final torques held (zero-order hold) every step, no feedback, from the learned
    gait's fixed point (or the last step's start if it has none)."""
    if result.run is None or result.reference is None:
        raise InputError("learned_gait_animation needs a result computed with keep_run=True")
    x0 = result.fixed_point if result.fixed_point is not None else result.run.x0[-1]
    gait = walk(
        compass_gait,
        np.asarray(x0, dtype=float),
        steps,
        ZeroOrderHold(result.run.u[-1], result.reference.sample_time, after="hold"),
        {"slope": 0.0},
        SimulationOptions(record_trajectory=True),
    )
    return animate_walk(
        compass_gait,
        gait,
        {"slope": 0.0},
        path,
        f"learned gait, flat ground, after {result.steps_completed} steps",
    )
