"""The pd branch of the walk-learn job (thesis sections 6.2-6.3, eq. 6.4), with checkpoints.

The learning loop (:func:`ilc.walker.pd_ilc.pd_ilc`) runs on one state dict, which is saved
(:mod:`ilc.walker.checkpoint`) every ``CHECKPOINT_EVERY`` steps, at the end, and when the
run is interrupted; a checkpoint from the same settings is resumed bit for bit.

Converged: the RMS state error fell by at least 1e4 from the first step and is below 1e-8 in
the last step, without a fall.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ilc.core.resources import check_budget
from ilc.core.spectra import spectral_radius
from ilc.errors import InputError
from ilc.learn.laws import PDModified
from ilc.walker import checkpoint as ckpt
from ilc.walker.lifted_step import lifted_step
from ilc.walker.pd_ilc import history_width, pd_ilc, slope_continuation
from ilc.walker.reference import WalkerReference
from ilc.walker.run.record import learned_result
from ilc.walker.run.result import WalkLearnResult
from ilc.walker.run.setup import LearnSetup, memory_estimate, prepare, terrain_of
from ilc.walker.run.spec import CHECKPOINT_EVERY, DIVERGENCE_RADIUS, WalkLearnSpec
from ilc.walker.walker_law import WalkerLaw

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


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
        checkpoint: Path | None = None,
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
    model: WalkerModel,
    spec: WalkLearnSpec,
    params: dict[str, float],
    *,
    path: Path | None = None,
    keep_run: bool = False,
    prepared: Any = None,
    max_memory: int | None = None,
    show: Callable[[int, float, float], None] | None = None,
    log: Callable[[str], None] | None = None,
) -> WalkLearnResult:
    """Run the whole-step learning loop of ``spec`` (checked by
    :func:`ilc.walker.run.jobs.run_spec`).

    Parameters
    ----------
    model : WalkerModel
    spec : WalkLearnSpec
        The run (``spec.params`` are the learner's model's parameters).
    params : dict
        The simulated robot's parameters.
    path : Path, optional
        The checked checkpoint path.
    keep_run, max_memory
        As for :func:`~ilc.walker.run.jobs.run_spec`.
    prepared : LearnSetup or (reference, kp, kd), optional
        Skip the preparation (``(reference, kp, kd)``: chapter 6's law).
    show : callable, optional
        The progress callback ``show(k, rms, torque_norm)``.
    log : callable, optional
        ``log(text)`` hears whether a checkpoint is resumed or already finished.
    """
    steps = int(spec.steps)
    setup = _setup(model, spec, prepared)
    reference = setup.reference
    m = reference.samples
    check_budget(
        memory_estimate(model, "pd", steps, m), f"walk-learn with {steps} steps", max_memory
    )
    operator = setup.law.operator()
    op_radius = spectral_radius(operator) if setup.chapter6 else setup.rates["worst"]
    _refuse_divergence(model, spec, setup, op_radius)
    start = spec.start_slope(model)
    schedule = None
    if start:
        schedule = slope_continuation(math.radians(start), spec.continuation_steps)
    settings = checkpoint_settings(model, spec, setup, start)
    state = _resume(model, path, settings, m, steps, log, max_memory)
    res = _learn(model, spec, setup, params, state, schedule, settings, path, show)
    strategy = (
        f"slope continuation from {start:g} deg to flat over {spec.continuation_steps} steps"
        if start
        else "flat ground from the start"
    )
    return learned_result(model, setup, spec, res, params, operator, op_radius, strategy, keep_run)


def _refuse_divergence(model: WalkerModel, spec, setup, op_radius) -> None:
    """Refuse a law whose linearised learning loop clearly expands (or an unstable step)."""
    if op_radius <= DIVERGENCE_RADIUS:
        return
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
        f"spectral radius {op_radius:.4f} > 1 (law {spec.law}, kd_scale "
        f"{spec.kd_scale:g}); lower the gains, use the designed gains or another law"
    )


def checkpoint_settings(
    model: WalkerModel, spec: WalkLearnSpec, setup: LearnSetup, start: float
) -> dict[str, Any]:
    """The settings a checkpoint holds and a resumed run must match (keys as ever, so that
    older checkpoints still resume)."""
    return {
        "method": "pd",
        "gains": spec.gains,
        "slope_deg": start,
        "kd_scale": spec.kd_scale,
        "mass_error": spec.mass_error,
        "continuation_steps": spec.continuation_steps,
        "kp": None if setup.kp is None else np.asarray(setup.kp).tolist(),
        "kd": None if setup.kd is None else np.asarray(setup.kd).tolist(),
        "model": model.name,
        "model_params": dict(spec.params),
        "reference_digest": reference_digest(setup.reference),
        **spec.settings(),
    }


def _resume(
    model: WalkerModel, path, settings, m: int, steps: int, log, max_memory: int | None = None
) -> dict[str, Any] | None:
    """The learning state: from the checkpoint at ``path`` if it holds one, else step 0 (a
    history over ``max_memory`` is refused before it is read)."""
    state = None
    if path is not None:
        state = ckpt.load(
            path,
            settings,
            {"x0": (model.n_x,), "u": (m, model.n_u)},
            history_width(model, m),
            max_memory,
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
    return state


def _learn(model: WalkerModel, spec, setup, params, state, schedule, settings, path, show):
    """:func:`pd_ilc` on one state dict, saved every ``CHECKPOINT_EVERY`` steps, at the end,
    after a fall and on an interrupt (then :class:`Interrupted`)."""
    steps = int(spec.steps)
    reference = setup.reference
    # One state dict throughout (pd_ilc updates it in place), so an interrupt can save it.
    if state is None:
        m = reference.samples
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
            terrain=terrain_of(spec),
            rtol=spec.rtol,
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
    return res


def reference_digest(reference: WalkerReference) -> str:
    """SHA-256 of the reference's start state and torques: a checkpoint resumes only against
    the same reference (a gait file edited between runs is refused)."""
    import hashlib

    data = np.ascontiguousarray(np.concatenate([reference.x0.ravel(), reference.u.ravel()]))
    return hashlib.sha256(data.astype("<f8").tobytes()).hexdigest()


def _setup(model: WalkerModel, spec: WalkLearnSpec, prepared) -> LearnSetup:
    """The run's :class:`LearnSetup`: prepared, or from chapter 6's ``(reference, kp, kd)``."""
    if isinstance(prepared, LearnSetup):
        return prepared
    if prepared is None:
        return prepare(model, spec, spec.params)
    reference, kp, kd = prepared
    law = WalkerLaw(PDModified(kp, kd), lifted_step(model, reference, {"slope": 0.0}))
    rate = law.rate()
    rates = {"initial": rate, "final": rate, "worst": rate}
    design = {"kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
    return LearnSetup(reference, law, kp, kd, None, None, rates, design, chapter6=True)
