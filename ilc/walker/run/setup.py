"""What a walk-learn run learns against, with what, and how: reference, feedback, law, ground.

:func:`prepare` turns a run's :class:`~ilc.walker.run.spec.WalkLearnSpec` into a
:class:`LearnSetup`:

* the reference (``"pd"``: chapter 6's PD-tracked gait, for a walker that declares it
  (``pd_reference``); ``"optimised"``:
  the gait optimiser's gait for ``period`` and ``step_length``; or a saved gait file);
* the reference feedback (none, a per-joint PD ``(Kp, Kd)``, or a periodic LQR) and its
  schedule (kept, or held then faded to zero);
* the law, designed on the lifted step (:mod:`ilc.walker.law_design`) over the nominal and
  ``1 +- mass margin`` masses, as chapter 6 designs. A fading feedback changes the plant the
  learner sees, so the law is scheduled: one is designed at each scale the schedule passes
  through (1, 0.5, 0) and the nearest acts (:class:`~ilc.walker.walker_law.ScheduledLaw`).
  Where no law is robust to the masses at a scale (without feedback an optimised gait is
  often unstable), that scale's law is designed for the nominal model; the predicted rate
  over the masses is reported either way. Chapter 6's run (``pdm``, the PD reference, no
  feedback) keeps its own design (:func:`ilc.walker.learning_operator.design_gains`), so its
  results are unchanged;
* the ground: flat, or rough (:class:`ilc.sim.terrain.RoughGround`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ilc.errors import InputError, WalkerFell
from ilc.learn.laws import PDModified
from ilc.walker.feedback import joint_pd, periodic_lqr
from ilc.walker.law_design import Design, check_law, design_law
from ilc.walker.learning_operator import THESIS_KD_PD, THESIS_KP_PD, design_gains
from ilc.walker.lifted_step import LiftedStep, lifted_step
from ilc.walker.pd_ilc import feedback_fade, history_width
from ilc.walker.reference import WalkerReference, make_reference, reference_from_gait
from ilc.walker.run.spec import WalkLearnSpec
from ilc.walker.walker_law import ScheduledLaw, WalkerLaw

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.gait.result import GaitResult

DESIGN_MASS_MARGIN = 0.15


@dataclass
class LearnSetup:
    """A prepared run.

    Attributes
    ----------
    reference : WalkerReference
    law : WalkerLaw
    kp, kd : ndarray, shape (n_u, n_x), or None
        The eq. 6.4 gains (``pdm``), for the record.
    k_fb : ndarray, shape (n_u, n_x) or (M, n_u, n_x), or None
        The feedback gain.
    feedback : callable or None
        ``feedback(k)``: its scale in step ``k``.
    rates : dict
        The nominal model's predicted rates under the first and the last step's feedback,
        and the worst over the schedule's scales (``"initial"``, ``"final"``, ``"worst"``:
        what a run is refused on); designed laws add ``"worst_over_masses"`` (``None`` if
        every mass variant falls) and ``"masses_that_fall"``.
    design : dict
        What the design chose (gains or weights), JSON-ready.
    gait : GaitResult or None
        The optimised or loaded :class:`~ilc.gait.GaitResult`, if any.
    chapter6 : bool
        Chapter 6's run: the PD reference, eq. 6.4, no feedback (its rate is the whole
        learning operator's spectral radius, the thesis' quantity).
    """

    reference: WalkerReference
    law: WalkerLaw
    kp: np.ndarray | None
    kd: np.ndarray | None
    k_fb: np.ndarray | None
    feedback: Callable[[int], float] | None
    rates: dict[str, float]
    design: dict = field(default_factory=dict)
    gait: GaitResult | None = None
    chapter6: bool = False

    def feedback_scales(self, steps: int) -> tuple[float, float]:
        """The feedback's scale in the first and the last step."""
        if self.feedback is None:
            return 0.0, 0.0
        return self.feedback(0), self.feedback(max(steps - 1, 0))


def mass_scaled(model: WalkerModel, params: dict, factor: float) -> dict:
    """``params`` with every mass (unit ``kg``) and inertia (``kg m^2``) times ``factor``."""
    out = dict(params)
    for p in model.parameters:
        if getattr(p, "unit", None) in ("kg", "kg m^2"):
            out[p.name] = float(params.get(p.name, p.default)) * factor
    return out


def _no_targets(spec: WalkLearnSpec) -> None:
    if spec.period is not None or spec.step_length is not None:
        raise InputError("--period and --step-length go with --reference optimised")


def choose_reference(model: WalkerModel, choices: WalkLearnSpec, params: dict):
    """The reference gait and the gait it came from (``None`` for ``"pd"``).

    Returns
    -------
    reference : WalkerReference
    gait : GaitResult or None
    """
    from ilc.gait import GaitTargets, optimise_gait
    from ilc.gait.optimise import GaitInfeasible
    from ilc.gait.result import GaitResult

    flat = dict(params, slope=0.0)
    kind = choices.reference
    if kind == "pd":
        _no_targets(choices)
        if not model.learning.pd_reference:
            raise InputError(
                f"--reference pd is chapter 6's PD-tracked passive gait of the compass gait; "
                f"for {model.name} use --reference optimised --period T --step-length L, "
                f"or --reference FILE"
            )
        return make_reference(model, params=flat), None
    if kind == "optimised":
        if choices.period is None or choices.step_length is None:
            raise InputError("--reference optimised needs --period T and --step-length L")
        try:
            gait = optimise_gait(
                model, flat, GaitTargets(period=choices.period, step_length=choices.step_length)
            )
        except GaitInfeasible as exc:
            raise InputError(f"--reference optimised: {exc}") from None
    else:
        _no_targets(choices)
        if not Path(kind).is_file():
            raise InputError(f"--reference {kind!r}: not pd, optimised or an existing gait file")
        gait = GaitResult.load(kind, model, flat)
    return reference_from_gait(model, gait), gait


def feedback_gain(
    model: WalkerModel, choices: WalkLearnSpec, reference: WalkerReference, params: dict
) -> np.ndarray | None:
    """The feedback gain, shape ``(n_u, n_x)`` or ``(M, n_u, n_x)`` (``None`` without)."""
    if not choices.has_feedback:
        return None
    if choices.feedback == "lqr":
        return periodic_lqr(model, reference, dict(params, slope=0.0))
    kp, kd = choices.feedback
    return joint_pd(model, kp, kd, reference)


def is_chapter6(model: WalkerModel, choices: WalkLearnSpec) -> bool:
    """Whether the run is chapter 6's: the PD reference, ``pdm``, no feedback."""
    return (
        model.learning.pd_reference
        and choices.reference == "pd"
        and check_law(choices.law) == "pdm"
        and not choices.has_feedback
    )


def _check_gains(model: WalkerModel, choices: WalkLearnSpec, chapter6: bool) -> None:
    thesis = chapter6 and model.learning.thesis_gains
    if choices.gains == "thesis" and not thesis:
        raise InputError(
            "--gains thesis are section 6.3's eq. 6.4 gains for the compass gait's PD "
            "reference without feedback; use --gains designed"
        )
    if choices.kd_scale != 1.0 and not thesis:
        raise InputError("--kd-scale applies to the compass gait's chapter-6 gains only")


def prepare(model: WalkerModel, choices: WalkLearnSpec, params: dict | None = None) -> LearnSetup:
    """The reference, feedback and designed law of a run (see the module docstring).

    ``params`` are the *model's* parameters (the learner's; the simulated robot may differ).

    Raises
    ------
    InputError
        For an unknown law, a reference that cannot be built, thesis gains on another law or
        model, or a design whose predicted rate exceeds what learning can survive (the caller
        decides; the rates are in the setup).
    """
    params = dict(params or {})
    law_name = check_law(choices.law)
    chapter6 = is_chapter6(model, choices)
    _check_gains(model, choices, chapter6)
    reference, gait = choose_reference(model, choices, params)
    k_fb = feedback_gain(model, choices, reference, params)
    feedback = None
    if k_fb is not None:
        feedback = (lambda k: 1.0) if choices.fade is None else feedback_fade(*choices.fade)
    scales = [0.0] if feedback is None else ([1.0] if choices.fade is None else [1.0, 0.5, 0.0])
    flat = dict(params, slope=0.0)

    def step_at(scale, factor=1.0) -> LiftedStep:
        return lifted_step(model, reference, mass_scaled(model, flat, factor), scale, k_fb)

    try:
        nominal = step_at(scales[0])
    except WalkerFell as exc:
        raise InputError(
            f"the reference step falls under its own torques and this feedback ({exc})"
        ) from None
    if chapter6:
        law, kp, kd, design, rates = _chapter6_law(model, choices, reference, nominal, params)
    else:
        law, kp, kd, design, rates = _designed_law(
            law_name, choices.inner_law, scales, step_at, nominal
        )
    return LearnSetup(reference, law, kp, kd, k_fb, feedback, rates, design, gait, chapter6)


def _chapter6_law(model: WalkerModel, choices, reference, nominal, params):
    """Chapter 6's eq. 6.4: section 6.3's gains or the designed ones, times ``kd_scale``."""
    if choices.gains == "thesis":
        kp, kd = THESIS_KP_PD, THESIS_KD_PD
    else:
        kp, kd, _, _ = design_gains(model, reference, params)
    kd = kd * choices.kd_scale
    law = WalkerLaw(PDModified(kp, kd), nominal)
    design = {"kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
    rates = {"initial": law.rate(), "final": law.rate(), "worst": law.rate()}
    return law, kp, kd, design, rates


def _designed_law(law_name: str, inner: str, scales: list[float], step_at, nominal):
    """A law designed at each feedback scale over the nominal and the margin's masses."""
    laws, design, masses, falling = [], {}, [], []
    for s in scales:
        base = nominal if s == scales[0] else step_at(s)
        variants = []
        for f in (1 - DESIGN_MASS_MARGIN, 1 + DESIGN_MASS_MARGIN):
            try:
                variants.append(step_at(s, f))
            except WalkerFell:  # this robot does not even walk the reference step
                falling.append({"feedback_scale": s, "mass_factor": f})
        found: Design = design_law(law_name, [base] + variants, inner=inner)
        if (found.worst_rate > 1.0 or len(variants) < 2) and len(scales) > 1:
            # No law is robust to the masses at this scale of a fading feedback (without
            # feedback an optimised gait is often unstable): design for the nominal model.
            found = design_law(law_name, [base], inner=inner)
        laws.append(found.law)
        masses += [found.law.rate(v) for v in variants]
        design[f"feedback_scale_{s:g}"] = found.gains
    law = laws[0] if len(laws) == 1 else ScheduledLaw(tuple(scales), tuple(laws))
    kp = kd = None
    if len(laws) == 1:
        design = design[f"feedback_scale_{scales[0]:g}"]
        if law_name == "pdm":
            kp, kd = np.asarray(design["kp"]), np.asarray(design["kd"])
    by_scale = [sub.rate() for sub in laws]
    rates = {"initial": by_scale[0], "final": by_scale[-1], "worst": max(by_scale)}
    rates.update(mass_margin=DESIGN_MASS_MARGIN, worst_over_masses=max(masses, default=None))
    if falling:
        rates["masses_that_fall"] = falling
    return law, kp, kd, design, rates


def terrain_of(choices: WalkLearnSpec):
    """``terrain(k)`` (m) for rough ground, ``None`` for flat."""
    from ilc.sim.terrain import RoughGround

    if not choices.roughness:
        return None
    if not math.isfinite(choices.roughness) or choices.roughness < 0:
        raise InputError(f"terrain roughness must be >= 0, got {choices.roughness!r}")
    return RoughGround(choices.roughness, choices.seed)


def true_params(
    model: WalkerModel, mass_error: float, params: dict[str, float] | None = None
) -> dict[str, float]:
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


def memory_estimate(model: WalkerModel, method: str, steps: int, samples: int = 1) -> float:
    """Bytes the history of ``steps`` steps needs (``samples``: torque samples per step).

    pd: the preallocated float64 history row (:func:`ilc.walker.pd_ilc.history_width`) twice
    (the run's copy of it, or the history read from a checkpoint), plus the two RMS series as
    Python float lists and as JSON text. d-impulse: per step two small arrays in lists (about
    130 bytes each) and the same output lists.
    """
    outputs = 2 * (8 + 24) + 2 * 24
    if method == "pd":
        return float(steps) * (2 * 8 * history_width(model, samples) + outputs)
    return float(steps) * (2 * 130 + 2 * 8 * (model.n_u + model.n_x) + outputs)
