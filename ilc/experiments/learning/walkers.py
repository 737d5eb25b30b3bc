"""Beyond the thesis: learning to walk for walkers with more links and phases.

The thesis ends with "the encouraging results can be extended to robots having higher number
of joints and links". Here two such robots learn an optimised gait by cyclic ILC, each step
one trial (:mod:`ilc.walker`):

* RABBIT (``five_link``): its optimised flat gait (0.6 s, 0.45 m) is violently unstable open
  loop, so it keeps a periodic LQR feedback about the reference; norm-optimal ILC learns the
  feedforward, and the feedback's effort falls away as the error does;
* the kneed walker: its optimised flat gait (0.56 s, 0.47 m) is unstable too, but learning can
  hold it alone: it starts from zero feedforward under the LQR feedback, which fades to zero
  over steps 300-1000 while a law scheduled on the feedback's scale takes over.

Then every walker learns with masses 15 % off the model it was designed on (the kneed walker
also with its feedback kept, since without it the nominal law cannot hold a robot that heavy
or light: the report says where it stops).

Each study takes ``(fig_dir, quick)``, writes its figures and returns its records.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

import generated
from ilc.experiments.records import Record, record
from ilc.plots.learning import convergence_with_rates, feedback_share
from ilc.walker.run import LearnSetup, WalkLearnResult, WalkLearnSpec, prepare, run_spec

__all__ = ["WALKERS", "walkers_learning_study", "mass_mismatch_study"]

SECTION = "learning to walk"
WALKERS = {  # name: (choices, steps, quick steps)
    "five_link": (
        WalkLearnSpec(
            law="norm-optimal",
            reference="optimised",
            period=0.6,
            step_length=0.45,
            feedback="lqr",
        ),
        1000,
        300,
    ),
    "kneed_walker": (
        WalkLearnSpec(
            law="norm-optimal",
            reference="optimised",
            period=0.56,
            step_length=0.47,
            feedback="lqr",
            fade=(300, 700),
        ),
        2000,
        1100,
    ),
}
MASS_ERRORS = (-0.15, 0.15)
QUICK_MASS_STEPS = 300
_SETUPS: dict[str, LearnSetup] = {}


def setup_of(name: str) -> LearnSetup:
    """The walker's prepared run (reference, feedback, law), computed once per process."""
    if name not in _SETUPS:
        _SETUPS[name] = prepare(generated.get(name), WALKERS[name][0])
    return _SETUPS[name]


def walkers_learning_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """RABBIT and the kneed walker learn their optimised gaits (see the module docstring)."""
    runs, shares, predicted, records = {}, {}, {}, []
    for name, (choices, steps, quick_steps) in WALKERS.items():
        model, setup = generated.get(name), setup_of(name)
        n = quick_steps if quick else steps
        res = run_spec(model, choices.replace(steps=n), prepared=setup, keep_run=True)
        label = f"{name} ({'LQR kept' if choices.fade is None else 'LQR faded'})"
        runs[label], predicted[label] = (
            np.asarray(res.rms_state_error),
            res.predicted_rates["initial"],
        )
        shares[label] = {
            "feedback_square": res.run.feedback_square,
            "torque_square": res.run.torque_square,
        }
        records += _walker_records(name, setup, res, n, choices)
    convergence_with_rates(
        runs,
        predicted,
        fig_dir / "fig_learning_1_convergence.png",
        "Learning optimised gaits: RMS state error per step",
    )
    feedback_share(
        shares, fig_dir / "fig_learning_2_feedback_share.png", "The feedback's share of the torque"
    )
    return records


def feedforward_only_rate(name: str, setup) -> float:
    """The best predicted rate of norm-optimal ILC with no feedback at all (its plant and
    weight designed for it): above 1, learning alone cannot hold the gait."""
    from ilc.walker.law_design import design_law
    from ilc.walker.lifted_step import lifted_step

    step = lifted_step(generated.get(name), setup.reference, {"slope": 0.0})
    return design_law("norm-optimal", [step]).worst_rate


def _walker_records(
    name: str, setup: LearnSetup, res: WalkLearnResult, steps: int, choices: WalkLearnSpec
) -> list[Record]:
    """What one walker's learning run shows: it walks, its error falls, the feedback, the cost."""
    open_loop = float(np.max(np.abs(setup.reference.multipliers)))
    alone = feedforward_only_rate(name, setup)
    reduction = res.state_error_reduction
    cot, cot_ref = res.final_cost_of_transport, res.reference_cost_of_transport
    out = [
        record(
            f"{name}: steps walked while learning, of {steps}",
            SECTION,
            None,
            res.steps_completed,
            check=not res.fell and res.steps_completed == steps,
            what="it does not fall",
            note=f"flat ground; law {res.law} ({res.law_design})"[:300],
        ),
        record(
            f"{name}: RMS state error, first / last step",
            SECTION,
            None,
            [res.rms_state_error[0], res.rms_state_error[-1]],
            check=reduction >= 1e3,
            what="the RMS state error falls by at least 1e3",
            note=f"a reduction of {reduction:.3g}; predicted per-step rate "
            f"{res.predicted_rates['initial']:.4f} (start), {res.predicted_rates['final']:.4f} "
            f"(end)",
        ),
        record(
            f"{name}: without feedback: open-loop Floquet radius of the optimised gait, and "
            "the best predicted rate of learning alone",
            SECTION,
            None,
            [round(open_loop, 3), round(alone, 4)],
            check=alone > 1 if choices.fade is None else alone < 1,
            what="learning alone cannot hold the gait (rate > 1): the feedback stays"
            if choices.fade is None
            else "learning alone can hold the gait (rate < 1): the feedback may fade",
            note="the gait is unstable open loop" if open_loop > 1 else "the gait is stable",
        ),
    ]
    out.append(_feedback_record(name, res, choices))
    out.append(
        record(
            f"{name}: cost of transport, learned gait vs its reference",
            SECTION,
            None,
            [round(cot, 6), round(cot_ref, 6)],
            check=abs(cot - cot_ref) <= 0.01 * abs(cot_ref),
            what="the learned gait costs what its reference costs, to 1 %",
            note="positive actuator work over m g times the step length, mean of the last 10 "
            f"steps; the optimiser's own value {res.gait_cost_of_transport:.6f} (collocation "
            "grid, not ZOH samples)",
        )
    )
    return out


def _feedback_record(name: str, res: WalkLearnResult, choices: WalkLearnSpec) -> Record:
    """The feedback's share of the torque: removed by learning (kept LQR) or faded to nothing."""
    if choices.fade is None:
        removed = 1.0 - res.feedback_share / max(res.initial_feedback_share, 1e-300)
        return record(
            f"{name}: feedback effort removed by learning (share of the torque, first 10 "
            "steps -> last 10)",
            SECTION,
            None,
            [res.initial_feedback_share, res.feedback_share],
            check=removed >= 0.999,
            what="learning removes at least 99.9 % of the feedback's share of the torque",
            note="without feedback neither the gait nor learning alone is stable (the "
            "row above), so the LQR feedback is kept and learning takes over its effort",
        )
    else:
        return record(
            f"{name}: feedback share of the torque in the last 10 steps",
            SECTION,
            None,
            res.feedback_share,
            check=res.feedback_share < 1e-3,
            what="the feedback ends below 1e-3 of the torque",
            note=f"from zero feedforward; LQR faded over steps {choices.fade[0]}-"
            f"{sum(choices.fade)}; first 10 steps {res.initial_feedback_share:.3f}",
        )


def mass_mismatch_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Every walker learns with its masses (and inertias) 15 % above and below the model."""
    records = []
    cg = generated.get("compass_gait")
    for error in MASS_ERRORS:
        spec = WalkLearnSpec.defaults_for(
            cg, steps=600 if quick else 1000, continuation_steps=300, mass_error=error
        )
        res = run_spec(cg, spec)
        records.append(_mass_record("compass_gait (chapter 6's law)", error, res))
    for name, (choices, steps, _quick_steps) in WALKERS.items():
        model, setup = generated.get(name), setup_of(name)
        if choices.fade is not None:  # and with the feedback kept, where it cannot fade
            kept = replace(choices, fade=None)
            kept_setup = prepare(model, kept)
            for error in MASS_ERRORS:
                spec = kept.replace(steps=QUICK_MASS_STEPS if quick else 1000, mass_error=error)
                res = run_spec(model, spec, prepared=kept_setup)
                records.append(_mass_record(f"{name} (LQR kept)", error, res))
        for error in MASS_ERRORS:
            spec = choices.replace(steps=QUICK_MASS_STEPS if quick else steps, mass_error=error)
            res = run_spec(model, spec, prepared=setup)
            records.append(_mass_record(name, error, res))
    return records


def _mass_record(name: str, error: float, res) -> Record:
    rms = res.rms_state_error
    if res.fell or res.diverged:
        where = f"stops: {res.message}"
    elif res.state_error_reduction >= 1e3:
        where = f"converges: RMS error {rms[0]:.2e} -> {rms[-1]:.2e}"
    else:
        where = f"walks, but learning stalls at RMS error {rms[-1]:.2e} (from {rms[0]:.2e})"
    return record(
        f"{name}: masses {error:+.0%}, learned with the nominal model's law",
        SECTION,
        None,
        where,
        check=res.state_error_reduction >= 1e3 or res.fell or res.diverged,
        what="it converges (the error falls by 1e3), or the row says where it stops",
        note=f"{res.steps_completed} steps; predicted rate over +-15 % masses "
        f"{_worst_over_masses(res)}",
    )


def _worst_over_masses(res) -> str:
    worst = res.predicted_rates.get("worst_over_masses", res.learning_spectral_radius)
    return "none: every variant falls" if worst is None else f"{worst:.4f}"
