"""Thesis chapter 5: cyclic (no-reset) D- and PD-ILC on the damped pendulum (section 5.5)."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import numpy as np

from ilc import plots
from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.learn.laws import PD, D
from ilc.learn.operators import input_error_operator, theorem_5_1_eigenvector
from ilc.learn.plants import pendulum
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import learn

M = 20  # section 5.5: 20 samples per swing (docs/conventions.md, thesis note 7)
EQ_5_35 = [0.022787842232275, 0.0, 0.223548732298617]  # first three entries; the rest repeat the third
EQ_5_37 = [0.022851482876001, -0.000115687661548, 0.224087250705004, 0.224030418650714, 0.223973601009918,
           0.223916797778979, 0.223860008954231, 0.223803234532024, 0.223746474508705, 0.223689728880617,
           0.223632997644116, 0.223576280795552, 0.223519578331271, 0.223462890247629, 0.223406216540975,
           0.223349557207666, 0.223292912244056, 0.223236281646501, 0.223179665411357, 0.223123063534982,
           0.223066476013736, 0.223009902843975]
CASES = (  # name, law, printed (max |eig|, second |eig| or None), thesis final RMS (initial state, input)
    ("case 1: cyclic D-ILC", D([0.5, 0.5]), (1.0, 0.9749), None),
    ("case 2: cyclic PD-ILC", PD([0.5, 0.5], [0.5, 0.5]), (0.9944, None), (1.6184e-16, 3.8579e-15)),
    ("case 3: cyclic PD-ILC, Kp << Kd", PD([0.05, 0.05], [0.5, 0.5]), (0.9949, 0.9762), (1.6184e-16, 4.4479e-15)),
)


def run(fig_dir, quick: bool = False) -> List[Dict]:
    fig_dir = Path(fig_dir)
    plant = pendulum("thesis")
    ref = pd_tracking_reference(plant, M)
    out: List[Dict] = []
    for idx, (name, law, printed, final_rms) in enumerate(CASES, start=1):
        t = input_error_operator(plant, law, M, cyclic=True)
        rep = analysis.analyse(t, block=1, first_input=plant.n)
        rho = rep.spectral_radius
        out.append(record(f"{name}: max |eig(T)|", "5.5", printed[0], round(rho, 6), 5e-5, abs(rho - printed[0]) < 5e-5))
        if printed[1] is not None:
            lam2 = rep.second_ratio * rho
            out.append(record(f"{name}: second |eig(T)|", "5.5", printed[1], round(lam2, 6), 5e-5,
                              abs(lam2 - printed[1]) < 5e-5))
        plots.eigenvalue_map(rep.eigenvalues, fig_dir / f"fig_5_eigenvalues_case{idx}.png",
                             f"Eigenvalues of the cyclic operator, {name}")
        trials = (1500 if idx == 1 else 9000) // (4 if quick else 1)
        hist = learn(plant, law, ref, trials, cyclic=True, keep_every=max(1, trials // 1500))
        if idx == 1:
            v = rep.dominant_eigenvector
            gap = float(np.max(np.abs(v[:3] - EQ_5_35)))
            out.append(record("case 1: dominant eigenvector entries 1-3 (eq. 5.35)", "5.5.1", EQ_5_35,
                              [round(float(x), 15) for x in v[:3]], 1e-12, gap < 1e-12))
            v51 = theorem_5_1_eigenvector(plant, M)
            d51 = float(np.linalg.norm(v - v51))
            out.append(record("case 1: dominant eigenvector vs the Theorem 5.1 construction (eq. 5.15)", "5.1",
                              None, d51, 1e-10, d51 < 1e-10))
            tail = hist.rms_input_error[-200:]
            drift = float(np.ptp(tail) / tail.mean())
            out.append(record("case 1: RMS input error settles at a constant offset", "5.5.1", 0.8984,
                              round(float(tail[-1]), 4), None, drift < (1e-2 if quick else 1e-6) and tail[-1] > 1e-3,
                              "offset level depends on the (unprinted) reference; the thesis prints 0.8984"))
            vel = np.abs(hist.state_error[-1][:, 1]).max()
            tol = 1e-2 if quick else 1e-6
            out.append(record("case 1: velocity error converges while the angle keeps an offset", "5.5.1", None,
                              float(f"{vel:.3e}"), tol, vel < tol))
            plots.component_evolution(hist.kept + 1, hist.input_error[:, :, 0], (0, 5, 10, 19),
                                      fig_dir / "fig_5_4_input_error_cyclic_d.png",
                                      "Fig. 5.4: input error at selected samples, cyclic D-ILC", "du(i, k)", logy=False)
            plots.component_evolution(hist.kept + 1, hist.state_error[:, :, 1], (1, 5, 10, 19),
                                      fig_dir / "fig_5_7_velocity_error_cyclic_d.png",
                                      "Fig. 5.7: velocity error, cyclic D-ILC", "|dw(i, k)|")
            plots.tracking(hist, fig_dir / "fig_5_2_3_tracking_cyclic_d.png", "Figs 5.2-5.3: cyclic D-ILC tracking")
        else:
            final = (float(hist.rms_initial_state_error[-1]), float(hist.rms_input_error[-1]))
            tol = 1e-3 if quick else 1e-12  # quick: a quarter of the swings
            for what, th, ours in zip(("initial state", "input"), final_rms, final):
                out.append(record(f"{name}: final RMS {what} error after {hist.trials} swings", "5.5", th,
                                  float(f"{ours:.4e}"), tol, ours < tol,
                                  "machine-precision level; the digits depend on the reference"))
        if idx > 1:
            ev_fig, rate_fig = {2: ("5_12", "5_13"), 3: ("5_17", "5_18")}[idx]
            kk = hist.kept + 1
            plots.component_evolution(kk, hist.input_error[:, :, 0], (0, 5, 10, 19),
                                      fig_dir / f"fig_{ev_fig}_input_error_cyclic_case{idx}.png",
                                      f"Fig. {ev_fig.replace('_', '.')}: input error evolution, {name}", "|du(i, k)|")
            plots.component_evolution(kk[1:], analysis.per_sample_rates(hist.input_error[:, :, 0], kk), (0, 10, 19),
                                      fig_dir / f"fig_{rate_fig}_rates_cyclic_case{idx}.png",
                                      f"Fig. {rate_fig.replace('_', '.')}: convergence rates, {name}", "rate",
                                      logy=False, hlines={f"max |eig| = {rho:.4f}": rho})
        if idx == 3:
            gap = float(np.max(np.abs(rep.dominant_eigenvector - EQ_5_37)))
            out.append(record("case 3: dominant eigenvector (eq. 5.37)", "5.5.3", EQ_5_37,
                              [round(float(v), 15) for v in rep.dominant_eigenvector], 1e-9, gap < 1e-9,
                              f"max abs difference {gap:.1e}"))
        fig = {1: "5_1", 2: "5_9", 3: "5_14"}[idx]
        plots.series({"initial state": hist.rms_initial_state_error, "input": hist.rms_input_error},
                     fig_dir / f"fig_{fig}_rms_cyclic_case{idx}.png",
                     f"Fig. {fig.replace('_', '.')}: RMS initial-state and input errors, {name}", "swing k",
                     "RMS error", logy=True)

    # Fig. 5.21: stability region of cyclic PD-ILC over (Kp, Kd) = (a, b) x [1, 1].
    n = 21 if quick else 41
    kp_s, kd_s = np.linspace(0, 2.0, n), np.linspace(0.02, 2.0, n)
    radius = analysis.stability_map(lambda a, b: input_error_operator(plant, PD([a, a], [b, b]), M, cyclic=True),
                                    kp_s, kd_s)
    plots.heat_map(kp_s, kd_s, radius, fig_dir / "fig_5_21_stability_map.png",
                   "Fig. 5.21: spectral radius of cyclic PD-ILC (white: 1)", "Kp (x [1, 1])", "Kd (x [1, 1])")
    stable = float(np.mean(radius < 1.0))
    out.append(record("stability map: fraction of the (Kp, Kd) grid with spectral radius < 1", "5.6", None,
                      round(stable, 3), None, 0.0 < stable < 1.0, "a bounded stable sector, as in fig. 5.21"))
    return out
