"""Thesis chapter 4, figures: the SISO study (figs 4.2-4.8) and the pendulum cases
(figs 4.10-4.22).

:func:`siso_figures` draws the SISO study; :func:`pendulum_case1_figures`,
:func:`pendulum_case2_figures` and :func:`pendulum_case3_figures` draw one learned
:class:`~ilc.experiments.chapter4.pendulum.PendulumCase` each.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ilc import plots
from ilc.learn import analysis

if TYPE_CHECKING:
    from ilc.experiments.chapter4.pendulum import PendulumCase

SWING_K = "trial (swing) k"
PENDULUM_LABELS = ("input u (rad/s^2)", "theta (rad)", "omega (rad/s)")
DU = "|du(i, k)| (rad/s^2)"  # the thesis input matrix [0, 1]^T: u is an angular acceleration


def siso_figures(fig_dir: Path, t: np.ndarray, rep, du: np.ndarray, rates: np.ndarray) -> None:
    """Figs 4.2-4.8 of the SISO study: spectra, error components and convergence rates."""
    trials, m = du.shape
    sv = np.linalg.svd(t, compute_uv=False)
    plots.series(
        {"singular values": sv, "|eigenvalues|": np.abs(rep.eigenvalues)},
        fig_dir / "fig_4_2_sv_eig_siso.png",
        "Fig. 4.2: singular values and eigenvalues of T (siso)",
        "index j (largest first)",
        "singular value / |eigenvalue| (-)",
        marker="o-",
        integer_x=True,
        start=1,
    )
    k = np.arange(1, trials + 1)
    plots.component_evolution(
        k,
        du,
        range(0, m, 2),
        fig_dir / "fig_4_3_input_errors_siso.png",
        "Fig. 4.3: evolution of input error components",
        "|du(i, k)| (-)",
    )
    short = min(2 * m, trials)
    plots.component_evolution(
        k[:short],
        du[:short],
        range(0, m, 2),
        fig_dir / "fig_4_4_short_range_siso.png",
        "Fig. 4.4: short range (k <= 2M)",
        "|du(i, k)| (-)",
    )
    for fig, lo, hi, label in (
        ("4_5", 2 * m, min(trials, 400), "medium range"),
        ("4_6", max(0, trials - 400), trials, "long range"),
    ):
        plots.component_evolution(
            k[lo:hi],
            du[lo:hi],
            range(0, m, 2),
            fig_dir / f"fig_{fig}_{label.replace(' ', '_')}_siso.png",
            f"Fig. {fig.replace('_', '.')}: {label}",
            "|du(i, k)| (-)",
        )
    comp_rates = analysis.per_sample_rates(np.where(np.abs(du) > 1e-290, du, np.nan))
    plots.rate_evolution(
        k[1:],
        comp_rates,
        du,
        range(0, m, 3),
        fig_dir / "fig_4_7_rates_siso.png",
        "Fig. 4.7: per-sample convergence rates",
        0.75,
        "eig(T) = 0.75",
        noise=0.0,  # exact iteration of eq. 4.44: no rounding floor to hide
    )
    plots.series(
        {
            "||du(k+1)|| / ||du(k)||": rates,
            "sigma_max(T)": np.full(len(rates), rep.sigma_max),
            "|eig(T)|": np.full(len(rates), 0.75),
        },
        fig_dir / "fig_4_8_rate_bounds_siso.png",
        "Fig. 4.8: bounds of the convergence rate",
        "trial k",
        "rate (-)",
        start=1,
    )


def _rms_figure(fig_dir: Path, case: PendulumCase, fig: str) -> None:
    """The RMS input and state errors of ``case`` over the swings (figs 4.12, 4.18, 4.21)."""
    hist = case.hist
    plots.series(
        {"input u": hist.rms_input_error, "state (theta, omega)": hist.rms_state_error},
        fig_dir / f"fig_{fig}_rms_pendulum_{case.tag}.png",
        f"Fig. {fig.replace('_', '.')}: RMS errors, {case.name}",
        SWING_K,
        "RMS error (u: rad/s^2; theta: rad, omega: rad/s)",
        logy=True,
        start=1,
    )


def _rates_figure(
    fig_dir: Path, case: PendulumCase, fig: str, samples, path: str, title: str
) -> None:
    """Per-sample convergence rates of ``case`` (needs every trial kept)."""
    kk = case.hist.kept + 1
    du = case.hist.input_error[:, :, 0]
    plots.rate_evolution(
        kk[1:],
        analysis.per_sample_rates(du),
        du,
        samples,
        fig_dir / path,
        f"Fig. {fig.replace('_', '.')}: {title}",
        case.lam,
        f"eig(T) = {case.lam:.4f}",
        xlabel=SWING_K,
    )


def pendulum_case1_figures(fig_dir: Path, case: PendulumCase) -> None:
    """Case 1: tracking, input error, long-term rates and RMS errors (figs 4.10-4.13, 4.17)."""
    hist = case.hist
    plots.tracking(
        hist,
        fig_dir / "fig_4_10_11_tracking_pendulum.png",
        "Figs 4.10-4.11: desired input and states, first and last swing",
        labels=PENDULUM_LABELS,
        trial="swing",
    )
    plots.component_evolution(
        hist.kept + 1,
        hist.input_error[:, :, 0],
        (2, 5, 10, 20, 30, 39),
        fig_dir / "fig_4_13_input_error_pendulum.png",
        "Fig. 4.13: input error at selected samples (case 1)",
        DU,
        xlabel=SWING_K,
    )
    if np.all(np.diff(hist.kept) == 1):
        _rates_figure(
            fig_dir,
            case,
            "4_17",
            (5, 10, 20, 30, 39),
            "fig_4_17_rates_pendulum.png",
            "long-term rates (case 1)",
        )
    _rms_figure(fig_dir, case, "4_12")


def pendulum_case2_figures(fig_dir: Path, case: PendulumCase) -> None:
    """Case 2: input error, rates and RMS errors (figs 4.18-4.20)."""
    hist = case.hist
    if np.all(np.diff(hist.kept) == 1):
        plots.component_evolution(
            hist.kept + 1,
            hist.input_error[:, :, 0],
            (2, 10, 20, 39),
            fig_dir / f"fig_4_19_input_error_pendulum_{case.tag}.png",
            f"Fig. 4.19: input error at selected samples, {case.name}",
            DU,
            xlabel=SWING_K,
        )
        _rates_figure(
            fig_dir,
            case,
            "4_20",
            (10, 20, 39),
            f"fig_4_20_rates_pendulum_{case.tag}.png",
            f"convergence rates, {case.name}",
        )
    _rms_figure(fig_dir, case, "4_18")


def pendulum_case3_figures(fig_dir: Path, case: PendulumCase) -> None:
    """Case 3: RMS errors, and the rates if every swing was kept (figs 4.21, 4.22)."""
    if np.all(np.diff(case.hist.kept) == 1):
        _rates_figure(
            fig_dir,
            case,
            "4_22",
            (10, 20, 39),
            f"fig_4_22_rates_pendulum_{case.tag}.png",
            f"convergence rates, {case.name}",
        )
    _rms_figure(fig_dir, case, "4_21")
