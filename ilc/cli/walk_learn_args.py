"""The ``ilc walk-learn`` options beyond chapter 6: law, reference, feedback and ground.

Defaults depend on the walker. The compass gait keeps chapter 6's run (``--law pdm``,
``--reference pd``, no feedback), so its results are unchanged. Any other walker learns an
optimised gait (``--reference optimised --period T --step-length L``) by norm-optimal ILC
under a periodic LQR feedback (``--feedback-gains lqr``), kept unless ``--feedback-fade``
fades it: an optimised gait is often unstable open loop (RABBIT's, the kneed walker's on
flat ground), and a fading feedback is a choice the user makes knowingly.
"""

from __future__ import annotations

import argparse
import math

from ilc.cli.argtypes import add_terrain_options, add_tolerance_option, positive_float
from ilc.errors import InputError
from ilc.walker.law_design import Q_FILTER_INNERS, WALKER_LAWS
from ilc.walker.learn_setup import THESIS_MODEL, LearnChoices


def feedback_gains(text: str):
    """``none``, ``lqr`` or ``KP,KD`` (two finite numbers >= 0)."""
    text = str(text).strip().lower()
    if text in ("none", "lqr"):
        return text
    parts = text.split(",")
    try:
        kp, kd = (float(v) for v in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected none, lqr or KP,KD (two numbers), got {text!r}"
        ) from None
    if not all(math.isfinite(v) and v >= 0 for v in (kp, kd)):
        raise argparse.ArgumentTypeError(f"KP and KD must be finite and >= 0, got {text!r}")
    return (kp, kd)


def feedback_fade(text: str):
    """``none`` or ``HOLD,FADE`` (steps at full strength, then steps to fade to zero)."""
    text = str(text).strip().lower()
    if text == "none":
        return None
    try:
        hold, fade = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected none or HOLD,FADE (two whole numbers of steps), got {text!r}"
        ) from None
    if hold < 0 or fade < 1:
        raise argparse.ArgumentTypeError(f"HOLD must be >= 0 and FADE >= 1, got {text!r}")
    return (hold, fade)


def add_walk_learn_options(p) -> None:
    """The options of :class:`~ilc.walker.learn_setup.LearnChoices` (see the module)."""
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


def learn_choices(args, model_name: str) -> LearnChoices:
    """The :class:`LearnChoices` of parsed arguments, with the walker's defaults."""
    thesis = model_name == THESIS_MODEL
    if args.method == "d-impulse":
        extras = [
            flag
            for flag, value in (
                ("--law", args.law),
                ("--inner-law", args.inner_law),
                ("--reference", args.reference),
                ("--period", args.period),
                ("--step-length", args.step_length),
                ("--feedback-gains", args.feedback_gains),
                ("--feedback-fade", args.feedback_fade),
                ("--rtol", args.rtol),
            )
            if value is not None
        ]
        if args.terrain_roughness:
            extras.append("--terrain-roughness")
        if extras:
            verb = "applies" if len(extras) == 1 else "apply"
            raise InputError(f"{', '.join(extras)} {verb} to --method pd")
        return None
    if args.inner_law is not None and args.law != "q-filter":
        raise InputError("--inner-law goes with --law q-filter")
    reference = args.reference or ("pd" if thesis else "optimised")
    feedback = args.feedback_gains or ("none" if thesis else "lqr")
    if feedback == "none" and args.feedback_fade is not None:
        raise InputError("--feedback-fade needs a feedback (--feedback-gains lqr or KP,KD)")
    return LearnChoices(
        law=args.law or ("pdm" if thesis else "norm-optimal"),
        gains=args.gains or "designed",
        kd_scale=args.kd_scale,
        reference=reference,
        period=args.period,
        step_length=args.step_length,
        feedback=None if feedback == "none" else feedback,
        fade=args.feedback_fade,
        roughness=args.terrain_roughness,
        seed=args.seed,
        inner_law=args.inner_law or "pdm",
        rtol=args.rtol,
    )
