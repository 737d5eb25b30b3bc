"""Thesis chapter 3: passive walking on flat ground and down the -3 degree slope, the linearised
model against the nonlinear one, and the effect of +-20 % hip and leg mass (figs 3.3-3.10)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List

import numpy as np

from generated import compass_gait
from ilc import plots
from ilc.experiments.records import record
from ilc.sim.hybrid import SimulationOptions, walk
from ilc.sim.linearised import simulate_linear
from ilc.sim.poincare import fixed_point

THESIS_X0 = np.array([0.2, -0.4, -0.8, 2.1])  # section 3.3.1
THESIS_SLOPE = math.radians(-3.0)  # section 3.4.2, downhill
RECORD = SimulationOptions(record_trajectory=True)


def passive_flat(steps: int = 10):
    return walk(compass_gait, THESIS_X0, steps, params={"slope": 0.0}, options=RECORD)


def passive_slope(steps: int = 30):
    return walk(compass_gait, THESIS_X0, steps, params={"slope": THESIS_SLOPE}, options=RECORD)


def run(fig_dir, quick: bool = False) -> List[Dict]:
    fig_dir = Path(fig_dir)
    cg = compass_gait
    out: List[Dict] = []

    flat = passive_flat(10)
    plots.stick_diagram(cg, flat, {"slope": 0.0}, fig_dir / "fig_3_3_stick_flat.png",
                        "Fig. 3.3: passive compass gait, flat ground, 10 steps")
    plots.phase_portrait(flat, fig_dir / "fig_3_4_phase_flat.png", "Fig. 3.4: one leg, flat ground, 10 steps")
    lengths = [s.step_length for s in flat.steps]
    losses = [s.energy_pre - s.energy_post for s in flat.steps]
    out.append(record("flat ground: steps completed of 10", "3.3.1", None, len(flat.steps), None,
                      len(flat.steps) == 10 and not flat.fell))
    out.append(record("flat ground: step length decreases every step", "3.3.1", None,
                      bool(np.all(np.diff(lengths) < 0)), None, bool(np.all(np.diff(lengths) < 0)),
                      "the thesis: 'steps ... getting smaller and smaller'"))
    out.append(record("flat ground: energy lost at every impact (J, smallest)", "3.3.1", None, float(min(losses)),
                      None, min(losses) > 0))

    slope = passive_slope(12 if quick else 30)
    plots.stick_diagram(cg, slope, {"slope": THESIS_SLOPE}, fig_dir / "fig_3_6_stick_slope.png",
                        "Fig. 3.6: passive compass gait down a 3 degree slope")
    plots.phase_portrait(slope, fig_dir / "fig_3_7_limit_cycle_slope.png", "Fig. 3.7: limit cycle down the slope")
    fp = fixed_point(cg, slope.steps[-1].x_post, params={"slope": THESIS_SLOPE})
    plots.eigenvalue_map(fp.multipliers, fig_dir / "fig_3_7b_multipliers_slope.png",
                         "Floquet multipliers of the -3 degree passive gait", "multipliers")
    out.append(record("slope -3 deg: fixed point residual", "3.4.2", None, fp.residual, 1e-10, fp.residual <= 1e-10))
    out.append(record("slope -3 deg: post-impact fixed point [q1, q2, dq1, dq2]", "3.4.2", None,
                      [round(float(v), 6) for v in fp.state], None, True))
    out.append(record("slope -3 deg: step period (s)", "3.4.2", None, round(fp.period, 6), None, True))
    out.append(record("slope -3 deg: largest multiplier modulus", "3.4.2", None, round(fp.spectral_radius, 6),
                      1.0, fp.stable, "thesis: 'converged to a stable limit cycle'"))
    gap = float(np.max(np.abs(slope.steps[-1].x_post - fp.state)))
    tol = 1e-3 if quick else 1e-6  # quick: 12 steps instead of 30
    out.append(record("slope -3 deg: walk from x0 reaches the fixed point (max abs gap)", "3.4.2", None, gap, tol,
                      gap < tol))

    # Fig. 3.8: one swing of the linearised model beside the nonlinear one.
    first = flat.steps[0]
    dt = float(np.diff(first.t[:2])[0])
    lin = simulate_linear(cg, first.x_start, dt, len(first.t) - 2, params={"slope": 0.0})
    plots.compare_trajectories(first.t[:-1], {"nonlinear": first.x[:-1], "linearised": lin}, cg.state_names,
                               fig_dir / "fig_3_8_linear_vs_nonlinear.png",
                               "Fig. 3.8: nonlinear and linearised compass gait over one swing")
    dev = float(np.max(np.abs(lin[:, :2] - first.x[:-1, :2])))
    out.append(record("linearised vs nonlinear: max angle gap over the first swing (rad)", "3.6", None,
                      round(dev, 4), None, True, "the thesis calls the linear model 'close'"))

    # Figs 3.9 and 3.10: +-20 % hip mass, then leg mass, passive on flat ground.
    for fig, name in (("3_9", "m_h"), ("3_10", "m")):
        family = []
        for scale in (0.8, 1.0, 1.2):
            value = cg.defaults[name] * scale
            family.append((f"{name} = {value:g} kg", walk(cg, THESIS_X0, 6 if quick else 10,
                                                           params={"slope": 0.0, name: value}, options=RECORD)))
        label = "hip" if name == "m_h" else "leg"
        plots.phase_family(family, fig_dir / f"fig_{fig}_phase_{label}_mass.png",
                           f"Fig. {fig.replace('_', '.')}: +-20 % {label} mass, flat ground")
        out.append(record(f"+-20 % {label} mass: all three walks complete", "3.7", None,
                          all(not w.fell for _, w in family), None, all(not w.fell for _, w in family)))
    return out
