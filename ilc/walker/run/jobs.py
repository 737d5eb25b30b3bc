"""The ``ilc walk-learn`` job: a walker learns to walk by cyclic ILC (thesis chapter 6).

:func:`run_spec` runs one :class:`~ilc.walker.run.spec.WalkLearnSpec` (build it with
:meth:`~ilc.walker.run.spec.WalkLearnSpec.defaults_for`, the model's declared run, or from
chapter 6's choices, ``WalkLearnSpec(law=..., steps=...)``).

``method="d-impulse"``: section 6.1 (impulses, eq. 6.1-6.3; walkers that declare it).
``method="pd"``: sections 6.2-6.3 (eq. 6.4 over the whole step), by default the headline run
of the compass gait:

* gains designed on the linearised learning loop
  (:func:`ilc.walker.learning_operator.design_gains`: the worst spectral radius over the
  nominal and +-15 % mass models is minimised);
* zero feedforward torque at the start, feedforward alone throughout (no feedback at all);
* **strategy: a continuation in the ground slope.** The reference is a flat-ground gait close
  to the passive gait of a -3 degree slope (the start the model declares,
  ``learning.continuation_slope_deg``), so the run starts on that slope, where zero torque
  already walks, and flattens the ground linearly over the first ``continuation_steps``
  steps while learning supplies the torque the lost slope provided. Started directly on flat
  ground from zero torque, every gain set we tried fell within 40 steps, with or without a
  fading PD feedback (:func:`ilc.walker.pd_ilc.feedback_fade`); chapter 6's experiment runs
  and reports both.

Converged (pd): the RMS state error fell by at least 1e4 from the first step and is below
1e-8 in the last step, without a fall. Converged (d-impulse): the torque and the post-impact
state changed by less than 1e-9 over the last 5 steps (a periodic gait, not necessarily
``x*``). The record's ``converged_what`` says which: ``"state error"`` or ``"torques"``.

The branches: :mod:`ilc.walker.run.pd` and :mod:`ilc.walker.run.impulse`.

Checkpoints (``checkpoint=``, method ``pd``): see :mod:`ilc.walker.checkpoint`; every
``CHECKPOINT_EVERY`` steps, at the end, and when the run is interrupted. An interrupt
(``KeyboardInterrupt``: SIGINT, or SIGTERM once the caller turns it into one) ends the run
with :class:`~ilc.walker.run.pd.Interrupted`, after the checkpoint was saved at the last
completed step.

Both return a :class:`~ilc.walker.run.result.WalkLearnResult`; its
:meth:`~ilc.walker.run.result.WalkLearnResult.to_json` is the ``ilc walk-learn --json``
record.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.paths import output_file
from ilc.core.progress import progress_bar
from ilc.core.resources import check_budget, check_file_budget
from ilc.errors import InputError
from ilc.sim.poincare import NoGaitError
from ilc.walker import checkpoint as ckpt
from ilc.walker.learning_operator import THESIS_KD_PD, THESIS_KP_PD, design_gains
from ilc.walker.reference import WalkerReference, make_reference
from ilc.walker.run.impulse import run_impulse
from ilc.walker.run.pd import Interrupted, run_pd
from ilc.walker.run.result import WalkLearnResult
from ilc.walker.run.setup import memory_estimate, true_params
from ilc.walker.run.spec import CONTINUATION_STEPS, GAINS, METHODS, WalkLearnSpec

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.walker.run.setup import LearnSetup

__all__ = [  # the job's public names, wherever they are defined
    "CONTINUATION_STEPS",
    "METHODS",
    "Interrupted",
    "WalkLearnResult",
    "WalkLearnSpec",
    "memory_estimate",
    "reference_and_gains",
    "run_spec",
    "true_params",
]

_IMPULSE_ONLY = (
    "method d-impulse is section 6.1's impulse learning of the compass gait (no "
    "--param, --law, --reference, --feedback-gains or rough ground); use method pd"
)


def _progress(steps: int, label: str) -> Callable[[int, float, float], None]:
    """The learning loops' ``progress(k, rms, torque_norm)`` drawn as a progress bar."""
    show = progress_bar(label)
    return lambda k, rms, torque: show(k + 1, steps, f"rms {rms:.2e}  |u| {torque:.3g}")


def run_spec(
    model: WalkerModel,
    spec: WalkLearnSpec,
    *,
    checkpoint=None,
    progress: bool = False,
    keep_run: bool = False,
    prepared: LearnSetup | tuple | None = None,
    max_memory: int | None = None,
    log: Callable[[str], None] | None = None,
) -> WalkLearnResult:
    """Run the walk-learn job ``spec`` on ``model`` (see the ``ilc walk-learn`` contract).

    Parameters
    ----------
    model : WalkerModel
        A walker with inputs (``d-impulse``: one that declares impulse learning).
    spec : WalkLearnSpec
        The run; ``spec.steps`` counts the steps a resumed checkpoint already holds.
    checkpoint : str or Path, optional
        pd only: save the learning state here (and its history in ``<checkpoint>.history``)
        and resume from it. Checked before any computation: an empty path, a folder, a path
        ending in ``/`` or an unwritable one is refused.
    progress : bool
        Draw a progress bar.
    keep_run : bool
        Keep the whole history in :attr:`WalkLearnResult.run` (and, pd, the reference gait in
        :attr:`WalkLearnResult.reference`), for figures.
    prepared : LearnSetup or (reference, kp, kd), optional
        Skip the preparation (``(reference, kp, kd)``: chapter 6's law with these gains).
    max_memory : int, optional
        Memory budget in bytes for the history (default: a fraction of the available memory).
    log : callable, optional
        ``log(text)`` hears what the run does beyond its progress: pd, whether a checkpoint is
        resumed ("resuming from checkpoint F at step k of N") or already holds every step.

    Returns
    -------
    WalkLearnResult
        Its :meth:`~WalkLearnResult.to_json` is the JSON record.

    Raises
    ------
    ilc.errors.InputError
        Bad settings (one line naming the parameter), including
        :class:`~ilc.errors.OutputPathError` for an unusable ``checkpoint`` path,
        :class:`~ilc.errors.MemoryBudgetError` for too many ``steps``, and
        :class:`~ilc.walker.checkpoint.CheckpointError` for an unusable checkpoint file, a
        reference file too large for ``max_memory`` (by its size, unread), and parameters
        at which no reference gait exists or the computation turns non-finite (naming them).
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
    steps, params, path = _checked(model, spec, checkpoint, max_memory)
    show = _progress(steps, f"walk-learn {spec.method}") if progress else None
    try:
        if spec.method == "d-impulse":
            return run_impulse(model, spec, params, keep_run, show)
        return run_pd(
            model,
            spec,
            params,
            path=path,
            keep_run=keep_run,
            prepared=prepared,
            max_memory=max_memory,
            show=show,
            log=log,
        )
    except (NoGaitError, np.linalg.LinAlgError) as exc:
        raise InputError(_no_answer(model, spec, exc)) from None


def _no_answer(model: WalkerModel, spec: WalkLearnSpec, exc: Exception) -> str:
    """One line for a run whose parameters have no gait, or make a computation non-finite:
    the parameters set (``params``, ``mass_error``), then what failed."""
    given = [f"{k}={v:g}" for k, v in sorted(spec.params.items())]
    if spec.mass_error:
        given.append(f"mass_error={spec.mass_error:g}")
    where = ", ".join(given) or f"the default parameters of {model.name}"
    if isinstance(exc, NoGaitError):
        return f"no gait to learn at params {where}: {exc}"
    return f"params {where} make the computation non-finite ({exc}); use values nearer the defaults"


def _checked(model: WalkerModel, spec: WalkLearnSpec, checkpoint, max_memory):
    """``(steps, robot's parameters, checkpoint path)``, every setting refused now (one line)
    rather than after the preparation."""
    steps = spec.check()
    params = true_params(model, spec.mass_error, spec.params)
    if spec.method == "d-impulse" and not _impulse_applies(model, spec):
        raise InputError(_IMPULSE_ONLY)
    if not model.n_u:
        raise InputError(f"model {model.name} has no inputs: there is nothing to learn")
    if checkpoint is not None and spec.method != "pd":
        raise InputError(
            "checkpoint applies to method 'pd' only (a d-impulse run takes well under a second)"
        )
    path = None if checkpoint is None else _checkpoint_path(checkpoint)
    if spec.reference not in (None, "pd", "optimised"):  # a gait file: by its size, unread
        check_file_budget(spec.reference, f"reference file {spec.reference}", max_memory)
    # A lower bound (one torque sample per step) before the reference is even computed.
    check_budget(
        memory_estimate(model, spec.method, steps), f"walk-learn with {steps} steps", max_memory
    )
    return steps, params, path


def _impulse_applies(model: WalkerModel, spec: WalkLearnSpec) -> bool:
    """d-impulse: a walker that declares it, with its own parameters and no pd choices."""
    if not model.learning.impulse_learning or spec.params:
        return False
    plain = WalkLearnSpec.defaults_for(
        model, method="d-impulse", gains=spec.gains, kd_scale=spec.kd_scale, seed=spec.seed
    )
    return spec.choices() == plain.choices()


def _checkpoint_path(checkpoint) -> Path:
    """The checkpoint path, refused now (not after hours of work) if it cannot be written."""
    path = output_file(checkpoint, "checkpoint")
    output_file(ckpt.history_path(path), "checkpoint history")
    return path


def reference_and_gains(model: WalkerModel, gains: str, kd_scale: float = 1.0):  # chapter 6's
    """Chapter 6's reference gait and ``(kp, kd)``: the section 6.3 gains or the designed ones.

    Returns
    -------
    reference : WalkerReference
    kp, kd : ndarray, shape (n_u, n_x)
    """
    if gains not in GAINS:
        raise InputError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    reference: WalkerReference = make_reference(model)
    if gains == "thesis":
        kp, kd = THESIS_KP_PD, THESIS_KD_PD
    else:
        kp, kd, _, _ = design_gains(model, reference)
    return reference, kp, kd * kd_scale
