"""The points of a walking gain map (``ilc sweep walk-gains``): one walk-learn run each.

The walker's run is prepared once per process (its reference, feedback and designed eq. 6.4
gains, :func:`ilc.walker.run.setup.prepare`); a point ``{"kp_scale": a, "kd_scale": b}``
then learns with the gains ``a Kp`` and ``b Kd`` for ``steps`` steps
(:func:`ilc.walker.pd_ilc.pd_ilc`, the loop of ``ilc walk-learn --method pd``, including
the slope continuation the walker declares: chapter 6's for the compass gait). Unlike
``walk-learn``, gains whose linearised learning loop is predicted to diverge are run, not
refused: the map is where the
linear prediction and the nonlinear outcome are compared.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import math
import os

import numpy as np

from ilc.errors import InputError
from ilc.learn.laws import PDModified
from ilc.walker.pd_ilc import pd_ilc, slope_continuation
from ilc.walker.run.setup import LearnSetup, is_chapter6, prepare
from ilc.walker.run.spec import CONTINUATION_STEPS, WalkLearnSpec, spec_from_choices
from ilc.walker.walker_law import WalkerLaw

CONVERGED_RMS = 1e-8  # as walk-learn's "converged": below it, and 1e4 below the first step


def walk_settings(
    model: str,
    steps: int,
    choices: WalkLearnSpec | None = None,
    params: dict | None = None,
    continuation_steps: int | None = None,
) -> dict:
    """The JSON settings of a walking gain map, checked by preparing the run once.

    ``choices`` (its learning choices count; default the walker's declared run with the
    eq. 6.4 law) must use the eq. 6.4 law (``pdm``): the map scales its designed gains.
    ``continuation_steps`` (of the slope continuation the walker declares) defaults to
    ``min(1000, steps // 2)``.

    Raises
    ------
    InputError
        For a model without inputs, another law, or a run that cannot be prepared.
    """
    if choices is None:
        import generated

        choices = WalkLearnSpec.defaults_for(generated.get(model), law="pdm")
    if choices.law != "pdm":
        raise InputError(
            f"walk-gains scales the designed eq. 6.4 gains: use --law pdm, not {choices.law}"
        )
    if continuation_steps is None:
        continuation_steps = min(CONTINUATION_STEPS, steps // 2)
    settings = {
        "model": model,
        "steps": int(steps),
        "choices": choices.choices(),
        "params": dict(params or {}),
        "continuation_steps": int(continuation_steps),
    }
    setup = _prepared(_key(settings))
    settings["kp"] = np.asarray(setup.kp).tolist()
    settings["kd"] = np.asarray(setup.kd).tolist()
    return settings


def _key(settings: dict) -> str:
    """The cache key of a run's preparation: its settings and, for a reference read from a
    file, the file's size and time of change, so that a file changed between two runs in
    one process (a library user, a Dask worker) is read again."""
    reference = settings["choices"].get("reference")
    stamp = None
    if isinstance(reference, str) and reference not in ("pd", "optimised"):
        with contextlib.suppress(OSError):
            info = os.stat(reference)
            stamp = [info.st_size, info.st_mtime_ns, info.st_ino]
    return json.dumps({**settings, "_reference_file": stamp}, sort_keys=True)


@functools.lru_cache(maxsize=4)
def _prepared(key: str) -> LearnSetup:
    """The run's :class:`~ilc.walker.run.setup.LearnSetup`, once per process.

    With the designed gains in the settings (``kp``, ``kd``: every point's worker), chapter 6's
    run skips their design, the costly part of preparing it: the reference and the lifted
    step are rebuilt (a tenth of a second) and the law takes the given gains.
    """
    import generated

    settings = json.loads(key)
    model = generated.get(settings["model"])
    choices = spec_from_choices(settings["choices"])
    given = settings.get("kp") is not None and settings.get("kd") is not None
    fast = given and is_chapter6(model, choices) and choices.gains == "designed"
    if fast:
        base = prepare(model, dataclasses.replace(choices, gains="thesis"), settings["params"])
        kp, kd = np.asarray(settings["kp"]), np.asarray(settings["kd"])
        law = WalkerLaw(PDModified(kp, kd), base.law.step)
        return dataclasses.replace(base, law=law, kp=kp, kd=kd)
    setup = prepare(model, choices, settings["params"])
    if setup.kp is None or setup.kd is None:
        raise InputError(f"{model.name}: the design gave no eq. 6.4 gains to scale")
    return setup


def walk_gains_point(settings: dict, point: dict) -> dict:
    """One walk-learn run at the point's gain scales.

    Returns
    -------
    dict
        ``fell``, ``fall_step`` (-1 if none), ``converged``, ``steps_to_converge`` (-1 if
        never), ``final_rms_state_error``, ``final_rms_input_error``,
        ``learning_spectral_radius`` (the linearised learning loop's, at these gains),
        ``steps_completed`` and ``status`` (``ok``, ``fell`` or ``diverged``).
    """
    import generated

    setup = _prepared(_key(settings))
    model = generated.get(settings["model"])
    kp = np.asarray(setup.kp) * float(point["kp_scale"])
    kd = np.asarray(setup.kd) * float(point["kd_scale"])
    law = WalkerLaw(PDModified(kp, kd), setup.law.step)
    choices = spec_from_choices(settings["choices"])
    start = choices.start_slope(model)
    steps = settings["steps"]
    schedule = None
    if start and settings["continuation_steps"]:
        schedule = slope_continuation(math.radians(start), settings["continuation_steps"])
    run = pd_ilc(
        model,
        setup.reference,
        steps,
        kp,
        kd,
        settings["params"],
        law=law,
        feedback=setup.feedback,
        fb_matrix=setup.k_fb,
        slope=schedule,
        rtol=choices.rtol,
    )
    rms = run.rms_state_error
    below = np.flatnonzero(rms < CONVERGED_RMS)
    reduction = rms[0] / rms[-1] if len(rms) and rms[-1] > 0 else math.inf
    converged = bool(not run.fell and not run.diverged and len(rms) == steps)
    converged = converged and bool(len(below) and rms[-1] < CONVERGED_RMS and reduction >= 1e4)
    status = "fell" if run.fell else ("diverged" if run.diverged else "ok")
    return {
        "fell": bool(run.fell),
        "fall_step": int(run.fall.step_index) if run.fell else -1,
        "converged": converged,
        "steps_to_converge": int(below[0]) if len(below) else -1,
        "final_rms_state_error": float(rms[-1]) if len(rms) else math.nan,
        "final_rms_input_error": float(run.rms_input_error[-1]) if len(rms) else math.nan,
        "learning_spectral_radius": float(law.rate()),
        "steps_completed": int(run.steps_completed),
        "status": status,
    }
