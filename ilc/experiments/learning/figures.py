"""The figures ``ilc walk-learn --plot-dir`` writes for a walker other than chapter 6's.

The compass gait's run keeps chapter 6's figures (:mod:`ilc.experiments.chapter6.figures`);
any other walker gets the convergence against the predicted rate, the feedback's share of the
torque, the torque samples (first step, last step, reference) and the joint phase portraits
of a few steps walked with what was learned.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ilc.errors import InputError
from ilc.plots.joints import joint_phase_portraits
from ilc.plots.learning import convergence_with_rates, feedback_share, torque_profiles
from ilc.sim.hybrid import SimulationOptions, walk

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.walker.run.result import WalkLearnResult

WALKED_STEPS = 4


def walker_learning_figures(
    model: WalkerModel,
    result: WalkLearnResult,
    plot_dir: str | Path,
    params: dict[str, float] | None = None,
) -> list[str]:
    """The figures of one walk-learn run on ``model`` (``result`` with ``keep_run=True``).

    Parameters
    ----------
    model : WalkerModel
        The walker that learned.
    result : WalkLearnResult
        Its run, computed with ``keep_run=True``.
    plot_dir : str or Path
        An existing folder.
    params : dict or None
        Parameter overrides of the run (the walk drawn with what was learned uses them).

    Returns
    -------
    list of str
        The files written.
    """
    if result.run is None or result.reference is None:
        raise InputError("walker_learning_figures needs a result computed with keep_run=True")
    fig_dir, run, ref = Path(plot_dir), result.run, result.reference
    label = f"{model.name}, law {result.law}"
    out = [
        convergence_with_rates(
            {label: run.rms_state_error},
            {label: result.predicted_rates["initial"]},
            fig_dir / "walk_learn_rms.png",
            f"{model.name}: RMS state error per step",
        ),
        torque_profiles(
            model.input_names,
            ref.sample_time,
            {"first step": run.u[0], f"step {run.steps_completed}": run.u[-1], "u*": ref.u},
            fig_dir / "walk_learn_torques.png",
            f"{model.name}: learned feedforward torques",
        ),
    ]
    if result.feedback and result.feedback["kind"] != "none":
        out.append(
            feedback_share(
                {
                    label: {
                        "feedback_square": run.feedback_square,
                        "torque_square": run.torque_square,
                    }
                },
                fig_dir / "walk_learn_feedback_share.png",
                f"{model.name}: the feedback's share of the torque",
            )
        )
    if not result.fell and result.learned_input is not None:
        walked = walk(
            model,
            run.x0[-1],
            WALKED_STEPS,
            result.learned_input,
            dict(params or {}, slope=0.0),
            options=SimulationOptions(record_trajectory=True),
        )
        out.append(
            joint_phase_portraits(
                model,
                walked,
                fig_dir / "walk_learn_joints.png",
                f"{model.name}: {len(walked.steps)} steps with what was learned",
            )
        )
    return [str(p) for p in out]
