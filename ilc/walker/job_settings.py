"""The walk-learn job's settings: its constants, gains, simulated masses and memory estimate.

Used by :mod:`ilc.walker.job` (which re-exports the public names) and the method branches
:mod:`ilc.walker.pd_job` and :mod:`ilc.walker.impulse_job`.
"""

from __future__ import annotations

from numbers import Real
from typing import Dict, Optional

from ilc.core.validation import nonnegative_int, positive_finite, positive_int
from ilc.errors import InputError
from ilc.walker.learning_operator import THESIS_KD_PD, THESIS_KP_PD, design_gains
from ilc.walker.pd_ilc import history_width
from ilc.walker.reference import make_reference

METHODS = ("d-impulse", "pd")
GAINS = ("thesis", "designed")
CONTINUATION_STEPS = 1000
CONTINUATION_SLOPE_DEG = -3.0
CHECKPOINT_EVERY = 200
# Refuse gains whose linearised learning loop clearly expands; the section 6.3 gains (1.0002
# about our reference) still run, so that what they do can be reported.
DIVERGENCE_RADIUS = 1.01


def check_arguments(method, steps, kd_scale, continuation_steps, gains) -> int:
    """Refuse bad arguments of :func:`ilc.walker.job.run` (one line naming the parameter).

    Returns ``steps`` as an ``int``.
    """
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    steps = positive_int(steps, "steps")
    positive_finite(kd_scale, "kd_scale")
    nonnegative_int(continuation_steps, "continuation_steps")
    if method == "pd" and gains not in GAINS:
        raise InputError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    return steps


def reference_and_gains(model, gains: str, kd_scale: float = 1.0):  # chapter 6's
    """The reference gait and ``(kp, kd)``: the section 6.3 gains or the designed ones."""
    if gains not in GAINS:
        raise InputError(f"unknown gains {gains!r}; choose 'thesis' or 'designed'")
    reference = make_reference(model)
    if gains == "thesis":
        kp, kd = THESIS_KP_PD, THESIS_KD_PD
    else:
        kp, kd, _, _ = design_gains(model, reference)
    return reference, kp, kd * kd_scale


def true_params(model, mass_error: float, params: Optional[Dict[str, float]] = None):
    """The simulated robot's parameters: the model's (``params`` over its defaults) with every
    mass and inertia ``(1 + mass_error)`` times the model's (compass gait: ``m``, ``m_h``).

    Without a mass error, ``params`` itself (the nominal masses are the model's defaults).
    """
    if (
        isinstance(mass_error, bool)
        or not isinstance(mass_error, Real)
        or not -0.5 < mass_error < 1.0
    ):
        raise InputError(f"mass_error must lie in (-0.5, 1), got {mass_error!r}")
    params = dict(params or {})
    if not mass_error:
        return params
    defaults = {p.name: float(p.default) for p in model.parameters}
    if not any(getattr(p, "unit", None) == "kg" for p in model.parameters):
        raise InputError(f"mass_error needs the model's masses; {model.name} declares none (kg)")
    out = dict(params)
    for p in model.parameters:
        if getattr(p, "unit", None) in ("kg", "kg m^2"):
            out[p.name] = float(params.get(p.name, defaults[p.name])) * (1 + mass_error)
    return out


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
