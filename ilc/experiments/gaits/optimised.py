"""Optimised reference gaits: direct collocation through the impacts.

Two studies, each ``(fig_dir, quick)`` -> records:

* the compass gait's flat-ground gait of least torque at the period and step length of the
  chapter-6 PD reference, beside that reference (its torques and its cost);
* the compass gait's cost of transport against speed, each speed warm-started from the last
  (continuation), the step length free.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from generated import compass_gait
from ilc.experiments.records import Record, record
from ilc.gait import GaitOptions, GaitTargets, continuation, optimise_gait
from ilc.plots.gait import gait_torques, torque_staircase
from ilc.sim.hybrid import simulate_step
from ilc.sim.inputs import ZeroOrderHold
from ilc.walker.reference import make_reference

SECTION = "optimised gaits"
FLAT = {"slope": 0.0}
SPEEDS = (0.4, 0.5, 0.6, 0.7, 0.8)  # m/s
QUICK_SPEEDS = (0.5, 0.6, 0.7)


def reference_comparison_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The least-torque gait at the PD reference's period and step length, and the reference.

    The reference's cost is its ZOH samples' ``sum |u|^2 Ts``, up to the impact, per period.
    """
    ref = make_reference(compass_gait)
    step = simulate_step(compass_gait, ref.x0, ZeroOrderHold(ref.u, ref.sample_time), FLAT)
    starts = ref.sample_time * np.arange(ref.samples)
    held = np.clip(step.t_impact - starts, 0.0, ref.sample_time)
    ref_cost = float(np.sum(held * np.sum(ref.u**2, axis=1)) / step.t_impact)
    targets = GaitTargets(period=step.t_impact, step_length=step.step_length)
    gait = optimise_gait(compass_gait, FLAT, targets, GaitOptions(intervals=20))
    gait_torques(
        compass_gait,
        gait,
        fig_dir / "fig_gaits_1_torques_optimised.png",
        f"Least-torque flat gait, T = {gait.period:.3f} s, L = {gait.step_length:.3f} m",
    )
    torque_staircase(
        compass_gait.input_names,
        ref.sample_time * np.arange(ref.samples + 1),
        ref.u,
        fig_dir / "fig_gaits_2_torques_reference.png",
        "Chapter-6 PD reference torques (0.1 s samples)",
        {"heel_strike": step.t_impact},
    )
    return [
        record(
            "least-torque flat gait: cost (N^2 m^2), ours vs the ch. 6 PD reference",
            SECTION,
            None,
            [round(gait.cost, 4), round(ref_cost, 4)],
            check=gait.converged and gait.cost < ref_cost,
            what="IPOPT converged, and the optimum costs less than the PD reference's torques",
            note=(
                f"same period {step.t_impact:.4f} s and step length {step.step_length:.4f} m; "
                "the cost is the integral of |u|^2 dt per period"
            ),
        ),
        record(
            "least-torque flat gait: replay error",
            SECTION,
            None,
            gait.replay_error,
            check=gait.replay_error < 1e-3,
            what="its torques, replayed by the hybrid simulator, return to its start to 1e-3",
            note=f"{gait.iterations} IPOPT iterations, 20 Hermite-Simpson intervals",
        ),
    ]


def cost_of_transport_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """The cost of transport of the compass gait on flat ground against speed (continuation)."""
    speeds = QUICK_SPEEDS if quick else SPEEDS
    results = continuation(
        compass_gait,
        [(FLAT, GaitTargets(speed=v)) for v in speeds],
        GaitOptions(intervals=20, cost="cost-of-transport"),
    )
    cot = [r.cost_of_transport for r in results]
    _cot_figure(speeds, results, fig_dir / "fig_gaits_3_cost_of_transport.png")
    return [
        record(
            "cost of transport against speed (m/s -> CoT)",
            SECTION,
            None,
            [[v, round(c, 5)] for v, c in zip(speeds, cot, strict=True)],
            check=all(r.converged and r.replay_error < 1e-3 for r in results),
            what="every speed converged and replays to 1e-3, warm-started from the one before",
            note="positive mechanical work over m g times the distance walked",
        ),
        record(
            "cost of transport: step length at each speed (m)",
            SECTION,
            None,
            [round(r.step_length, 4) for r in results],
            check=all(
                abs(r.step_length / r.period - v) < 1e-9
                for r, v in zip(results, speeds, strict=True)
            ),
            what="each gait walks at its target speed: step length / period = speed",
            note="the step length and period are free: the optimiser picks them",
        ),
    ]


def _cot_figure(speeds, results, path):
    import matplotlib.pyplot as plt

    from ilc.plots._common import finish

    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(speeds, [r.cost_of_transport for r in results], "o-", label="cost of transport")
    ax2 = ax.twinx()
    ax2.plot(speeds, [r.step_length for r in results], "s--", color="tab:green", ms=4)
    ax2.set_ylabel("step length (m)", color="tab:green")
    return finish(fig, ax, path, "Compass gait on flat ground", "speed (m/s)", "cost of transport")
