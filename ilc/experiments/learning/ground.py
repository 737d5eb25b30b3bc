"""Beyond the thesis: another update law, and learning on rough ground (the compass gait).

* Norm-optimal ILC on the chapter-6 reference beside eq. 6.4's designed PD law: the rate each
  law's learning operator predicts, and the rate a run observes, from 1 % below the
  reference torques. The norm-optimal law is shown twice: tuned on the nominal model (its
  weight ``R`` small: fast), and designed robust to 15 % mass errors, as the PD gains are.
* Rough ground (the thesis' "robust learning algorithms for walking ... over difficult
  terrains"): each foothold lies up to ``H`` above or below the last. Three gaits walk it:
  the passive gait down a -3 degree slope, the learned flat gait's torques replayed, and the
  learned gait still learning as it walks. For each, the RMS post-impact state error against
  ``H`` and the largest ``H`` it walks without a fall (bisection).

Each study takes ``(fig_dir, quick)``, writes its figures and returns its records.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from generated import compass_gait as cg
from ilc.experiments.records import Record, record
from ilc.learn.laws import NormOptimal
from ilc.plots.learning import convergence_with_rates, roughness_curves
from ilc.sim import THESIS_X0
from ilc.sim.inputs import ZeroOrderHold
from ilc.sim.poincare import fixed_point
from ilc.walker.lifted_step import lifted_step
from ilc.walker.pd_ilc import pd_ilc
from ilc.walker.roughness import learning_gait, replay_gait, roughness_curve, roughness_limit
from ilc.walker.run import LearnSetup, WalkLearnResult, WalkLearnSpec, prepare, run_spec
from ilc.walker.walker_law import WalkerLaw

__all__ = ["norm_optimal_study", "rough_ground_study"]

SECTION = "learning to walk"
FLAT = {"slope": 0.0}
RATE_STEPS = 600
NORM_OPTIMAL_STEPS = 3000
RATE_FLOOR = 1e-10  # RMS errors below this are near the rounding floor: no rate is read there
RATE_SPAN = 40  # steps the observed rate is read over, ending at the last one above the floor
ROUGH_H = 0.005  # m: the rough-ground walk
ROUGH_SEED = 1
LIMIT_HIGH, LIMIT_RESOLUTION = 0.08, 5e-4  # m: the bisection's range and resolution
ROUGHNESS = (0.0, 0.001, 0.002, 0.003, 0.005, 0.008, 0.012, 0.016)


def observed_rate(rms, floor: float = RATE_FLOOR, span: int = RATE_SPAN):
    """The asymptotic per-step rate ``(rms[b] / rms[a])^(1 / (b - a))``: ``b`` the last step
    whose error is above ``floor``, ``a = max(10, b - span)``. Returns ``(rate, a, b)``."""
    rms = np.asarray(rms, dtype=float)
    above = np.nonzero(rms > floor)[0]
    b = int(above[-1])
    a = max(10, b - span)
    return float((rms[b] / rms[a]) ** (1.0 / (b - a))), a, b


_NORM_OPTIMAL: dict[str, object] = {}


def norm_optimal_run() -> tuple[LearnSetup, WalkLearnResult]:
    """The compass gait's chapter-6 run (slope continuation, zero torque) under the designed
    norm-optimal law, :data:`NORM_OPTIMAL_STEPS` steps: ``(setup, result)``, computed once per
    process (both studies use it)."""
    if not _NORM_OPTIMAL:
        choices = WalkLearnSpec(law="norm-optimal")
        setup = prepare(cg, choices)
        spec = choices.replace(steps=NORM_OPTIMAL_STEPS)
        result = run_spec(cg, spec, prepared=setup, keep_run=True)
        _NORM_OPTIMAL.update(setup=setup, result=result)
    return _NORM_OPTIMAL["setup"], _NORM_OPTIMAL["result"]


def norm_optimal_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Predicted and observed rates of eq. 6.4 (designed) and norm-optimal ILC."""
    pd_setup = prepare(cg, WalkLearnSpec())
    no_setup, learned = norm_optimal_run()
    ref = pd_setup.reference
    fast = WalkerLaw(NormOptimal(1.0, 1e-5), lifted_step(cg, ref, FLAT))
    laws = {
        "eq. 6.4, designed (robust)": pd_setup.law,
        f"norm-optimal, designed (robust, R = {no_setup.law.law.r_weight:g})": no_setup.law,
        "norm-optimal, nominal (R = 1e-5)": fast,
    }
    runs, predicted, observed = {}, {}, {}
    for label, law in laws.items():
        run = pd_ilc(cg, ref, RATE_STEPS, None, None, FLAT, u_init=0.99 * ref.u, law=law)
        runs[label], predicted[label] = run.rms_state_error, law.rate()
        observed[label] = observed_rate(run.rms_state_error)
    convergence_with_rates(
        runs,
        predicted,
        fig_dir / "fig_learning_3_norm_optimal.png",
        "Compass gait from 0.99 u*: eq. 6.4 against norm-optimal ILC",
    )
    out = []
    for label in laws:
        rate, a, b = observed[label]
        gap = abs(rate - predicted[label])
        out.append(
            record(
                f"compass gait, {label}: per-step rate, predicted / observed",
                SECTION,
                None,
                [round(predicted[label], 4), round(rate, 4)],
                check=predicted[label] < 1 and gap < 0.01,
                what="it converges, at the rate its learning operator predicts (to 0.01)",
                note=f"observed over steps {a}-{b} from 0.99 u* (the last steps above "
                f"{RATE_FLOOR:g}); the robust designs minimise the worst rate over +-15 % "
                "masses",
            )
        )
    out.append(
        record(
            "compass gait, norm-optimal (robust) from zero torque: RMS error first / last",
            SECTION,
            None,
            [learned.rms_state_error[0], learned.rms_state_error[-1]],
            check=not learned.fell and learned.converged,
            what="chapter 6's run (slope continuation from -3 deg) converges: the error falls "
            "by 1e4 to below 1e-8",
            note=f"{learned.steps_completed} steps; predicted rate "
            f"{learned.learning_spectral_radius:.4f}",
        )
    )
    return out


def rough_ground_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The compass gait on rough ground: learning gait against the passive and replayed ones."""
    steps = 500 if quick else 2000
    setup, learned = norm_optimal_run()
    ref, u = setup.reference, learned.run.u[-1]
    slope = {"slope": math.radians(-3.0)}
    passive = fixed_point(cg, THESIS_X0, params=slope)
    gaits = {
        "passive gait, -3 deg slope": replay_gait(cg, passive.state, None, slope),
        "learned torques, replayed": replay_gait(
            cg, ref.x0, ZeroOrderHold(u, ref.sample_time, after="hold"), FLAT
        ),
        "learned gait, learning on": learning_gait(cg, ref, u, setup.law, {}),
    }
    grid = ROUGHNESS[::2] if quick else ROUGHNESS
    curves = {name: roughness_curve(g, grid, steps, ROUGH_SEED) for name, g in gaits.items()}
    limits = {
        name: roughness_limit(g, steps, ROUGH_SEED, high=LIMIT_HIGH, resolution=LIMIT_RESOLUTION)
        for name, g in gaits.items()
    }
    roughness_curves(
        curves,
        limits,
        fig_dir / "fig_learning_4_roughness.png",
        f"Compass gait on rough ground, {steps} steps (seed {ROUGH_SEED})",
        nominal=ROUGH_H,
    )
    spec = WalkLearnSpec(law="norm-optimal", roughness=ROUGH_H, seed=ROUGH_SEED, steps=steps)
    walk = run_spec(cg, spec, prepared=setup)
    out = [
        record(
            f"compass gait learning from zero torque on rough ground, H = {ROUGH_H * 1e3:g} mm:"
            f" steps walked of {steps}",
            SECTION,
            None,
            walk.steps_completed,
            check=not walk.fell and walk.steps_completed == steps,
            what="it walks without falling",
            note=f"norm-optimal law; RMS state error in the last step "
            f"{walk.rms_state_error[-1]:.2e} (the ground never repeats, so it cannot vanish)",
        )
    ]
    for name, gait in gaits.items():
        rms = {round(w.roughness * 1e3, 3): w.rms_state_error for w in curves[name] if not w.fell}
        limit = limits[name]
        bracket = not gait(limit, ROUGH_SEED, steps).fell and (
            limit >= LIMIT_HIGH or gait(limit + LIMIT_RESOLUTION, ROUGH_SEED, steps).fell
        )
        out.append(
            record(
                f"rough ground, {name}: largest H walked {steps} steps (mm)",
                SECTION,
                None,
                round(limit * 1e3, 2),
                check=bracket,
                what="it walks at the limit and falls half a millimetre above it",
                note="bisection to 0.5 mm; RMS post-impact error by H (mm) where it walked: "
                + ", ".join(f"{h:g}: {e:.1e}" for h, e in rms.items()),
            )
        )
    best = max(limits, key=limits.get)
    out.append(
        record(
            "rough ground: the gait that walks the roughest ground",
            SECTION,
            None,
            best,
            check=best == "learned gait, learning on",
            what="learning on the way makes the gait the most robust of the three",
            note="limits (mm): " + ", ".join(f"{k}: {v * 1e3:.2f}" for k, v in limits.items()),
        )
    )
    return out
