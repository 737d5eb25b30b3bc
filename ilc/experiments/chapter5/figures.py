"""Thesis chapter 5, figures: the cyclic D- and PD-ILC cases on the pendulum (figs 5.1-5.18).

:func:`cyclic_d_figures` draws case 1 (figs 5.2-5.7), :func:`evolution_figures` the input
errors and their rates of a PD-ILC case, :func:`rms_figure` the RMS errors of any case.
"""

from __future__ import annotations

from pathlib import Path

from ilc import plots
from ilc.learn import analysis
from ilc.learn.runs import LearningHistory

SWING_K = "trial (swing) k"
PENDULUM_LABELS = ("input u (rad/s^2)", "theta (rad)", "omega (rad/s)")
RMS_FIGURES = ("5_1", "5_9", "5_14")  # figure of the RMS errors per case


def cyclic_d_figures(fig_dir: Path, hist: LearningHistory) -> None:
    """Case 1, cyclic D-ILC: input and velocity errors, tracking (figs 5.2-5.4, 5.7)."""
    plots.component_evolution(
        hist.kept + 1,
        hist.input_error[:, :, 0],
        (0, 5, 10, 19),
        fig_dir / "fig_5_4_input_error_cyclic_d.png",
        "Fig. 5.4: input error at selected samples, cyclic D-ILC",
        "du(i, k) (rad/s^2)",
        logy=False,
        xlabel=SWING_K,
    )
    plots.component_evolution(
        hist.kept + 1,
        hist.state_error[:, :, 1],
        (1, 5, 10, 19),
        fig_dir / "fig_5_7_velocity_error_cyclic_d.png",
        "Fig. 5.7: velocity error, cyclic D-ILC",
        "|d omega(i, k)| (rad/s)",
        xlabel=SWING_K,
    )
    plots.tracking(
        hist,
        fig_dir / "fig_5_2_3_tracking_cyclic_d.png",
        "Figs 5.2-5.3: cyclic D-ILC tracking",
        labels=PENDULUM_LABELS,
        trial="swing",
    )


def evolution_figures(
    fig_dir: Path,
    hist: LearningHistory,
    idx: int,
    name: str,
    rho: float,
    ev_fig: str,
    rate_fig: str,
) -> None:
    """Input error components and their per-sample convergence rates of a PD-ILC case."""
    kk = hist.kept + 1
    du = hist.input_error[:, :, 0]
    plots.component_evolution(
        kk,
        du,
        (0, 5, 10, 19),
        fig_dir / f"fig_{ev_fig}_input_error_cyclic_case{idx}.png",
        f"Fig. {ev_fig.replace('_', '.')}: input error evolution, {name}",
        "|du(i, k)| (rad/s^2)",
        xlabel=SWING_K,
    )
    plots.rate_evolution(
        kk[1:],
        analysis.per_sample_rates(du, kk),
        du,
        (0, 10, 19),
        fig_dir / f"fig_{rate_fig}_rates_cyclic_case{idx}.png",
        f"Fig. {rate_fig.replace('_', '.')}: convergence rates, {name}",
        rho,
        f"max |eig(T)| = {rho:.4f}",
        xlabel=SWING_K,
    )


def rms_figure(fig_dir: Path, hist: LearningHistory, idx: int, name: str) -> None:
    """RMS initial-state and input errors over the swings (figs 5.1, 5.9, 5.14)."""
    fig = RMS_FIGURES[idx - 1]
    plots.series(
        {"initial state x(1)": hist.rms_initial_state_error, "input u": hist.rms_input_error},
        fig_dir / f"fig_{fig}_rms_cyclic_case{idx}.png",
        f"Fig. {fig.replace('_', '.')}: RMS initial-state and input errors, {name}",
        SWING_K,
        "RMS error (x(1): rad, rad/s; u: rad/s^2)",
        logy=True,
        start=1,
    )
