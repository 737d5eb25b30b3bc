"""The ``ilc walk-learn`` options beyond chapter 6 (law, reference, feedback, ground), and
the :class:`~ilc.walker.run.spec.WalkLearnSpec` of parsed arguments.

Defaults depend on the walker and come from its declaration (``model.learning``, through
:meth:`~ilc.walker.run.spec.WalkLearnSpec.defaults_for`). The compass gait declares chapter
6's run (``--law pdm``, ``--reference pd``, no feedback), so its results are unchanged. The
other shipped walkers declare an optimised gait (``--reference optimised --period T
--step-length L``) learned by norm-optimal ILC under a periodic LQR feedback
(``--feedback-gains lqr``), kept unless ``--feedback-fade`` fades it: an optimised gait is
often unstable open loop (RABBIT's, the kneed walker's on flat ground), and a fading feedback
is a choice the user makes knowingly.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ilc.cli.argtypes import (
    add_terrain_options,
    add_tolerance_option,
    feedback_fade,
    feedback_gains,
    positive_float,
)
from ilc.errors import InputError
from ilc.walker.law_design import Q_FILTER_INNERS, WALKER_LAWS
from ilc.walker.run.spec import WalkLearnSpec

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

_PD_ONLY = (
    ("--law", "law"),
    ("--inner-law", "inner_law"),
    ("--reference", "reference"),
    ("--period", "period"),
    ("--step-length", "step_length"),
    ("--feedback-gains", "feedback_gains"),
    ("--feedback-fade", "feedback_fade"),
    ("--rtol", "rtol"),
)


def add_walk_learn_options(p) -> None:
    """The options of :class:`~ilc.walker.run.spec.WalkLearnSpec` beyond chapter 6's (see
    the module); the defaults (``None``) are the walker's."""
    p.add_argument(
        "--law",
        choices=WALKER_LAWS,
        default=None,
        help="pd: the update law, designed for the walker (default pdm, eq. 6.4, for the "
        "compass gait; norm-optimal for the others)",
    )
    p.add_argument(
        "--inner-law",
        choices=Q_FILTER_INNERS,
        default=None,
        help="--law q-filter: the law inside the zero-phase filter (default pdm)",
    )
    p.add_argument(
        "--reference",
        default=None,
        metavar="pd|optimised|FILE",
        help="pd: the gait to learn: chapter 6's PD-tracked gait (compass gait, its "
        "default), an optimised one (--period, --step-length; the others' default), or a "
        "gait saved by `ilc optimise-gait --out FILE`",
    )
    p.add_argument(
        "--period",
        type=positive_float,
        default=None,
        help="--reference optimised: the step period T (s; no default, it is needed)",
    )
    p.add_argument(
        "--step-length",
        type=positive_float,
        default=None,
        help="--reference optimised: the step length L (m; no default, it is needed)",
    )
    p.add_argument(
        "--feedback-gains",
        type=feedback_gains,
        default=None,
        metavar="none|lqr|KP,KD",
        help="pd: feedback about the reference at each sample: a PD per actuated joint "
        "(N m/rad, N m s/rad) or a periodic LQR (default none for the compass gait, lqr "
        "for the others)",
    )
    p.add_argument(
        "--feedback-fade",
        type=feedback_fade,
        default=None,
        metavar="none|HOLD,FADE",
        help="pd: keep the feedback (none, the default) or hold it HOLD steps, then fade it "
        "to zero over FADE steps",
    )
    add_tolerance_option(p, "every trial")
    add_terrain_options(p)


def walk_learn_spec(args, model: WalkerModel) -> WalkLearnSpec:
    """The :class:`WalkLearnSpec` of parsed ``ilc walk-learn`` arguments, with the walker's
    defaults; refuses options that do not go together (one line)."""
    if args.method == "d-impulse" and args.gains is not None:
        raise InputError(
            "--gains applies to --method pd (section 6.1 has one gain matrix, eq. 6.3)"
        )
    params = dict(args.param or [])
    if "slope" in params:
        raise InputError(
            "walk-learn learns on flat ground; --slope-deg sets where a slope continuation "
            "starts (not --param slope)"
        )
    run = dict(
        method=args.method,
        steps=args.steps,
        slope_deg=args.slope_deg,
        kd_scale=args.kd_scale,
        mass_error=args.mass_error,
        params=params,
    )
    if args.method == "d-impulse":
        _refuse_pd_options(args)
        return WalkLearnSpec.defaults_for(model, **run)
    if args.inner_law is not None and args.law != "q-filter":
        raise InputError("--inner-law goes with --law q-filter")
    spec = WalkLearnSpec.defaults_for(
        model,
        law=args.law,
        gains=args.gains,
        reference=args.reference,
        period=args.period,
        step_length=args.step_length,
        feedback=args.feedback_gains,
        fade=args.feedback_fade,
        roughness=args.terrain_roughness,
        seed=args.seed,
        inner_law=args.inner_law,
        rtol=args.rtol,
        **run,
    )
    if not spec.has_feedback and args.feedback_fade is not None:
        raise InputError("--feedback-fade needs a feedback (--feedback-gains lqr or KP,KD)")
    return spec


def _refuse_pd_options(args) -> None:
    """d-impulse: refuse the options of ``--method pd`` (all named in one line)."""
    extras = [flag for flag, name in _PD_ONLY if getattr(args, name) is not None]
    if args.terrain_roughness:
        extras.append("--terrain-roughness")
    if extras:
        verb = "applies" if len(extras) == 1 else "apply"
        raise InputError(f"{', '.join(extras)} {verb} to --method pd")


def learn_choices(args, model: WalkerModel | str) -> WalkLearnSpec | None:
    """The learning choices of parsed arguments (``None`` for d-impulse): the spec of
    :func:`walk_learn_spec` with only its :data:`~ilc.walker.run.spec.CHOICE_FIELDS` set."""
    if isinstance(model, str):
        import generated

        model = generated.get(model)
    spec = walk_learn_spec(args, model)
    if spec.method == "d-impulse":
        return None
    return WalkLearnSpec(**spec.choices())
