"""Argument types of the ``ilc`` command line, a parser whose errors take one line, and the
help texts' shape (a subcommand's description, epilog and examples).

Each type turns a command-line word into a value or raises ``ArgumentTypeError``, which
argparse reports as ``ilc CMD: error: argument --flag: ...`` with exit status 2.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

from ilc.core.resources import parse_size
from ilc.errors import InputError


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``ilc walk: error: ...``) and exit status 2."""

    def error(self, message):
        """Exit 2 with ``PROG: error: MESSAGE (see PROG --help)`` on one line."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions and examples as written; every option's help names its default.

    An option whose help does not mention its default already gets ``(default: X)``; options
    without a default value (``None``) say in their help what leaving them out means.
    """

    def _get_help_string(self, action):
        return help_with_default(action)


def help_with_default(action) -> str:
    """``action.help``, with ``(default: X)`` appended where a default is not mentioned."""
    text = action.help or ""
    if (
        action.option_strings
        and action.nargs != 0
        and action.default is not None
        and action.default is not False
        and action.default != argparse.SUPPRESS
        and "default" not in text
    ):
        text += " (default: %(default)s)"
    return text


def nonempty_path(text: str) -> str:
    """A path that is not empty (an empty one would mean ``.`` or, once joined, ``/``)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must be a non-empty path")
    return text


def memory_size(text: str) -> int:
    """``4G``, ``512M``, ``1e9`` -> bytes."""
    try:
        return parse_size(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("max_memory", "must be")) from None


def keep_spec(text: str) -> int | None:
    """``all`` -> ``None``; ``last:N`` -> ``N``."""
    if text == "all":
        return None
    head, _, tail = text.partition(":")
    if head == "last" and tail.isdigit() and int(tail) >= 1:
        return int(tail)
    raise argparse.ArgumentTypeError(f"must be 'all' or 'last:N' with N >= 1, got {text!r}")


def positive_int(text: str) -> int:
    """A positive integer written as one (``1e3`` and ``2.5`` are refused)."""
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < 1 or str(value) != text.strip():
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def nonnegative_int(text: str) -> int:
    """A non-negative integer written as one."""
    if text.strip() == "0":
        return 0
    try:
        return positive_int(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None


def finite_float(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number, zero or above."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number above zero."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return value


def tolerance(text: str) -> float:
    """An integration tolerance: a number in ``[1e-14, 1e-2]``."""
    value = finite_float(text)
    if not 1e-14 <= value <= 1e-2:
        raise argparse.ArgumentTypeError(
            f"a tolerance must lie in [1e-14, 1e-2] (double precision cannot deliver less), "
            f"got {text!r}"
        )
    return value


def state_vector(text: str) -> list[float]:
    """``q1,q2,dq1,dq2`` (one number per state of the model) -> finite floats; the count is
    checked against the model by the job."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be comma-separated numbers, one per state (q1,q2,dq1,dq2), got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


def param_assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` -> ``(NAME, VALUE)``, a finite number (checked against the model later)."""
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not sep or not name.strip() or number is None or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"must be NAME=VALUE with a finite number, got {text!r}")
    return name.strip(), number


def gain_list(text: str) -> list[float]:
    """``a`` or ``a,b``: a gain row (one entry per output)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return values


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


# -- help texts ----------------------------------------------------------------------------


def _example_names() -> tuple[str, str]:
    """The plant and the model the examples name: declared ones, so they cannot go stale
    (the first plant a model declares, else ``siso``; the default model)."""
    import generated
    from ilc.learn.plants import registry

    entries = list(registry().values())
    plant = next((e for e in entries if e.model is not None), entries[-1])
    return plant.name, generated.default_model()


_PLANT, _MODEL = _example_names()
_TARGET_ORDER = ("period", "step_length", "speed")


def known_gaits() -> dict[str, str]:
    """``{walker: "--period T --step-length L"}`` for every walker that declares a gait the
    optimiser is known to meet (``model.learning.known_gait``), in manifest order."""
    import generated

    out = {}
    for name in generated.MODEL_NAMES:
        targets = dict(generated.get(name).learning.known_gait)
        if targets:
            keys = sorted(targets, key=lambda k: (_TARGET_ORDER + (k,)).index(k))
            out[name] = " ".join(f"--{k.replace('_', '-')} {targets[k]:g}" for k in keys)
    return out


# The examples of the subcommands that do not list their own (``add_subcommand(examples=)``).
EXAMPLES = {
    "reproduce": ["ilc reproduce --out out --quick", "ilc reproduce --out out"],
    "experiment": ["ilc experiment chapter4 --plot-dir figs", "ilc experiment chapter3 --json"],
    "bench": ["ilc bench --quick", "ilc bench --only dynamics_batch --json"],
    "sweep": [
        f"ilc sweep gains --plant {_PLANT} --law pd --kp 0:2:21 --kd 0.02:2:21 --cyclic "
        "--out map.parquet",
        "ilc sweep walk-gains --kp-scale 0.8,1.0 --kd-scale 0.5:1.5:5 --steps 400 --out w.parquet",
        "ilc sweep uncertainty --vary m_h=-20%:+20% --vary m=-20%:+20% --points 200 --seed 1 "
        "--out mc.parquet --executor dask --workers 2",
    ],
    "gains": [
        f"ilc sweep gains --plant {_PLANT} --law pd --kp 0.05,0.5 --kd 0:2:21 --samples 20 "
        "--cyclic --out map.parquet",
        "ilc sweep gains --plant siso --law d --kp 0 --kd 0:2.5:51 --out siso.parquet",
    ],
    "walk-gains": [
        f"ilc sweep walk-gains --model {_MODEL} --kp-scale 0.8,1.0 --kd-scale 0.5:1.5:5 "
        "--steps 400 --out walk.parquet",
        "ilc sweep walk-gains --kp-scale 0.5:1.5:9 --kd-scale 0.5:1.5:9 --steps 600 --rtol 1e-10 "
        "--executor dask --scheduler tcp://127.0.0.1:8786 --out walk.parquet",
    ],
    "uncertainty": [
        f"ilc sweep uncertainty --model {_MODEL} --vary m_h=-20%:+20% --vary m=-20%:+20% "
        "--points 200 --seed 1 --out mc.parquet",
        "ilc sweep uncertainty --vary a=-20%:+20% --grid 9 --terrain-roughness 0,0.002 --steps 0 "
        "--out split.parquet",
    ],
    "plot-sweep": [
        "ilc plot-sweep map.parquet --out map.png",
        "ilc plot-sweep walk.parquet --out walk.png --z steps_to_converge",
    ],
}


def add_subcommand(
    sub,
    name: str,
    summary: str,
    description: str = "",
    epilog: str = "",
    examples: Sequence[str] | None = None,
) -> argparse.ArgumentParser:
    """A subcommand with its summary, a description and an epilog ending in examples.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers to add it to.
    name, summary : str
        The subcommand as typed, and its one-line help (the description's first line).
    description, epilog : str, optional
        More text before and after the options.
    examples : sequence of str, optional
        Command lines shown last (default: those of :data:`EXAMPLES` under ``name``).

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser.
    """
    lines = EXAMPLES[name] if examples is None else examples
    examples = "examples:\n" + "\n".join(f"  {line}" for line in lines)
    return sub.add_parser(
        name,
        help=summary,
        description=f"{summary[0].upper()}{summary[1:]}."
        + (f"\n\n{description}" * bool(description)),
        epilog=f"{epilog}\n\n{examples}" if epilog else examples,
        formatter_class=HelpFormatter,
    )


def add_tolerance_option(p, what: str) -> None:
    """``--rtol``: error-controlled integration of ``what``."""
    p.add_argument(
        "--rtol",
        type=tolerance,
        default=None,
        help=f"integrate {what} with error control at this relative (and absolute) "
        "tolerance: Dormand-Prince 5(4), or 8(5,3) below 1e-8, one compiled call per step "
        "or per walk (default: the fixed-step RK4, h = 1 ms, which every published result "
        "and checkpoint used)",
    )


def add_terrain_options(p) -> None:
    """``--terrain-roughness H`` and ``--seed S``: rough ground (:mod:`ilc.sim.terrain`)."""
    p.add_argument(
        "--terrain-roughness",
        type=nonnegative_float,
        default=0.0,
        metavar="H",
        help="rough ground: each foothold H (m) or less above or below the last (default 0)",
    )
    p.add_argument(
        "--seed", type=nonnegative_int, default=0, help="seed of the rough ground (default 0)"
    )


def add_model_options(p) -> None:
    """``--model`` (any generated walker) and ``--param NAME=VALUE`` (repeatable)."""
    import generated

    walkers = [n for n in generated.MODEL_NAMES if generated.get(n).is_walker]
    p.add_argument(
        "--model",
        choices=walkers,
        default=generated.default_model(),
        help=f"the walker (default {generated.default_model()})",
    )
    p.add_argument(
        "--param",
        type=param_assignment,
        action="append",
        default=None,
        metavar="NAME=VALUE",
        help="set any parameter of the model (repeatable; see `ilc models`), the slope in "
        "radians too (default: the model's defaults)",
    )


def resolve_walker_slope(args) -> None:
    """``--param slope=RAD`` or ``--slope-deg DEG`` (not both) into ``args.slope_deg``."""
    params = dict(args.param or [])
    if "slope" in params:
        if args.slope_deg is not None:
            raise InputError("give the slope once: --slope-deg DEG or --param slope=RAD")
        slope = params.pop("slope")
        if not -math.pi / 4 < slope < math.pi / 4:
            raise InputError(
                f"--param slope must lie strictly between -pi/4 and pi/4, got {slope:g}"
            )
        args.slope_deg = math.degrees(slope)
        args.param = list(params.items())
    elif args.slope_deg is None:
        args.slope_deg = -3.0
