"""Thesis chapter 4: D-ILC with identical initial conditions (sections 4.6 and 4.7).

Each study function takes ``(fig_dir, quick)``, writes its figures into ``fig_dir`` and returns
its result records; :func:`run` runs :data:`STUDIES` in order. The pendulum gain cases are
learned in :mod:`ilc.experiments.chapter4_pendulum`; the figures are drawn in
:mod:`ilc.experiments.chapter4_figures`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import numpy as np

from ilc.experiments.chapter4_figures import (
    pendulum_case1_figures,
    pendulum_case2_figures,
    pendulum_case3_figures,
    siso_figures,
)
from ilc.experiments.chapter4_pendulum import learn_pendulum_case, rms_components
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.learn.laws import D
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import siso
from ilc.learn.runs import Reference, learn

TABLE_4_2 = {"angle": 1.2015e-15, "angular velocity": 2.2210e-15, "control input": 1.6876e-14}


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
            check=abs(rep.eigenvalues[0] - 0.75) < 1e-12,
            what="|eigenvalue - 0.75| < 1e-12",
            note="exact: read from the diagonal",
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
            check=sim_gap < 1e-12,
            what=f"max |du({hist.trials}) - T^{hist.trials - 1} du(1)| < 1e-12",
            note="the thesis: the input errors evolve as du(k+1) = T du(k) (eq. 4.44)",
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
            check=ok_bounds,
            what=f"every ratio over {len(rates)} trials <= sigma_max(T) = {rep.sigma_max:.6f}",
            note="the bound of Cor. 4.2 holds; the thesis cites 'Corollary 3.2', meaning 4.2",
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
            check=abs(rate - jordan) < 2e-3,
            what=f"within 2e-3 of the Jordan-block prediction {jordan:.4f}",
            note=f"the thesis' 0.75 is the limit k -> infinity, reached only algebraically: a "
            f"size-{m} Jordan block predicts 0.75 (k/(k-1))^(M-1) = {jordan:.4f} at k = {k_last}",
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
            check=bool(np.allclose(first, 0.75, atol=1e-12)),
            what=f"the rate of du(1, k) is 0.75 to 1e-12 at each of the first {len(first)} trials",
            note="the thesis: 'du(1, k) has rate 0.75 which equals the eigenvalue of T'",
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
            check=gap < 1e-10,
            what=f"max relative gap < 1e-10 over {len(predicted)} trials",
            note="the component-level evolution of section 4.5 (T^k from the binomial "
            "expansion of a Jordan block) is exact",
        )
    )
    siso_figures(fig_dir, t, rep, du, rates)
    return out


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
    case = learn_pendulum_case(0, quick)
    hist = case.hist
    out = [case.eigenvalue_record]
    growth, at = analysis.transient_growth(case.t, 3000)
    out.append(
        record(
            "pendulum case 1: transient growth max_k ||T^k|| (Longman)",
            "4.7.1",
            None,
            float(f"{growth:.4g}"),
            check=growth > 1.0,
            what="max_k ||T^k|| > 1: the errors grow before they decay",
            note=f"at k = {at}: a spectral radius of 0.975 still lets errors grow "
            f"{growth:.3g}-fold",
        )
    )
    final = rms_components(hist)
    tol = 1e-12
    for key, value in TABLE_4_2.items():
        out.append(
            record(
                f"pendulum case 1: final RMS {key} error after {hist.trials} swings",
                "4.7.1 (Table 4-2)",
                value,
                float(f"{final[key]:.4e}"),
                tol,
                check=final[key] < tol,
                what=f"final RMS {key} error < {tol:g}: machine precision, as in the thesis",
                note="machine-precision level; the exact digits depend on the reference",
            )
        )
    pendulum_case1_figures(fig_dir, case)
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
    case = learn_pendulum_case(1, quick)
    pendulum_case2_figures(fig_dir, case)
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
    case = learn_pendulum_case(2, quick)
    pendulum_case3_figures(fig_dir, case)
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
    case1, case2 = learn_pendulum_case(0, quick), learn_pendulum_case(1, quick)
    if not (case1.converged_at and case2.converged_at):
        return []
    earlier = case1.converged_at - case2.converged_at
    return [
        record(
            "pendulum: case 2 reaches RMS input error 1e-12 earlier than case 1 (swings)",
            "4.7.1.2",
            200,
            earlier,
            check=earlier > 0,
            what="case 2 reaches RMS input error 1e-12 before case 1",
            note="the thesis: 'convergence has been achieved 200 swings earlier than Case 1'. "
            "How much earlier depends on the initial errors, i.e. on the reference, which the "
            "thesis does not give (its 'fine-tuned PD controller'; ours: docs/conventions.md), "
            "and on the level called converged (ours: 1e-12); the ordering agrees",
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
