"""The ``ilc walk-learn`` job: a compass gait learns to walk by cyclic ILC (thesis chapter 6).

``method="d-impulse"``: section 6.1 (impulses, eq. 6.1-6.3). ``method="pd"``: sections
6.2-6.3 (eq. 6.4 over the whole step), by default the headline run:

* gains designed on the linearised learning loop (:func:`ilc.walking_ilc.design_gains`:
  the worst spectral radius over the nominal and +-15 % mass models is minimised);
* zero feedforward torque at the start, feedforward alone throughout (no feedback at all);
* **strategy: a continuation in the ground slope.** The reference is a flat-ground gait close
  to the passive gait of a -3 degree slope, so the run starts on that slope, where zero
  torque already walks, and flattens the ground linearly over the first
  ``CONTINUATION_STEPS`` steps while learning supplies the torque the lost slope provided.
  Started directly on flat ground from zero torque, every gain set we tried fell within 40
  steps, with or without a fading PD feedback (``walking_ilc.feedback_fade``); chapter 6's
  experiment runs and reports both.

Converged (pd): the RMS state error fell by at least 1e4 from the first step and is below
1e-8 in the last step, without a fall. Converged (d-impulse): the torque and the post-impact
state changed by less than 1e-9 over the last 5 steps.
"""

from __future__ import annotations

import math
import sys
from typing import Callable, Dict, Optional

import numpy as np

from . import checkpoint as ckpt
from . import walking_ilc as W
from .poincare import NoGaitError, fixed_point
from .step_inputs import Impulse, ZeroOrderHold

METHODS = ("d-impulse", "pd")
CONTINUATION_STEPS = 1000
CONTINUATION_SLOPE_DEG = -3.0
CHECKPOINT_EVERY = 200
# Refuse gains whose linearised learning loop clearly expands; the section 6.3 gains (1.0002
# about our reference) still run, so that what they do can be reported.
DIVERGENCE_RADIUS = 1.01


def _pairs(values):
    return [[float(np.real(v)), float(np.imag(v))] for v in values]


def reference_and_gains(model, gains: str, kd_scale: float = 1.0):
    """The reference gait and ``(kp, kd)``: the section 6.3 gains or the designed ones."""
    reference = W.make_reference(model)
    if gains == "thesis":
        kp, kd = W.THESIS_KP_PD, W.THESIS_KD_PD
    elif gains == "designed":
        kp, kd, _, _ = W.design_gains(model, reference)
    else:
        raise ValueError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    return reference, kp, kd * kd_scale


def true_params(mass_error: float) -> Dict[str, float]:
    """The simulated robot's parameters: both masses ``(1 + mass_error)`` times the model's."""
    if not -0.5 < mass_error < 1.0:
        raise ValueError(f"--mass-error must lie in (-0.5, 1), got {mass_error:g}")
    return {"m": 5.0 * (1 + mass_error), "m_h": 10.0 * (1 + mass_error)} if mass_error else {}


def progress_printer(total: int, label: str, stream=sys.stderr) -> Callable[[int, float, float], None]:
    """A one-line progress bar: step, RMS error and torque norm (a new line per 10 % off a TTY)."""
    tty = getattr(stream, "isatty", lambda: False)()
    every = max(1, total // (200 if tty else 10))

    def show(k: int, rms: float, torque: float) -> None:
        if (k + 1) % every and k + 1 != total:
            return
        filled = int(30 * (k + 1) / total)
        line = (f"[{label}] [{'#' * filled}{'.' * (30 - filled)}] step {k + 1}/{total}  rms {rms:.2e}  "
                f"|u| {torque:.3g}")
        stream.write(("\r" + line) if tty else line + "\n")
        if tty and k + 1 == total:
            stream.write("\n")
        stream.flush()

    return show


def run(model, method: str, steps: int, gains: str = "designed", slope_deg: Optional[float] = None,
        kd_scale: float = 1.0, mass_error: float = 0.0, checkpoint: Optional[str] = None,
        progress: bool = False, keep_run: bool = False, continuation_steps: int = CONTINUATION_STEPS,
        prepared=None) -> Dict:
    """Run one walk-learn job and return its JSON record (see the ``ilc walk-learn`` contract)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"--steps must be a positive integer, got {steps!r}")
    if not (math.isfinite(kd_scale) and kd_scale > 0):
        raise ValueError(f"--kd-scale must be positive, got {kd_scale}")
    params = true_params(mass_error)
    show = progress_printer(steps, f"walk-learn {method}") if progress else None
    if method == "d-impulse":
        if checkpoint:
            raise ValueError("--checkpoint is for --method pd (a d-impulse run takes well under a second)")
        slope = math.radians(slope_deg or 0.0)
        res = W.impulse_dilc(model, steps, dict(params, slope=slope), kd=W.THESIS_KD_IMPULSE * kd_scale,
                             record_trajectory=keep_run, progress=show)
        out = {"method": method, "fell": res.fell, "steps_completed": len(res.torques),
               "fall_reason": None if res.fall is None else res.fall.reason,
               "final_torque": res.torques[-1].tolist() if len(res.torques) else None,
               "rms_state_error": res.rms_state_error.tolist(), "slope_deg": slope_deg or 0.0, "kd_scale": kd_scale}
        tail = 5
        converged = (not res.fell and len(res.torques) > tail
                     and float(np.ptp(res.torques[-tail:], axis=0).max()) < 1e-9
                     and float(np.ptp(res.post_impact[-tail:], axis=0).max()) < 1e-9)
        out["converged"] = bool(converged)
        out["fixed_point_multipliers"] = None
        if converged:
            fp = fixed_point(model, res.post_impact[-1], Impulse(res.torques[-1]), dict(params, slope=slope))
            out.update(fixed_point_multipliers=_pairs(fp.multipliers), fixed_point=fp.state.tolist(),
                       fixed_point_stable=fp.stable, period=fp.period,
                       fixed_point_distance=float(np.max(np.abs(fp.state - res.post_impact[-1]))))
        if keep_run:
            out["_run"] = res
        return out

    reference, kp, kd = prepared or reference_and_gains(model, gains, kd_scale)
    operator = W.learning_operator(model, reference, kp, kd)
    op_radius = W.spectral_radius(operator)
    if op_radius > DIVERGENCE_RADIUS:
        raise ValueError(f"these gains make learning diverge: the linearised learning loop has spectral radius "
                         f"{op_radius:.4f} > 1 (Kd scale {kd_scale:g}); lower the gains or use --gains designed")
    start = CONTINUATION_SLOPE_DEG if slope_deg is None else slope_deg
    schedule = W.slope_continuation(math.radians(start), continuation_steps) if start else None
    settings = {"method": method, "gains": gains, "slope_deg": start, "kd_scale": kd_scale,
                "mass_error": mass_error, "continuation_steps": continuation_steps,
                "kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
    state = ckpt.load(checkpoint, settings) if checkpoint else None
    if state is not None and state["k"] > steps:
        raise ckpt.CheckpointError(f"checkpoint {checkpoint} already holds {state['k']} steps, more than "
                                   f"--steps {steps}; ask for at least {state['k']} or use another file")

    def on_step(k, st):
        if checkpoint and ((k + 1) % CHECKPOINT_EVERY == 0 or k + 1 == steps):
            ckpt.save(checkpoint, st, settings)

    res = W.pd_ilc(model, reference, steps, kp, kd, params, slope=schedule, progress=show, state=state,
                   on_step=on_step if checkpoint else None)
    rms = res.rms_state_error
    reduction = float(rms[0] / rms[-1]) if len(rms) and rms[-1] > 0 else float("inf")
    out = {"method": method, "gains": gains, "fell": res.fell, "steps_completed": res.steps_completed,
           "fall_reason": None if res.fall is None else res.fall.reason, "message": res.message or None,
           "final_rms_input_error": float(res.rms_input_error[-1]) if len(rms) else None,
           "rms_state_error": rms.tolist(), "rms_input_error": res.rms_input_error.tolist(),
           "state_error_reduction": reduction, "learning_operator_spectral_radius": op_radius,
           "learning_operator_eigenvalues": _pairs(W.multipliers_sorted(operator)[:10]),
           "input_block_spectral_radii": dict(zip(("ankle", "hip"), W.input_block_radii(operator, model.n_x,
                                                                                          model.n_u))),
           "strategy": (f"slope continuation from {start:g} deg to flat over {continuation_steps} steps" if start
                        else "flat ground from the start"), "mass_error": mass_error, "kd_scale": kd_scale,
           "reference": {"period": reference.period, "samples": reference.samples,
                         "sample_time": reference.sample_time, "x0": reference.x0.tolist(),
                         "closed_loop_multipliers": _pairs(reference.multipliers), **reference.controller},
           "kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
    converged = (not res.fell and not res.message and len(rms) > 1 and reduction >= 1e4 and rms[-1] < 1e-8)
    out["converged"] = bool(converged)
    out["fixed_point_multipliers"] = None
    if not res.fell and len(rms):
        u_final = res.u[-1]
        try:
            fp = fixed_point(model, res.x0[-1], ZeroOrderHold(u_final, reference.sample_time, after="hold"),
                             dict(params, slope=0.0))
            out.update(fixed_point_multipliers=_pairs(fp.multipliers), fixed_point=fp.state.tolist(),
                       fixed_point_stable=fp.stable,
                       fixed_point_distance=float(np.max(np.abs(fp.state - res.x0[-1]))))
        except NoGaitError as exc:
            out["fixed_point_error"] = str(exc)
    if keep_run:
        out["_run"], out["_reference"] = res, reference
    return out
