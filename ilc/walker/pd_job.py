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
from ilc.core.spectra import complex_pairs, eigenvalues_by_modulus, spectral_radius
from ilc.errors import InputError
from ilc.sim.inputs import ZeroOrderHold
from ilc.sim.poincare import NoGaitError, fixed_point
from ilc.walker import checkpoint as ckpt
from ilc.walker.job_settings import (
    CHECKPOINT_EVERY,
    CONTINUATION_SLOPE_DEG,
    DIVERGENCE_RADIUS,
    memory_estimate,
    reference_and_gains,
)
from ilc.walker.learning_operator import input_block_radii, learning_operator
from ilc.walker.pd_ilc import history_width, pd_ilc, slope_continuation
from ilc.walker.result import WalkLearnResult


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
) -> WalkLearnResult:
    """Run the pd learning loop (arguments checked by :func:`ilc.walker.job.run`).

    ``path`` is the checked checkpoint path or ``None``; ``show`` the progress callback;
    ``log(text)``, if given, hears whether a checkpoint is resumed or already finished.
    """
    reference, kp, kd = prepared or reference_and_gains(model, gains, kd_scale)
    m = reference.samples
    check_budget(
        memory_estimate(model, "pd", steps, m), f"walk-learn with {steps} steps", max_memory
    )
    operator = learning_operator(model, reference, kp, kd)
    op_radius = spectral_radius(operator)
    if op_radius > DIVERGENCE_RADIUS:
        raise InputError(
            f"these gains make learning diverge: the linearised learning loop has "
            f"spectral radius {op_radius:.4f} > 1 (kd_scale {kd_scale:g}); lower the "
            f"gains or use gains='designed'"
        )
    start = CONTINUATION_SLOPE_DEG if slope_deg is None else slope_deg
    schedule = slope_continuation(math.radians(start), continuation_steps) if start else None
    settings = {
        "method": "pd",
        "gains": gains,
        "slope_deg": start,
        "kd_scale": kd_scale,
        "mass_error": mass_error,
        "continuation_steps": continuation_steps,
        "kp": np.asarray(kp).tolist(),
        "kd": np.asarray(kd).tolist(),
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
            kp,
            kd,
            params,
            slope=schedule,
            progress=show,
            state=state,
            on_step=on_step,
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
    rms = res.rms_state_error
    reduction = float(rms[0] / rms[-1]) if len(rms) and rms[-1] > 0 else float("inf")
    converged = (
        not res.fell and not res.message and len(rms) > 1 and reduction >= 1e4 and rms[-1] < 1e-8
    )
    strategy = (
        f"slope continuation from {start:g} deg to flat over {continuation_steps} steps"
        if start
        else "flat ground from the start"
    )
    summary = {
        "period": reference.period,
        "samples": reference.samples,
        "sample_time": reference.sample_time,
        "x0": reference.x0.tolist(),
        "closed_loop_multipliers": complex_pairs(reference.multipliers),
        **reference.controller,
    }
    out = WalkLearnResult(
        method="pd",
        gains=gains,
        fell=res.fell,
        diverged=res.diverged,
        steps_completed=res.steps_completed,
        fall_reason=None if res.fall is None else res.fall.reason,
        message=res.message or None,
        final_rms_input_error=float(res.rms_input_error[-1]) if len(rms) else None,
        rms_state_error=rms.tolist(),
        rms_input_error=res.rms_input_error.tolist(),
        state_error_reduction=reduction,
        learning_operator_spectral_radius=op_radius,
        learning_operator_eigenvalues=complex_pairs(eigenvalues_by_modulus(operator)[:10]),
        input_block_spectral_radii=dict(
            zip(("ankle", "hip"), input_block_radii(operator, model.n_x, model.n_u))
        ),
        strategy=strategy,
        mass_error=mass_error,
        kd_scale=kd_scale,
        reference_summary=summary,
        kp=np.asarray(kp).tolist(),
        kd=np.asarray(kd).tolist(),
        converged=bool(converged),
        converged_what="state error",
        run=res if keep_run else None,
        reference=reference if keep_run else None,
    )
    if not res.fell and len(rms):
        u_final = res.u[-1]
        try:
            fp = fixed_point(
                model,
                res.x0[-1],
                ZeroOrderHold(u_final, reference.sample_time, after="hold"),
                dict(params, slope=0.0),
            )
            out.fixed_point_multipliers = complex_pairs(fp.multipliers)
            out.fixed_point, out.fixed_point_stable = fp.state.tolist(), fp.stable
            out.fixed_point_distance = float(np.max(np.abs(fp.state - res.x0[-1])))
        except NoGaitError as exc:
            out.fixed_point_error = str(exc)
    return out
