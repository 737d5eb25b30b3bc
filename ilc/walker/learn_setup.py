"""What a walk-learn run learns against, with what, and how: reference, feedback, law, ground.

:func:`prepare` turns the job's choices (:class:`LearnChoices`) into a :class:`LearnSetup`:

* the reference (``"pd"``: chapter 6's PD-tracked gait, compass gait only; ``"optimised"``:
  the gait optimiser's gait for ``period`` and ``step_length``; or a saved gait file);
* the reference feedback (none, a per-joint PD ``(Kp, Kd)``, or a periodic LQR) and its
  schedule (kept, or held then faded to zero);
* the law, designed on the lifted step (:mod:`ilc.walker.law_design`) over the nominal and
  ``1 +- mass margin`` masses, as chapter 6 designs. A fading feedback changes the plant the
  learner sees, so the law is scheduled: one is designed at each scale the schedule passes
  through (1, 0.5, 0) and the nearest acts (:class:`~ilc.walker.walker_law.ScheduledLaw`).
  Where no law is robust to the masses at a scale (without feedback an optimised gait is
  often unstable), that scale's law is designed for the nominal model; the predicted rate
  over the masses is reported either way. The
  compass gait's chapter-6 default (``pdm``, PD reference, no feedback) keeps its own design
  (:func:`ilc.walker.learning_operator.design_gains`), so its results are unchanged;
* the ground: flat, or rough (:class:`ilc.sim.terrain.RoughGround`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, Optional, Tuple, Union

import numpy as np

from ilc.errors import InputError, WalkerFell
from ilc.learn.laws import PDModified
from ilc.walker.feedback import joint_pd, periodic_lqr
from ilc.walker.law_design import Design, check_law, design_law
from ilc.walker.learning_operator import THESIS_KD_PD, THESIS_KP_PD, design_gains
from ilc.walker.lifted_step import LiftedStep, lifted_step
from ilc.walker.pd_ilc import feedback_fade
from ilc.walker.reference import WalkerReference, make_reference, reference_from_gait
from ilc.walker.walker_law import ScheduledLaw, WalkerLaw

DESIGN_MASS_MARGIN = 0.15
THESIS_MODEL = "compass_gait"  # chapter 6's reference, impulse model and gains are its own


@dataclass(frozen=True)
class LearnChoices:
    """The walk-learn choices, as the command line gives them (see :func:`prepare`)."""

    law: str = "pdm"
    gains: str = "designed"
    kd_scale: float = 1.0
    reference: str = "pd"
    period: Optional[float] = None
    step_length: Optional[float] = None
    feedback: Union[None, str, Tuple[float, float]] = None
    fade: Optional[Tuple[int, int]] = None
    roughness: float = 0.0
    seed: int = 0
    inner_law: str = "pdm"
    #: Error-controlled integration of every trial (``None``: the fixed-step RK4).
    rtol: Optional[float] = None

    def settings(self) -> Dict:
        """The choices as JSON (checkpoints compare them; ``rtol`` only when set, so that
        checkpoints written before it existed still resume)."""
        fb = list(self.feedback) if isinstance(self.feedback, tuple) else self.feedback
        extra = {} if self.rtol is None else {"rtol": self.rtol}
        return {
            **extra,
            "law": self.law,
            "reference": self.reference,
            "period": self.period,
            "step_length": self.step_length,
            "feedback": fb,
            "fade": None if self.fade is None else list(self.fade),
            "roughness": self.roughness,
            "seed": self.seed,
            "inner_law": self.inner_law,
        }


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
    gait : object or None
        The optimised or loaded :class:`~ilc.gait.GaitResult`, if any.
    chapter6 : bool
        Chapter 6's run: the compass gait's PD reference, eq. 6.4, no feedback (its rate is
        the whole learning operator's spectral radius, the thesis' quantity).
    """

    reference: WalkerReference
    law: WalkerLaw
    kp: Optional[np.ndarray]
    kd: Optional[np.ndarray]
    k_fb: Optional[np.ndarray]
    feedback: Optional[Callable[[int], float]]
    rates: Dict[str, float]
    design: Dict = field(default_factory=dict)
    gait: object = None
    chapter6: bool = False

    def feedback_scales(self, steps: int) -> Tuple[float, float]:
        """The feedback's scale in the first and the last step."""
        if self.feedback is None:
            return 0.0, 0.0
        return self.feedback(0), self.feedback(max(steps - 1, 0))


def mass_scaled(model, params: dict, factor: float) -> dict:
    """``params`` with every mass (unit ``kg``) and inertia (``kg m^2``) times ``factor``."""
    out = dict(params)
    for p in model.parameters:
        if getattr(p, "unit", None) in ("kg", "kg m^2"):
            out[p.name] = float(params.get(p.name, p.default)) * factor
    return out


def choose_reference(model, choices: LearnChoices, params: dict):
    """The reference gait and the gait it came from (``None`` for ``"pd"``)."""
    from ilc.gait import GaitTargets, optimise_gait
    from ilc.gait.optimise import GaitInfeasible
    from ilc.gait.result import GaitResult

    flat = dict(params, slope=0.0)
    kind = choices.reference
    if kind == "pd":
        if choices.period is not None or choices.step_length is not None:
            raise InputError("--period and --step-length go with --reference optimised")
        if model.name != THESIS_MODEL:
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
        if choices.period is not None or choices.step_length is not None:
            raise InputError("--period and --step-length go with --reference optimised")
        if not Path(kind).is_file():
            raise InputError(f"--reference {kind!r}: not pd, optimised or an existing gait file")
        gait = GaitResult.load(kind, model, flat)
    return reference_from_gait(model, gait), gait


def feedback_gain(model, choices: LearnChoices, reference: WalkerReference, params: dict):
    """The feedback gain (``None`` without feedback)."""
    fb = choices.feedback
    if fb is None or fb == "none":
        return None
    if fb == "lqr":
        return periodic_lqr(model, reference, dict(params, slope=0.0))
    kp, kd = fb
    return joint_pd(model, kp, kd, reference)


def prepare(model, choices: LearnChoices, params: Optional[dict] = None) -> LearnSetup:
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
    no_feedback = choices.feedback is None or choices.feedback == "none"
    chapter6 = (
        model.name == THESIS_MODEL
        and choices.reference == "pd"
        and law_name == "pdm"
        and no_feedback
    )
    if choices.gains == "thesis" and not chapter6:
        raise InputError(
            "--gains thesis are section 6.3's eq. 6.4 gains for the compass gait's PD "
            "reference without feedback; use --gains designed"
        )
    if choices.kd_scale != 1.0 and not chapter6:
        raise InputError("--kd-scale applies to the compass gait's chapter-6 gains only")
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
    kp = kd = None
    if chapter6:
        if choices.gains == "thesis":
            kp, kd = THESIS_KP_PD, THESIS_KD_PD
        else:
            kp, kd, _, _ = design_gains(model, reference, params)
        kd = kd * choices.kd_scale
        law = WalkerLaw(PDModified(kp, kd), nominal)
        design = {"kp": np.asarray(kp).tolist(), "kd": np.asarray(kd).tolist()}
        rates = {"initial": law.rate(), "final": law.rate(), "worst": law.rate()}
    else:
        laws, design, masses, falling = [], {}, [], []
        for s in scales:
            base = nominal if s == scales[0] else step_at(s)
            variants = []
            for f in (1 - DESIGN_MASS_MARGIN, 1 + DESIGN_MASS_MARGIN):
                try:
                    variants.append(step_at(s, f))
                except WalkerFell:  # this robot does not even walk the reference step
                    falling.append({"feedback_scale": s, "mass_factor": f})
            inner = choices.inner_law
            found: Design = design_law(law_name, [base] + variants, inner=inner)
            if (found.worst_rate > 1.0 or len(variants) < 2) and len(scales) > 1:
                # No law is robust to the masses at this scale of a fading feedback (without
                # feedback an optimised gait is often unstable): design for the nominal model.
                found = design_law(law_name, [base], inner=inner)
            laws.append(found.law)
            masses += [found.law.rate(v) for v in variants]
            design[f"feedback_scale_{s:g}"] = found.gains
        law = laws[0] if len(laws) == 1 else ScheduledLaw(tuple(scales), tuple(laws))
        if len(laws) == 1:
            design = design[f"feedback_scale_{scales[0]:g}"]
        if law_name == "pdm" and len(laws) == 1:
            kp, kd = np.asarray(design["kp"]), np.asarray(design["kd"])
        by_scale = [sub.rate() for sub in laws]
        rates = {"initial": by_scale[0], "final": by_scale[-1], "worst": max(by_scale)}
        rates.update(mass_margin=DESIGN_MASS_MARGIN, worst_over_masses=max(masses, default=None))
        if falling:
            rates["masses_that_fall"] = falling
    return LearnSetup(reference, law, kp, kd, k_fb, feedback, rates, design, gait, chapter6)


def terrain_of(choices: LearnChoices):
    """``terrain(k)`` (m) for rough ground, ``None`` for flat."""
    from ilc.sim.terrain import RoughGround

    if not choices.roughness:
        return None
    if not math.isfinite(choices.roughness) or choices.roughness < 0:
        raise InputError(f"terrain roughness must be >= 0, got {choices.roughness!r}")
    return RoughGround(choices.roughness, choices.seed)
