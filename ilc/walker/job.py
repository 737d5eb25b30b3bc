"""The ``ilc walk-learn`` job: a compass gait learns to walk by cyclic ILC (thesis chapter 6).

``method="d-impulse"``: section 6.1 (impulses, eq. 6.1-6.3). ``method="pd"``: sections
6.2-6.3 (eq. 6.4 over the whole step), by default the headline run:

* gains designed on the linearised learning loop
  (:func:`ilc.walker.learning_operator.design_gains`: the worst spectral radius over the
  nominal and +-15 % mass models is minimised);
* zero feedforward torque at the start, feedforward alone throughout (no feedback at all);
* **strategy: a continuation in the ground slope.** The reference is a flat-ground gait close
  to the passive gait of a -3 degree slope, so the run starts on that slope, where zero
  torque already walks, and flattens the ground linearly over the first
  ``CONTINUATION_STEPS`` steps while learning supplies the torque the lost slope provided.
  Started directly on flat ground from zero torque, every gain set we tried fell within 40
  steps, with or without a fading PD feedback (:func:`ilc.walker.pd_ilc.feedback_fade`);
  chapter 6's experiment runs and reports both.

Converged (pd): the RMS state error fell by at least 1e4 from the first step and is below
1e-8 in the last step, without a fall. Converged (d-impulse): the torque and the post-impact
state changed by less than 1e-9 over the last 5 steps (a periodic gait, not necessarily
``x*``). The record's ``converged_what`` says which: ``"state error"`` or ``"torques"``.

The branches: :mod:`ilc.walker.pd_job` and :mod:`ilc.walker.impulse_job`; the settings
helpers: :mod:`ilc.walker.job_settings`.

Checkpoints (``checkpoint=``, method ``pd``): see :mod:`ilc.walker.checkpoint`; every
``CHECKPOINT_EVERY`` steps, at the end, and when the run is interrupted. An interrupt
(``KeyboardInterrupt``: SIGINT, or SIGTERM once the caller turns it into one) ends
:func:`run` with :class:`Interrupted`, after the checkpoint was saved at the last completed
step.

:func:`run` returns a :class:`WalkLearnResult`; :meth:`WalkLearnResult.to_json` is the
``ilc walk-learn --json`` record.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional

from ilc.core.paths import output_file
from ilc.core.progress import progress_bar
from ilc.core.resources import check_budget
from ilc.errors import InputError
from ilc.walker import checkpoint as ckpt
from ilc.walker.impulse_job import run_impulse
from ilc.walker.job_settings import (
    CONTINUATION_STEPS,
    METHODS,
    check_arguments,
    memory_estimate,
    reference_and_gains,
    true_params,
)
from ilc.walker.learn_setup import THESIS_MODEL, LearnChoices
from ilc.walker.pd_job import Interrupted, run_pd
from ilc.walker.result import WalkLearnResult

__all__ = [  # the job's public names, wherever they are defined
    "CONTINUATION_STEPS",
    "METHODS",
    "Interrupted",
    "WalkLearnResult",
    "memory_estimate",
    "reference_and_gains",
    "run",
    "true_params",
]


def _progress(steps: int, label: str) -> Callable[[int, float, float], None]:
    """The learning loops' ``progress(k, rms, torque_norm)`` drawn as a progress bar."""
    show = progress_bar(label)
    return lambda k, rms, torque: show(k + 1, steps, f"rms {rms:.2e}  |u| {torque:.3g}")


def run(
    model,
    method: str,
    steps: int,
    gains: str = "designed",
    slope_deg: Optional[float] = None,
    kd_scale: float = 1.0,
    mass_error: float = 0.0,
    checkpoint=None,
    progress: bool = False,
    keep_run: bool = False,
    continuation_steps: int = CONTINUATION_STEPS,
    prepared=None,
    max_memory: Optional[int] = None,
    log: Optional[Callable[[str], None]] = None,
    choices: Optional[LearnChoices] = None,
    params: Optional[dict] = None,
) -> WalkLearnResult:
    """Run one walk-learn job (see the ``ilc walk-learn`` contract).

    Parameters
    ----------
    model
        A walker with inputs (``d-impulse``: the compass gait only).
    method : {"d-impulse", "pd"}
    steps : int
        Learning steps (trials) in total, counting those a resumed checkpoint already holds.
    gains, slope_deg, kd_scale, mass_error, continuation_steps, prepared
        See the module docstring; ``prepared`` is ``(reference, kp, kd)`` to skip the design.
    checkpoint : str or Path, optional
        pd only: save the learning state here (and its history in ``<checkpoint>.history``)
        and resume from it. Checked before any computation: an empty path, a folder, a path
        ending in ``/`` or an unwritable one is refused.
    max_memory : int, optional
        Memory budget in bytes for the history (default: a fraction of the available memory).
    log : callable, optional
        ``log(text)`` hears what the run does beyond its progress: pd, whether a checkpoint is
        resumed ("resuming from checkpoint F at step k of N") or already holds every step.
    keep_run : bool
        Keep the whole history in :attr:`WalkLearnResult.run` (and, pd, the reference gait in
        :attr:`WalkLearnResult.reference`), for figures.
    choices : LearnChoices, optional
        pd: the law, reference, feedback and ground (:mod:`ilc.walker.learn_setup`); default
        chapter 6's (``gains`` and ``kd_scale`` are then taken from the arguments above).
    params : dict, optional
        The model's parameters (the learner's; ``mass_error`` scales the simulated robot's).

    Returns
    -------
    WalkLearnResult
        Its :meth:`~WalkLearnResult.to_json` is the JSON record.

    Raises
    ------
    ilc.errors.InputError
        Bad arguments (one line naming the parameter), including
        :class:`~ilc.errors.OutputPathError` for an unusable ``checkpoint`` path,
        :class:`~ilc.errors.MemoryBudgetError` for too many ``steps``, and
        :class:`~ilc.walker.checkpoint.CheckpointError` for an unusable checkpoint file.
    ilc.walker.checkpoint.CheckpointWriteError
        A checkpoint could not be written during the run. The run stops there (it was asked to
        be resumable and no longer is); the message says how many steps were computed and how
        many the checkpoint still holds (its previous save stays valid).
    Interrupted
        ``KeyboardInterrupt`` during the learning loop (pd): the checkpoint, if any, was first
        saved at the last completed step. A ``KeyboardInterrupt`` before the loop (the
        preparation, about a second) or in a d-impulse run (under a second) propagates as it
        is: nothing was computed that could be kept.
    """
    steps = check_arguments(method, steps, kd_scale, continuation_steps, gains)
    model_params = dict(params or {})
    params = true_params(model, mass_error, model_params)
    if method == "d-impulse" and (model.name != THESIS_MODEL or model_params or choices):
        raise InputError(
            "method d-impulse is section 6.1's impulse learning of the compass gait (no "
            "--param, --law, --reference, --feedback-gains or rough ground); use method pd"
        )
    if not model.n_u:
        raise InputError(f"model {model.name} has no inputs: there is nothing to learn")
    if choices is None:
        choices = LearnChoices(gains=gains, kd_scale=kd_scale)
    if checkpoint is not None and method != "pd":
        raise InputError(
            "checkpoint applies to method 'pd' only (a d-impulse run takes well under a second)"
        )
    path = None if checkpoint is None else _checkpoint_path(checkpoint)
    # A lower bound (one torque sample per step) before the reference is even computed.
    check_budget(
        memory_estimate(model, method, steps), f"walk-learn with {steps} steps", max_memory
    )
    show = _progress(steps, f"walk-learn {method}") if progress else None
    if method == "d-impulse":
        return run_impulse(model, steps, params, slope_deg, kd_scale, keep_run, show)
    return run_pd(
        model,
        steps,
        params,
        gains,
        slope_deg,
        kd_scale,
        mass_error,
        path,
        keep_run,
        continuation_steps,
        prepared,
        max_memory,
        show,
        log,
        choices,
        model_params,
    )


def _checkpoint_path(checkpoint) -> Path:
    """The checkpoint path, refused now (not after hours of work) if it cannot be written."""
    path = output_file(checkpoint, "checkpoint")
    output_file(ckpt.history_path(path), "checkpoint history")
    return path
