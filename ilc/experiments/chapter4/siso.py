"""Thesis chapter 4, section 4.6: D-ILC of the SISO example (figs 4.2-4.8).

The input-error operator T is lower triangular with one repeated eigenvalue (a Jordan chain):
every component ends up converging at its rate, the later ones after a transient.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ilc.experiments.chapter4.figures import (
    siso_figures,
)
from ilc.experiments.records import Record, record
from ilc.learn import analysis
from ilc.learn.laws import D
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import siso
from ilc.learn.runs import Reference, learn


def siso_study(fig_dir: Path, quick: bool = False) -> list[Record]:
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
    list of Record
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
    du = _iterated_errors(t, hist.input_error[0, :, 0], trials)
    norms = analysis.scaled_norms(du)
    alive = norms[1:] > 1e-290
    rates = norms[1:][alive] / norms[:-1][alive]
    out += _rate_records(rep, du, rates, m)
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


def _iterated_errors(t: np.ndarray, du0: np.ndarray, trials: int) -> np.ndarray:
    """Eq. 4.44 iterated on the errors themselves: ``du[k] = T du[k-1]``, shape (trials, M).

    They decay below 1e-300 instead of stalling at the rounding level of u, so the long-term
    rates of figs 4.6-4.8 stay visible (as in the thesis).
    """
    du = np.empty((trials, len(du0)))
    du[0] = du0
    for k in range(1, trials):
        du[k] = t @ du[k - 1]
    return du


def _rate_records(
    rep: analysis.SpectralReport, du: np.ndarray, rates: np.ndarray, m: int
) -> list[Record]:
    """The rates of ``||du||`` (``rates``, one per trial) against sigma_max(T), the Jordan-block
    prediction and the eigenvalue (``du``: the iterated errors, shape (trials, M))."""
    out = []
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
    return out
