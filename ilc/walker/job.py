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
state changed by less than 1e-9 over the last 5 steps.

Checkpoints (``checkpoint=``, method ``pd``): see :mod:`ilc.walker.checkpoint`; every
``CHECKPOINT_EVERY`` steps, at the end, and when the run is interrupted. An interrupt
(``KeyboardInterrupt``: SIGINT, or SIGTERM once the caller turns it into one) ends
:func:`run` with :class:`Interrupted`, after the checkpoint was saved at the last completed
step.

:func:`run` returns a :class:`WalkLearnResult`; :meth:`WalkLearnResult.to_json` is the
``ilc walk-learn --json`` record.
"""

from __future__ import annotations

import math
import sys
from numbers import Integral, Real
from pathlib import Path
from typing import Callable, Dict, Optional

import numpy as np

from ilc.core.paths import output_file
from ilc.core.resources import check_budget
from ilc.core.spectra import complex_pairs, eigenvalues_by_modulus, spectral_radius
from ilc.errors import InputError
from ilc.sim.inputs import Impulse, ZeroOrderHold
from ilc.sim.poincare import NoGaitError, fixed_point
from ilc.walker import checkpoint as ckpt
from ilc.walker.impulse import THESIS_KD_IMPULSE, impulse_dilc
from ilc.walker.learning_operator import (
    THESIS_KD_PD,
    THESIS_KP_PD,
    design_gains,
    input_block_radii,
    learning_operator,
)
from ilc.walker.pd_ilc import history_width, pd_ilc, slope_continuation
from ilc.walker.reference import make_reference
from ilc.walker.result import WalkLearnResult

METHODS = ("d-impulse", "pd")
CONTINUATION_STEPS = 1000
CONTINUATION_SLOPE_DEG = -3.0
CHECKPOINT_EVERY = 200
# Refuse gains whose linearised learning loop clearly expands; the section 6.3 gains (1.0002
# about our reference) still run, so that what they do can be reported.
DIVERGENCE_RADIUS = 1.01
MASS_PARAMETERS = ("m", "m_h")  # the compass gait's leg and hip masses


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


def reference_and_gains(model, gains: str, kd_scale: float = 1.0):
    """The reference gait and ``(kp, kd)``: the section 6.3 gains or the designed ones."""
    if gains not in ("thesis", "designed"):
        raise InputError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    reference = make_reference(model)
    if gains == "thesis":
        kp, kd = THESIS_KP_PD, THESIS_KD_PD
    else:
        kp, kd, _, _ = design_gains(model, reference)
    return reference, kp, kd * kd_scale


def true_params(model, mass_error: float) -> Dict[str, float]:
    """The simulated robot's parameters: both masses ``(1 + mass_error)`` times the model's.

    The nominal masses are the model's defaults (``model.parameters``), not copies of them.
    """
    if (
        isinstance(mass_error, bool)
        or not isinstance(mass_error, Real)
        or not -0.5 < mass_error < 1.0
    ):
        raise InputError(f"mass_error must lie in (-0.5, 1), got {mass_error!r}")
    if not mass_error:
        return {}
    defaults = {p.name: float(p.default) for p in model.parameters}
    missing = [name for name in MASS_PARAMETERS if name not in defaults]
    if missing:
        raise InputError(
            f"mass_error needs the model's masses {MASS_PARAMETERS}; it has no {missing}"
        )
    return {name: defaults[name] * (1 + mass_error) for name in MASS_PARAMETERS}


def memory_estimate(model, method: str, steps: int, samples: int = 1) -> float:
    """Bytes the history of ``steps`` steps needs (``samples``: torque samples per step).

    pd: the preallocated float64 history row (:func:`ilc.walker.pd_ilc.history_width`) twice (the
    run's copy of it, or the history read from a checkpoint), plus the two RMS series as
    Python float lists and as JSON text. d-impulse: per step two small arrays in lists (about
    130 bytes each) and the same output lists.
    """
    outputs = 2 * (8 + 24) + 2 * 24
    if method == "pd":
        return float(steps) * (2 * 8 * history_width(model, samples) + outputs)
    return float(steps) * (2 * 130 + 2 * 8 * (model.n_u + model.n_x) + outputs)


def progress_printer(
    total: int, label: str, stream=sys.stderr
) -> Callable[[int, float, float], None]:
    """A one-line progress bar: step, RMS error and torque norm (a new line per 10 % off a TTY)."""
    tty = getattr(stream, "isatty", lambda: False)()
    every = max(1, total // (200 if tty else 10))

    def show(k: int, rms: float, torque: float) -> None:
        if (k + 1) % every and k + 1 != total:
            return
        filled = int(30 * (k + 1) / total)
        line = (
            f"[{label}] [{'#' * filled}{'.' * (30 - filled)}] step {k + 1}/{total}  "
            f"rms {rms:.2e}  |u| {torque:.3g}"
        )
        stream.write(("\r" + line) if tty else line + "\n")
        if tty and k + 1 == total:
            stream.write("\n")
        stream.flush()

    return show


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
) -> WalkLearnResult:
    """Run one walk-learn job (see the ``ilc walk-learn`` contract).

    Parameters
    ----------
    model
        The compass gait (``generated.compass_gait``).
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
    keep_run : bool
        Keep the whole history in :attr:`WalkLearnResult.run` (and, pd, the reference gait in
        :attr:`WalkLearnResult.reference`), for figures.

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
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    if isinstance(steps, bool) or not isinstance(steps, Integral) or steps < 1:
        raise InputError(f"steps must be a positive integer, got {steps!r}")
    steps = int(steps)
    if (
        isinstance(kd_scale, bool)
        or not isinstance(kd_scale, Real)
        or not (math.isfinite(kd_scale) and kd_scale > 0)
    ):
        raise InputError(f"kd_scale must be a positive number, got {kd_scale!r}")
    if (
        isinstance(continuation_steps, bool)
        or not isinstance(continuation_steps, Integral)
        or continuation_steps < 0
    ):
        raise InputError(
            f"continuation_steps must be a non-negative integer, got {continuation_steps!r}"
        )
    if method == "pd" and gains not in ("thesis", "designed"):
        raise InputError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    params = true_params(model, mass_error)
    if checkpoint is not None and method != "pd":
        raise InputError(
            "checkpoint applies to method 'pd' only (a d-impulse run takes well under a second)"
        )
    path = None if checkpoint is None else _checkpoint_path(checkpoint)
    # A lower bound (one torque sample per step) before the reference is even computed.
    check_budget(
        memory_estimate(model, method, steps), f"walk-learn with {steps} steps", max_memory
    )
    show = progress_printer(steps, f"walk-learn {method}") if progress else None
    if method == "d-impulse":
        return _run_impulse(model, steps, params, slope_deg, kd_scale, keep_run, show)
    return _run_pd(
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
    )


def _checkpoint_path(checkpoint) -> Path:
    """The checkpoint path, refused now (not after hours of work) if it cannot be written."""
    path = output_file(checkpoint, "checkpoint")
    output_file(ckpt.history_path(path), "checkpoint history")
    return path


def _run_impulse(model, steps, params, slope_deg, kd_scale, keep_run, show) -> WalkLearnResult:
    slope = math.radians(slope_deg or 0.0)
    res = impulse_dilc(
        model,
        steps,
        dict(params, slope=slope),
        kd=THESIS_KD_IMPULSE * kd_scale,
        record_trajectory=keep_run,
        progress=show,
    )
    tail = 5
    converged = (
        not res.fell
        and len(res.torques) > tail
        and float(np.ptp(res.torques[-tail:], axis=0).max()) < 1e-9
        and float(np.ptp(res.post_impact[-tail:], axis=0).max()) < 1e-9
    )
    out = WalkLearnResult(
        method="d-impulse",
        fell=res.fell,
        steps_completed=len(res.torques),
        fall_reason=None if res.fall is None else res.fall.reason,
        final_torque=res.torques[-1].tolist() if len(res.torques) else None,
        rms_state_error=res.rms_state_error.tolist(),
        slope_deg=slope_deg or 0.0,
        kd_scale=kd_scale,
        converged=bool(converged),
        run=res if keep_run else None,
    )
    if converged:
        fp = fixed_point(
            model, res.post_impact[-1], Impulse(res.torques[-1]), dict(params, slope=slope)
        )
        out.fixed_point_multipliers = complex_pairs(fp.multipliers)
        out.fixed_point, out.fixed_point_stable = fp.state.tolist(), fp.stable
        out.period = fp.period
        out.fixed_point_distance = float(np.max(np.abs(fp.state - res.post_impact[-1])))
    return out


def _run_pd(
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
) -> WalkLearnResult:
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
