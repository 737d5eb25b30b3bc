"""Thesis chapter 4: D-ILC with identical initial conditions (sections 4.6 and 4.7).

Each study function takes ``(fig_dir, quick)``, writes its figures into ``fig_dir`` and returns
its result records; :func:`run` runs :data:`STUDIES` in order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, NamedTuple, Optional

import numpy as np

from ilc import plots
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.learn.laws import D
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import pendulum, siso
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import LearningHistory, Reference, learn

PENDULUM_CASES = (  # section 4.7.1: gain, printed eigenvalue of T
    ("case 1", [0.0, 0.5], 0.9754),
    ("case 2", [0.5, 0.5], 0.9748),
    ("case 3", [0.5, 0.0], 0.9994),
)
PENDULUM_M = 40  # samples per swing, section 4.7
TABLE_4_2 = {"angle": 1.2015e-15, "angular velocity": 2.2210e-15, "control input": 1.6876e-14}


def _rms_components(hist) -> Dict[str, float]:
    """Final-trial RMS angle, angular velocity and input errors of ``hist``."""
    dx, du = hist.state_error[-1], hist.input_error[-1]
    return {
        "angle": float(np.sqrt(np.mean(dx[:, 0] ** 2))),
        "angular velocity": float(np.sqrt(np.mean(dx[:, 1] ** 2))),
        "control input": float(np.sqrt(np.mean(du**2))),
    }


def siso_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """D-ILC of the SISO example, section 4.6 (figs 4.2-4.8).

    The eigenvalue 0.75 of ``T``, simulated learning against ``T^k``, the rate bound
    ``sigma_max(T)`` (Cor. 4.2), the algebraic approach to 0.75 (Thm. 4.1) and the binomial
    (Jordan) prediction of the error components (section 4.5).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Iterate 600 trials instead of 2600.

    Returns
    -------
    list of dict
        The result records (see :func:`ilc.experiments.records.record`).
    """
    out = []
    plant, m = siso(), 20
    law = D(0.5)
    t = input_error_operator(plant, law, m)
    rep = analysis.analyse(t, block=1)
    out.append(
        record(
            "siso: eigenvalue of T",
            "4.6",
            0.75,
            float(rep.eigenvalues[0].real),
            1e-12,
            abs(rep.eigenvalues[0] - 0.75) < 1e-12,
            "exact: read from the diagonal",
        )
    )
    u_star = np.ones((m, 1))
    ref = Reference(plant.simulate(np.zeros(1), u_star), u_star)
    trials = 600 if quick else 2600
    hist = learn(plant, law, ref, min(trials, 200))
    power = np.linalg.matrix_power(t, hist.trials - 1)
    sim_gap = float(np.max(np.abs(hist.input_error[-1, :, 0] - power @ hist.input_error[0, :, 0])))
    out.append(
        record(
            "siso: simulated learning = T^k du(1)",
            "4.6 (eq. 4.44)",
            None,
            sim_gap,
            1e-12,
            sim_gap < 1e-12,
        )
    )
    # Eq. 4.44 iterated on the errors themselves: they decay below 1e-300 instead of stalling at
    # the rounding level of u, so the long-term rates of figs 4.6-4.8 stay visible (as in the
    # thesis).
    du = np.empty((trials, m))
    du[0] = hist.input_error[0, :, 0]
    for k in range(1, trials):
        du[k] = t @ du[k - 1]
    norms = analysis.scaled_norms(du)
    alive = norms[1:] > 1e-290
    rates = norms[1:][alive] / norms[:-1][alive]
    ok_bounds = bool(np.all(rates <= rep.sigma_max + 1e-12))
    out.append(
        record(
            "siso: ||du(k+1)||/||du(k)|| never exceeds sigma_max(T)",
            "4.6 (Cor. 4.2, fig. 4.8)",
            None,
            round(float(rates.max()), 6),
            rep.sigma_max,
            ok_bounds,
            f"sigma_max(T) = {rep.sigma_max:.6f}; the thesis cites 'Corollary 3.2', meaning 4.2",
        )
    )
    k_last = len(rates)
    # rate of the last component of a size-M Jordan chain
    jordan = 0.75 * (k_last / (k_last - 1)) ** (m - 1)
    rate = float(rates[-1])
    out.append(
        record(
            f"siso: rate of ||du|| at trial {k_last}",
            "4.6 (Thm. 4.1)",
            0.75,
            round(rate, 6),
            2e-3,
            abs(rate - jordan) < 2e-3,
            f"tends to 0.75 only algebraically: a size-{m} Jordan block predicts "
            f"0.75 (k/(k-1))^(M-1) = {jordan:.4f} here",
        )
    )
    first = analysis.per_sample_rates(du[:, :1])[:30, 0]
    out.append(
        record(
            "siso: rate of du(1, k) from the first trial",
            "4.6",
            0.75,
            round(float(np.nanmean(first)), 12),
            1e-12,
            bool(np.allclose(first, 0.75, atol=1e-12)),
        )
    )
    predicted = analysis.jordan_evolution(t, du[0], min(trials, 400))
    gap = float(np.max(np.abs(predicted - du[: len(predicted)]) / norms[: len(predicted), None]))
    out.append(
        record(
            "siso: binomial (Jordan) prediction of du(i, k) vs simulation, max rel gap",
            "4.5",
            None,
            gap,
            1e-10,
            gap < 1e-10,
        )
    )
    _siso_figures(fig_dir, t, rep, du, rates)
    return out


def _siso_figures(fig_dir: Path, t: np.ndarray, rep, du: np.ndarray, rates: np.ndarray) -> None:
    """Figs 4.2-4.8 of the SISO study: spectra, error components and convergence rates."""
    trials, m = du.shape
    sv = np.linalg.svd(t, compute_uv=False)
    plots.series(
        {"singular values": sv, "|eigenvalues|": np.abs(rep.eigenvalues)},
        fig_dir / "fig_4_2_sv_eig_siso.png",
        "Fig. 4.2: singular values and eigenvalues of T (siso)",
        "index",
        "value",
        marker="o-",
    )
    k = np.arange(1, trials + 1)
    plots.component_evolution(
        k,
        du,
        range(0, m, 2),
        fig_dir / "fig_4_3_input_errors_siso.png",
        "Fig. 4.3: evolution of input error components",
        "|du(i, k)|",
    )
    short = min(2 * m, trials)
    plots.component_evolution(
        k[:short],
        du[:short],
        range(0, m, 2),
        fig_dir / "fig_4_4_short_range_siso.png",
        "Fig. 4.4: short range (k <= 2M)",
        "|du(i, k)|",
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
            "|du(i, k)|",
        )
    comp_rates = analysis.per_sample_rates(np.where(np.abs(du) > 1e-290, du, np.nan))
    plots.component_evolution(
        k[1:],
        comp_rates,
        range(0, m, 3),
        fig_dir / "fig_4_7_rates_siso.png",
        "Fig. 4.7: per-sample convergence rates",
        "|du(i,k+1)| / |du(i,k)|",
        logy=False,
        hlines={"eig(T) = 0.75": 0.75},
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
        "rate",
    )


class _PendulumCase(NamedTuple):
    """One learned gain case of section 4.7.1."""

    name: str
    tag: str
    t: np.ndarray
    lam: float
    hist: LearningHistory
    eigenvalue_record: Dict
    converged_at: Optional[int]  # first swing (1-based) with RMS input error < 1e-12


def _learn_pendulum_case(index: int, quick: bool) -> _PendulumCase:
    """Build ``T`` of ``PENDULUM_CASES[index]`` and learn the pendulum reference with it."""
    name, kd, printed = PENDULUM_CASES[index]
    plant = pendulum("thesis")
    ref = pd_tracking_reference(plant, PENDULUM_M)
    law = D(kd)
    t = input_error_operator(plant, law, PENDULUM_M)
    rep = analysis.analyse(t, block=1)
    lam = float(rep.eigenvalues[0].real)
    rec = record(
        f"pendulum {name} (Kd = 0.5 x {[2 * v for v in kd]}): eigenvalue of T",
        "4.7.1",
        printed,
        round(lam, 6),
        5e-5,
        abs(lam - printed) < 5e-5,
    )
    trials = {"case 1": 2500, "case 2": 2500, "case 3": 4000 if quick else 20000}[name]
    hist = learn(plant, law, ref, trials, keep_every=max(1, trials // 2000))
    reached = np.nonzero(hist.rms_input_error < 1e-12)[0]
    converged_at = int(reached[0]) + 1 if reached.size else None
    return _PendulumCase(name, name.replace(" ", ""), t, lam, hist, rec, converged_at)


def _rms_figure(fig_dir: Path, case: _PendulumCase, fig: str) -> None:
    """The RMS input and state errors of ``case`` over the swings (figs 4.12, 4.18, 4.21)."""
    hist = case.hist
    plots.series(
        {"input": hist.rms_input_error, "angle+velocity": hist.rms_state_error},
        fig_dir / f"fig_{fig}_rms_pendulum_{case.tag}.png",
        f"Fig. {fig.replace('_', '.')}: RMS errors, {case.name}",
        "swing k",
        "RMS error",
        logy=True,
    )


def _rates_figure(
    fig_dir: Path, case: _PendulumCase, fig: str, samples, path: str, title: str
) -> None:
    """Per-sample convergence rates of ``case`` (needs every trial kept)."""
    kk = case.hist.kept + 1
    plots.component_evolution(
        kk[1:],
        analysis.per_sample_rates(case.hist.input_error[:, :, 0]),
        samples,
        fig_dir / path,
        f"Fig. {fig.replace('_', '.')}: {title}",
        "rate",
        logy=False,
        hlines={f"eig(T) = {case.lam:.4f}": case.lam},
    )


def pendulum_case1_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Pendulum D-ILC, case 1 (Kd = [0, 1] x 0.5), section 4.7.1 (Table 4-2, figs 4.10-4.17).

    The eigenvalue of ``T``, the transient growth of ``||T^k||`` and the final RMS errors of
    Table 4-2.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Unused: the case runs 2500 swings either way.

    Returns
    -------
    list of dict
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_pendulum_case(0, quick)
    hist = case.hist
    out = [case.eigenvalue_record]
    growth, at = analysis.transient_growth(case.t, 3000)
    out.append(
        record(
            "pendulum case 1: transient growth max_k ||T^k|| (Longman)",
            "4.7.1",
            None,
            float(f"{growth:.4g}"),
            None,
            True,
            f"at k = {at}: a spectral radius of 0.975 still lets errors grow {growth:.3g}-fold",
        )
    )
    final = _rms_components(hist)
    tol = 1e-12
    for key, value in TABLE_4_2.items():
        out.append(
            record(
                f"pendulum case 1: final RMS {key} error after {hist.trials} swings",
                "4.7.1 (Table 4-2)",
                value,
                float(f"{final[key]:.4e}"),
                tol,
                final[key] < tol,
                "machine-precision level; the exact digits depend on the reference",
            )
        )
    plots.tracking(
        hist,
        fig_dir / "fig_4_10_11_tracking_pendulum.png",
        "Figs 4.10-4.11: desired input and states, first and last swing",
    )
    plots.component_evolution(
        hist.kept + 1,
        hist.input_error[:, :, 0],
        (2, 5, 10, 20, 30, 39),
        fig_dir / "fig_4_13_input_error_pendulum.png",
        "Fig. 4.13: input error at selected samples (case 1)",
        "|du(i, k)|",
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
    return out


def pendulum_case2_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Pendulum D-ILC, case 2 (Kd = [1, 1] x 0.5), section 4.7.1.2 (figs 4.18-4.20).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Unused: the case runs 2500 swings either way.

    Returns
    -------
    list of dict
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_pendulum_case(1, quick)
    hist = case.hist
    if np.all(np.diff(hist.kept) == 1):
        plots.component_evolution(
            hist.kept + 1,
            hist.input_error[:, :, 0],
            (2, 10, 20, 39),
            fig_dir / f"fig_4_19_input_error_pendulum_{case.tag}.png",
            f"Fig. 4.19: input error at selected samples, {case.name}",
            "|du(i, k)|",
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
    return [case.eigenvalue_record]


def pendulum_case3_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Pendulum D-ILC, case 3 (Kd = [1, 0] x 0.5), section 4.7.1.3 (figs 4.21, 4.22).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Learn 4000 swings instead of 20000. Fig. 4.22 needs every swing kept; both runs keep
        every 2nd (quick) or 10th swing, so neither draws it.

    Returns
    -------
    list of dict
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_pendulum_case(2, quick)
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
    return [case.eigenvalue_record]


def pendulum_comparison_study(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Case 2 against case 1: which reaches RMS input error 1e-12 first, section 4.7.1.2.

    The thesis reports case 2 converging about 200 swings earlier. No figures.

    Parameters
    ----------
    fig_dir : Path
        Unused: the study writes no figures.
    quick : bool
        Passed to the learning runs (which do not depend on it for cases 1 and 2).

    Returns
    -------
    list of dict
        One record, or none if either case never reaches 1e-12.
    """
    case1, case2 = _learn_pendulum_case(0, quick), _learn_pendulum_case(1, quick)
    if not (case1.converged_at and case2.converged_at):
        return []
    earlier = case1.converged_at - case2.converged_at
    return [
        record(
            "pendulum: case 2 reaches RMS input error 1e-12 earlier than case 1 (swings)",
            "4.7.1.2",
            200,
            earlier,
            None,
            earlier > 0,
            "the thesis: 'about 200 swings earlier'",
        )
    ]


STUDIES = (
    siso_study,
    pendulum_case1_study,
    pendulum_case2_study,
    pendulum_case3_study,
    pendulum_comparison_study,
)


def run(fig_dir, quick: bool = False) -> List[Dict]:
    """Run every chapter 4 study in :data:`STUDIES` order.

    Parameters
    ----------
    fig_dir : str or Path
        Directory for the figures (must exist).
    quick : bool
        Fewer trials, for tests.

    Returns
    -------
    list of dict
        The records of all studies, concatenated in order.
    """
    fig_dir = Path(fig_dir)
    return [r for study in STUDIES for r in study(fig_dir, quick)]
