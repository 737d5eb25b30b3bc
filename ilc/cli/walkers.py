"""A generated walker from the command line: the walker by name, its parameters (the slope in
degrees) and its initial state, for ``ilc walk``, ``fixed-point`` and ``optimise-gait``.

A walker is named by its model (by default :func:`generated.default_model`, the compass
gait); any of its parameters can be set (``params={"m_h": 12.0}``, ``--param m_h=12``), and
the slope is given in degrees. A walker starts from the ``initial_state`` its declaration
gives (the compass gait: the thesis' ``[0.2, -0.4, -0.8, 2.1]``; the kneed walker: Hsu
Chen's gait), or needs one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import generated
from ilc.errors import InputError

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

DEFAULT_MODEL = generated.default_model()


def walker(name: str = DEFAULT_MODEL):
    """The generated walker ``name``; an InputError for an unknown model or a non-walker."""
    model = generated.get(name)
    if not model.is_walker:
        walkers = [n for n in generated.MODEL_NAMES if generated.get(n).is_walker]
        raise InputError(f"model {name!r} is not a walker; walkers: {', '.join(walkers)}")
    return model


def walker_params(
    slope_deg: float,
    g: float | None = None,
    model: WalkerModel | None = None,
    params: dict[str, float] | None = None,
) -> dict[str, float]:
    """A walker's parameters from a slope in degrees, gravity and overrides, range-checked."""
    model = model or walker()
    if not -45.0 < slope_deg < 45.0:
        raise InputError(f"slope_deg must lie strictly between -45 and 45, got {slope_deg:g}")
    out = dict(params or {})
    if "slope" in out:
        raise InputError("give the slope as slope_deg (--slope-deg), not as the parameter slope")
    out["slope"] = math.radians(slope_deg)
    if g is not None:
        out["g"] = g
    model.param_vector(**out)  # names and ranges, with a clear message
    return out


def initial_state(model: WalkerModel, x0: Sequence[float] | None, what: str = "x0") -> list[float]:
    """``x0`` checked against the model's state, or the model's default initial state."""
    if x0 is None:
        if not model.default_state:
            raise InputError(
                f"model {model.name} has no default initial state; give {what} "
                f"({model.n_x} numbers: {', '.join(model.state_names)})"
            )
        x0 = model.default_state
    if len(x0) != model.n_x:
        raise InputError(
            f"{what} must have {model.n_x} entries ({', '.join(model.state_names)}) "
            f"for model {model.name}, got {len(x0)}"
        )
    return [float(v) for v in x0]
