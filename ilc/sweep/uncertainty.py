"""The points of a robustness study (``ilc sweep uncertainty``): a robot off its model.

A point gives some of the walker's parameters new values (drawn within bounds, thesis
section 3.7: hip and leg masses, the split of the leg into ``a`` and ``b``) and optionally a
ground roughness. Its result answers two questions:

- does the perturbed robot still have a passive gait on the study's slope (Newton on its
  step map from the nominal gait), and is it stable (its Floquet multipliers)?
- does learning with the *nominal* reference and law (designed on the model, not the robot:
  :mod:`ilc.sweep.walking`'s preparation) still converge on it, on that ground?
"""

from __future__ import annotations

import functools
import json
import math
from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError, WalkerFell
from ilc.sim.poincare import NoGaitError, fixed_point
from ilc.sim.terrain import RoughGround
from ilc.sweep.walking import CONVERGED_RMS, _prepared, walk_settings
from ilc.walker.pd_ilc import pd_ilc, slope_continuation
from ilc.walker.run.spec import CONTINUATION_STEPS, WalkLearnSpec, spec_from_choices

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

ROUGHNESS = "roughness"  # the point's key for the ground's roughness (m)
PASSIVE_SLOPE_DEG = -3.0


def uncertainty_settings(
    model: str,
    steps: int,
    slope_deg: float = PASSIVE_SLOPE_DEG,
    seed: int = 0,
    guess=None,
    continuation_steps: int | None = None,
    rtol: float | None = None,
    params: dict | None = None,
) -> dict:
    """The JSON settings of a study; ``steps = 0`` studies the passive gait alone.

    ``guess`` is the nominal passive gait's start for Newton (default the model's declared
    initial state); ``rtol`` integrates the learning trials with error control. Learning is
    the walker's declared run with the eq. 6.4 law. ``params`` (not ``slope``: that is
    ``slope_deg``) set the model's parameters for the nominal gait, the learning's design and
    every point; a point's varied parameters override them.
    """
    import generated

    robot = generated.get(model)
    params = {k: float(v) for k, v in (params or {}).items()}
    if "slope" in params:
        raise InputError("give the study's slope as slope_deg, not as the parameter slope")
    if guess is None:
        guess = robot.default_state
    if len(guess) != robot.n_x:
        raise InputError(f"{model}: the gait guess needs {robot.n_x} numbers")
    learning = None
    if steps:
        choices = WalkLearnSpec.defaults_for(robot, law="pdm", rtol=rtol)
        learning = walk_settings(
            model, steps, choices, params, continuation_steps=continuation_steps
        )
    settings = {
        "model": model,
        "slope_deg": float(slope_deg),
        "seed": int(seed),
        "guess": [float(v) for v in guess],
        "learning": learning,
        "params": params,
    }
    settings["nominal_gait"] = _nominal_gait(json.dumps(settings, sort_keys=True))
    return settings


def continuation_start(robot: WalkerModel, steps: int) -> float | None:
    """The slope (degrees) from which a study of ``steps`` learning steps would flatten the
    ground (the walker's declared continuation, as :func:`uncertainty_settings` sets it), or
    ``None``; known before the learning is prepared."""
    if not steps or not min(CONTINUATION_STEPS, steps // 2):
        return None
    start = WalkLearnSpec.defaults_for(robot, law="pdm").start_slope(robot)
    return float(start) if start else None


def learning_start_slope(settings: dict, robot: WalkerModel) -> float | None:
    """The slope (degrees) the study's learning starts from and flattens to 0 (the walker's
    declared continuation), or ``None`` without learning or continuation: with one, the
    learning's slope is the continuation's, whatever a point's ``slope``."""
    learning = settings.get("learning")
    if not learning or not learning["continuation_steps"]:
        return None
    start = spec_from_choices(learning["choices"]).start_slope(robot)
    return float(start) if start else None


@functools.lru_cache(maxsize=4)
def _nominal_gait(key: str):
    """The nominal robot's passive gait (``None`` if it has none): Newton's start."""
    import generated

    settings = json.loads(key)
    robot = generated.get(settings["model"])
    params = dict(settings.get("params") or {}, slope=math.radians(settings["slope_deg"]))
    try:
        return fixed_point(robot, np.array(settings["guess"]), params=params).state.tolist()
    except (NoGaitError, WalkerFell):
        return None


def uncertainty_point(settings: dict, point: dict) -> dict:
    """One perturbed robot: its passive gait and whether nominal learning converges on it.

    Returns
    -------
    dict
        ``gait_exists``, ``gait_stable``, ``gait_spectral_radius`` and ``gait_period``
        (``nan`` without a gait); with learning, ``learning_converged`` (RMS state error
        below 1e-8 at the end), ``learning_succeeded`` (every step walked, no fall or
        divergence), ``learning_reduction`` (first over last RMS state error),
        ``learning_fell``, ``fall_step`` (-1 if none) and
        ``final_rms_state_error``; ``status``: ``ok`` when the robot has its gait and (with
        learning) learning succeeds, else ``fell`` or ``diverged``.
    """
    import generated

    robot = generated.get(settings["model"])
    varied = {k: float(v) for k, v in point.items() if k != ROUGHNESS}
    out = _passive(robot, settings, varied)
    status = "ok" if out["gait_exists"] else "fell"
    learning = settings["learning"]
    if learning:
        out.update(_learning(robot, learning, varied, point.get(ROUGHNESS, 0.0), settings))
        status = "fell" if out["learning_fell"] else status
        if not out["learning_fell"] and not out["learning_succeeded"]:
            status = "diverged"
    out["status"] = status
    return out


def _passive(robot: WalkerModel, settings: dict, varied: dict) -> dict:
    """The perturbed robot's passive gait on the study's slope, or on the point's own
    ``slope`` (rad) if it varies it (``nan`` without a gait)."""
    slope = {"slope": math.radians(settings["slope_deg"])}
    params = {**(settings.get("params") or {}), **slope, **varied}
    start = settings["nominal_gait"] or settings["guess"]
    try:
        gait = fixed_point(robot, np.array(start), params=params)
    except (NoGaitError, WalkerFell):
        nan = math.nan
        return {
            "gait_exists": False,
            "gait_stable": False,
            "gait_spectral_radius": nan,
            "gait_period": nan,
        }
    return {
        "gait_exists": True,
        "gait_stable": bool(gait.stable),
        "gait_spectral_radius": float(gait.spectral_radius),
        "gait_period": float(gait.period),
    }


def _learning(
    robot: WalkerModel, learning: dict, varied: dict, roughness: float, settings: dict
) -> dict:
    """Nominal learning on the perturbed robot (the model's reference and law)."""
    setup = _prepared(json.dumps(learning, sort_keys=True))
    choices = spec_from_choices(learning["choices"])
    start = learning_start_slope(settings, robot)
    schedule = None
    if start is not None:
        schedule = slope_continuation(math.radians(start), learning["continuation_steps"])
    terrain = RoughGround(float(roughness), settings["seed"]) if roughness else None
    run = pd_ilc(
        robot,
        setup.reference,
        learning["steps"],
        setup.kp,
        setup.kd,
        dict(learning["params"], **varied),
        law=setup.law,
        feedback=setup.feedback,
        fb_matrix=setup.k_fb,
        slope=schedule,
        terrain=terrain,
        rtol=choices.rtol,
    )
    rms = run.rms_state_error
    done = len(rms) == learning["steps"] and not run.fell and not run.diverged
    converged = bool(done and rms[-1] < CONVERGED_RMS)
    reduction = float(rms[0] / rms[-1]) if len(rms) and rms[-1] > 0 else math.inf
    # Success: every step walked, without a fall or a divergence. The error need not vanish:
    # a reference periodic for the model is not periodic for a robot whose mass ratio differs
    # (its impact maps the reference's pre-impact state elsewhere), nor on rough ground.
    succeeded = bool(done)
    return {
        "learning_converged": converged,
        "learning_succeeded": succeeded,
        "learning_reduction": reduction,
        "learning_fell": bool(run.fell),
        "fall_step": int(run.fall.step_index) if run.fell else -1,
        "final_rms_state_error": float(rms[-1]) if len(rms) else math.nan,
    }
