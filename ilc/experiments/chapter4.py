"""Thesis chapter 4: D-ILC with identical initial conditions (sections 4.6 and 4.7)."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import numpy as np

from ilc import plots
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.learn.laws import D
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import pendulum, siso
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import Reference, learn

PENDULUM_CASES = (  # section 4.7.1: gain, printed eigenvalue of T
    ("case 1", [0.0, 0.5], 0.9754),
    ("case 2", [0.5, 0.5], 0.9748),
    ("case 3", [0.5, 0.0], 0.9994),
)
TABLE_4_2 = {"angle": 1.2015e-15, "angular velocity": 2.2210e-15, "control input": 1.6876e-14}


def _rms_components(hist) -> Dict[str, float]:
    dx, du = hist.state_error[-1], hist.input_error[-1]
    return {"angle": float(np.sqrt(np.mean(dx[:, 0] ** 2))), "angular velocity": float(np.sqrt(np.mean(dx[:, 1] ** 2))),
            "control input": float(np.sqrt(np.mean(du**2)))}


def siso_study(fig_dir: Path, quick: bool) -> List[Dict]:
    out = []
    plant, m = siso(), 20
    law = D(0.5)
    t = input_error_operator(plant, law, m)
    rep = analysis.analyse(t, block=1)
    out.append(record("siso: eigenvalue of T", "4.6", 0.75, float(rep.eigenvalues[0].real), 1e-12,
                      abs(rep.eigenvalues[0] - 0.75) < 1e-12, "exact: read from the diagonal"))
    u_star = np.ones((m, 1))
    ref = Reference(plant.simulate(np.zeros(1), u_star), u_star)
    trials = 600 if quick else 2600
    hist = learn(plant, law, ref, min(trials, 200))
    sim_gap = float(np.max(np.abs(hist.input_error[-1, :, 0]
                                  - np.linalg.matrix_power(t, hist.trials - 1) @ hist.input_error[0, :, 0])))
    out.append(record("siso: simulated learning = T^k du(1)", "4.6 (eq. 4.44)", None, sim_gap, 1e-12, sim_gap < 1e-12))
    # Eq. 4.44 iterated on the errors themselves: they decay below 1e-300 instead of stalling at
    # the rounding level of u, so the long-term rates of figs 4.6-4.8 stay visible (as in the thesis).
    du = np.empty((trials, m))
    du[0] = hist.input_error[0, :, 0]
    for k in range(1, trials):
        du[k] = t @ du[k - 1]
    norms = analysis.scaled_norms(du)
    alive = norms[1:] > 1e-290
    rates = norms[1:][alive] / norms[:-1][alive]
    sv = np.linalg.svd(t, compute_uv=False)
    ok_bounds = bool(np.all(rates <= rep.sigma_max + 1e-12))
    out.append(record("siso: ||du(k+1)||/||du(k)|| never exceeds sigma_max(T)", "4.6 (Cor. 4.2, fig. 4.8)", None,
                      round(float(rates.max()), 6), rep.sigma_max, ok_bounds,
                      f"sigma_max(T) = {rep.sigma_max:.6f}; the thesis cites 'Corollary 3.2', meaning 4.2"))
    k_last = len(rates)
    jordan = 0.75 * (k_last / (k_last - 1)) ** (m - 1)  # rate of the last component of a size-M Jordan chain
    rate = float(rates[-1])
    out.append(record(f"siso: rate of ||du|| at trial {k_last}", "4.6 (Thm. 4.1)", 0.75, round(rate, 6), 2e-3,
                      abs(rate - jordan) < 2e-3,
                      f"tends to 0.75 only algebraically: a size-{m} Jordan block predicts 0.75 (k/(k-1))^(M-1) = "
                      f"{jordan:.4f} here"))
    first = per_first = analysis.per_sample_rates(du[:, :1])[:30, 0]
    out.append(record("siso: rate of du(1, k) from the first trial", "4.6", 0.75, round(float(np.nanmean(first)), 12),
                      1e-12, bool(np.allclose(per_first, 0.75, atol=1e-12))))
    predicted = analysis.jordan_evolution(t, du[0], min(trials, 400))
    gap = float(np.max(np.abs(predicted - du[: len(predicted)]) / norms[: len(predicted), None]))
    out.append(record("siso: binomial (Jordan) prediction of du(i, k) vs simulation, max rel gap", "4.5", None, gap,
                      1e-10, gap < 1e-10))

    plots.series({"singular values": sv, "|eigenvalues|": np.abs(rep.eigenvalues)}, fig_dir / "fig_4_2_sv_eig_siso.png",
                 "Fig. 4.2: singular values and eigenvalues of T (siso)", "index", "value", marker="o-")
    k = np.arange(1, trials + 1)
    plots.component_evolution(k, du, range(0, m, 2), fig_dir / "fig_4_3_input_errors_siso.png",
                              "Fig. 4.3: evolution of input error components", "|du(i, k)|")
    short = min(2 * m, trials)
    plots.component_evolution(k[:short], du[:short], range(0, m, 2), fig_dir / "fig_4_4_short_range_siso.png",
                              "Fig. 4.4: short range (k <= 2M)", "|du(i, k)|")
    for fig, lo, hi, label in (("4_5", 2 * m, min(trials, 400), "medium range"),
                               ("4_6", max(0, trials - 400), trials, "long range")):
        plots.component_evolution(k[lo:hi], du[lo:hi], range(0, m, 2), fig_dir / f"fig_{fig}_{label.replace(' ', '_')}"
                                  "_siso.png", f"Fig. {fig.replace('_', '.')}: {label}", "|du(i, k)|")
    comp_rates = analysis.per_sample_rates(np.where(np.abs(du) > 1e-290, du, np.nan))
    plots.component_evolution(k[1:], comp_rates, range(0, m, 3), fig_dir / "fig_4_7_rates_siso.png",
                              "Fig. 4.7: per-sample convergence rates", "|du(i,k+1)| / |du(i,k)|", logy=False,
                              hlines={"eig(T) = 0.75": 0.75})
    plots.series({"||du(k+1)|| / ||du(k)||": rates, "sigma_max(T)": np.full(len(rates), rep.sigma_max),
                  "|eig(T)|": np.full(len(rates), 0.75)}, fig_dir / "fig_4_8_rate_bounds_siso.png",
                 "Fig. 4.8: bounds of the convergence rate", "trial k", "rate")
    return out


def pendulum_study(fig_dir: Path, quick: bool) -> List[Dict]:
    out = []
    plant, m = pendulum("thesis"), 40
    ref = pd_tracking_reference(plant, m)
    converged_at = {}
    for name, kd, printed in PENDULUM_CASES:
        law = D(kd)
        t = input_error_operator(plant, law, m)
        rep = analysis.analyse(t, block=1)
        lam = float(rep.eigenvalues[0].real)
        out.append(record(f"pendulum {name} (Kd = 0.5 x {[2 * v for v in kd]}): eigenvalue of T", "4.7.1",
                          printed, round(lam, 6), 5e-5, abs(lam - printed) < 5e-5))
        trials = {"case 1": 2500, "case 2": 2500, "case 3": 4000 if quick else 20000}[name]
        hist = learn(plant, law, ref, trials, keep_every=max(1, trials // 2000))
        reached = np.nonzero(hist.rms_input_error < 1e-12)[0]
        converged_at[name] = int(reached[0]) + 1 if reached.size else None
        tag = name.replace(" ", "")
        if name == "case 1":
            growth, at = analysis.transient_growth(t, 3000)
            out.append(record("pendulum case 1: transient growth max_k ||T^k|| (Longman)", "4.7.1", None,
                              float(f"{growth:.4g}"), None, True,
                              f"at k = {at}: a spectral radius of 0.975 still lets errors grow {growth:.3g}-fold"))
            final = _rms_components(hist)
            tol = 1e-12
            for key, value in TABLE_4_2.items():
                out.append(record(f"pendulum case 1: final RMS {key} error after {hist.trials} swings",
                                  "4.7.1 (Table 4-2)", value, float(f"{final[key]:.4e}"), tol,
                                  final[key] < tol,
                                  "machine-precision level; the exact digits depend on the reference"))
            plots.tracking(hist, fig_dir / "fig_4_10_11_tracking_pendulum.png",
                           "Figs 4.10-4.11: desired input and states, first and last swing")
            kk = hist.kept + 1
            plots.component_evolution(kk, hist.input_error[:, :, 0], (2, 5, 10, 20, 30, 39),
                                      fig_dir / "fig_4_13_input_error_pendulum.png",
                                      "Fig. 4.13: input error at selected samples (case 1)", "|du(i, k)|")
            rates = analysis.per_sample_rates(hist.input_error[:, :, 0]) if np.all(np.diff(hist.kept) == 1) else None
            if rates is not None:
                plots.component_evolution(kk[1:], rates, (5, 10, 20, 30, 39), fig_dir / "fig_4_17_rates_pendulum.png",
                                          "Fig. 4.17: long-term rates (case 1)", "rate", logy=False,
                                          hlines={f"eig(T) = {lam:.4f}": lam})
        if name != "case 1" and np.all(np.diff(hist.kept) == 1):
            ev_fig, rate_fig = {"case 2": ("4_19", "4_20"), "case 3": (None, "4_22")}[name]
            kk = hist.kept + 1
            if ev_fig:
                plots.component_evolution(kk, hist.input_error[:, :, 0], (2, 10, 20, 39),
                                          fig_dir / f"fig_{ev_fig}_input_error_pendulum_{tag}.png",
                                          f"Fig. {ev_fig.replace('_', '.')}: input error at selected samples, {name}",
                                          "|du(i, k)|")
            plots.component_evolution(kk[1:], analysis.per_sample_rates(hist.input_error[:, :, 0]), (10, 20, 39),
                                      fig_dir / f"fig_{rate_fig}_rates_pendulum_{tag}.png",
                                      f"Fig. {rate_fig.replace('_', '.')}: convergence rates, {name}", "rate",
                                      logy=False, hlines={f"eig(T) = {lam:.4f}": lam})
        fig = {"case 1": "4_12", "case 2": "4_18", "case 3": "4_21"}[name]
        plots.series({"input": hist.rms_input_error, "angle+velocity": hist.rms_state_error},
                     fig_dir / f"fig_{fig}_rms_pendulum_{tag}.png", f"Fig. {fig.replace('_', '.')}: RMS errors, {name}",
                     "swing k", "RMS error", logy=True)
    if converged_at["case 1"] and converged_at["case 2"]:
        earlier = converged_at["case 1"] - converged_at["case 2"]
        out.append(record("pendulum: case 2 reaches RMS input error 1e-12 earlier than case 1 (swings)", "4.7.1.2",
                          200, earlier, None, earlier > 0, "the thesis: 'about 200 swings earlier'"))
    return out


def run(fig_dir, quick: bool = False) -> List[Dict]:
    fig_dir = Path(fig_dir)
    return siso_study(fig_dir, quick) + pendulum_study(fig_dir, quick)
