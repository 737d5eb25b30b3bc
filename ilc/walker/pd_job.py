"""The pd branch of the walk-learn job (thesis sections 6.2-6.3, eq. 6.4), with checkpoints.

The learning loop (:func:`ilc.walker.pd_ilc.pd_ilc`) runs on one state dict, which is saved
(:mod:`ilc.walker.checkpoint`) every ``CHECKPOINT_EVERY`` steps, at the end, and when the
run is interrupted; a checkpoint from the same settings is resumed bit for bit.

Converged: the RMS state error fell by at least 1e4 from the first step and is below 1e-8 in
the last step, without a fall.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import numpy as np

from ilc.core.resources import check_budget
from ilc.core.spectra import spectral_radius
from ilc.errors import InputError
from ilc.learn.laws import PDModified
from ilc.walker import checkpoint as ckpt
from ilc.walker.job_settings import (
    CHECKPOINT_EVERY,
    CONTINUATION_SLOPE_DEG,
    DIVERGENCE_RADIUS,
    memory_estimate,
)
from ilc.walker.learn_result import learned_result
from ilc.walker.learn_setup import (
    THESIS_MODEL,
    LearnChoices,
    LearnSetup,
    prepare,
    terrain_of,
)
from ilc.walker.lifted_step import lifted_step
from ilc.walker.pd_ilc import history_width, pd_ilc, slope_continuation
from ilc.walker.result import WalkLearnResult
from ilc.walker.walker_law import WalkerLaw


class Interrupted(KeyboardInterrupt):
    """A run stopped by ``KeyboardInterrupt``, after checkpointing what it had computed.

    Attributes
    ----------
    steps_completed : int
        Learning steps completed when the interrupt came.
    steps : int
        Steps the run was asked for.
    checkpoint : Path or None
        The checkpoint holding them (``None`` without checkpointing); running again with the
        same arguments resumes from it.
    steps_saved : int
        Steps the checkpoint holds (``steps_completed`` unless the final save failed).
    """

    def __init__(
        self,
        steps_completed: int,
        steps: int,
        checkpoint: Optional[Path] = None,
        steps_saved: int = 0,
        save_error: str = "",
    ):
        self.steps_completed, self.steps, self.checkpoint = steps_completed, steps, checkpoint
        self.steps_saved = steps_saved
        if checkpoint is None:
            tail = "no checkpoint was asked for, so they are lost"
        elif save_error:
            tail = f"{save_error}; checkpoint {checkpoint} still holds {steps_saved} steps"
        else:
            tail = f"saved in checkpoint {checkpoint}; run again with it to resume"
        super().__init__(f"interrupted after {steps_completed} of {steps} steps; {tail}")

    def __str__(self) -> str:
        return str(self.args[0])


def run_pd(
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
    log=None,
    choices: Optional[LearnChoices] = None,
    model_params: Optional[dict] = None,
) -> WalkLearnResult:
    """Run the whole-step learning loop (arguments checked by :func:`ilc.walker.job.run`).

    ``params`` are the simulated robot's parameters, ``model_params`` the learner's model's;
    ``choices`` the law, reference, feedback and ground (default chapter 6's); ``prepared`` a
    :class:`~ilc.walker.learn_setup.LearnSetup`, or ``(reference, kp, kd)`` for chapter 6's
    law, to skip the preparation. ``path`` is the checked checkpoint path or ``None``;
    ``show`` the progress callback; ``log(text)``, if given, hears whether a checkpoint is
    resumed or already finished.
    """
    choices = choices or LearnChoices(gains=gains, kd_scale=kd_scale)
    setup = _setup(model, choices, prepared, model_params)
    reference = setup.reference
    m = reference.samples
    check_budget(
        memory_estimate(model, "pd", steps, m), f"walk-learn with {steps} steps", max_memory
    )
    operator = setup.law.operator()
    op_radius = spectral_radius(operator) if setup.chapter6 else setup.rates["worst"]
    if op_radius > DIVERGENCE_RADIUS:
        if setup.k_fb is not None:
            n = model.n_x
            step_radius = spectral_radius(setup.law.step.post[:, :n])
            if step_radius > 1:
                raise InputError(
                    f"the feedback makes the reference step unstable (closed-loop step map "
                    f"spectral radius {step_radius:.4g} > 1), so learning would diverge; use "
                    f"--feedback-gains lqr or other gains"
                )
        raise InputError(
            f"these gains make learning diverge: the linearised learning loop has "
            f"spectral radius {op_radius:.4f} > 1 (law {choices.law}, kd_scale "
            f"{choices.kd_scale:g}); lower the gains, use the designed gains or another law"
        )
    default_start = CONTINUATION_SLOPE_DEG if model.name == THESIS_MODEL else 0.0
    start = default_start if slope_deg is None else slope_deg
    schedule = slope_continuation(math.radians(start), continuation_steps) if start else None
    settings = {
        "method": "pd",
        "gains": choices.gains,
        "slope_deg": start,
        "kd_scale": choices.kd_scale,
        "mass_error": mass_error,
        "continuation_steps": continuation_steps,
        "kp": None if setup.kp is None else np.asarray(setup.kp).tolist(),
        "kd": None if setup.kd is None else np.asarray(setup.kd).tolist(),
        "model": model.name,
        "model_params": dict(model_params or {}),
        "reference_digest": reference_digest(reference),
        **choices.settings(),
    }
    state = None
    if path is not None:
        state = ckpt.load(
            path, settings, {"x0": (model.n_x,), "u": (m, model.n_u)}, history_width(model, m)
        )
    if state is not None and state["k"] > steps:
        raise ckpt.CheckpointError(
            f"checkpoint {path} already holds {state['k']} steps, more than "
            f"steps={steps}; ask for at least {state['k']} or use another "
            f"file"
        )
    if state is not None and log is not None:
        if state["k"] == steps:
            log(f"checkpoint {path} already holds all {steps} steps; nothing to compute")
        else:
            log(f"resuming from checkpoint {path} at step {state['k']} of {steps}")
    # One state dict throughout (pd_ilc updates it in place), so an interrupt can save it.
    if state is None:
        state = {"k": 0, "x0": reference.x0, "u": np.zeros((m, model.n_u)), "n_prev": m}
    saved = [state["k"]]

    def save():
        ckpt.save(path, state, settings)  # looked up at call time (the kill test patches it)
        saved[0] = state["k"]

    def on_step(k, st):
        if path is not None and ((k + 1) % CHECKPOINT_EVERY == 0 or k + 1 == steps):
            save()

    try:
        res = pd_ilc(
            model,
            reference,
            steps,
            setup.kp,
            setup.kd,
            params,
            slope=schedule,
            progress=show,
            state=state,
            on_step=on_step,
            law=setup.law,
            feedback=setup.feedback,
            fb_matrix=setup.k_fb,
            terrain=terrain_of(choices),
            rtol=choices.rtol,
        )
        if path is not None and state["k"] > saved[0]:
            save()  # a fall or divergence: keep the last completed step too
    except KeyboardInterrupt:
        error = ""
        if path is not None and state["k"] > saved[0]:
            try:
                save()
            except ckpt.CheckpointWriteError as exc:
                error = str(exc)
        raise Interrupted(state["k"], steps, path, saved[0], error) from None
    except ckpt.CheckpointWriteError as exc:
        raise ckpt.CheckpointWriteError(
            f"{exc}; the run stopped after {state['k']} steps and "
            f"checkpoint {path} still holds {saved[0]}"
        ) from None
    strategy = (
        f"slope continuation from {start:g} deg to flat over {continuation_steps} steps"
        if start
        else "flat ground from the start"
    )
    return learned_result(
        model,
        setup,
        choices,
        res,
        params,
        operator,
        op_radius,
        strategy,
        mass_error,
        keep_run,
        model_params,
    )


def reference_digest(reference) -> str:
    """SHA-256 of the reference's start state and torques: a checkpoint resumes only against
    the same reference (a gait file edited between runs is refused)."""
    import hashlib

    data = np.ascontiguousarray(np.concatenate([reference.x0.ravel(), reference.u.ravel()]))
    return hashlib.sha256(data.astype("<f8").tobytes()).hexdigest()


def _setup(model, choices, prepared, model_params) -> LearnSetup:
    """The run's :class:`LearnSetup`: prepared, or from chapter 6's ``(reference, kp, kd)``."""
    if isinstance(prepared, LearnSetup):
        return prepared
    if prepared is None:
        return prepare(model, choices, model_params)
    reference, kp, kd = prepared
    law = WalkerLaw(PDModified(kp, kd), lifted_step(model, reference, {"slope": 0.0}))
    rate = law.rate()
    rates = {"initial": rate, "final": rate, "worst": rate}
    design = {"kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
    return LearnSetup(reference, law, kp, kd, None, None, rates, design, chapter6=True)
