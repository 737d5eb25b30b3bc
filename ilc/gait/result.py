"""An optimised gait: the reference that walking ILC learns towards, saved and reloaded as JSON.

The step is a sequence of intervals (all phases, in order); the torque is constant on each.
``breakpoints`` (``K + 1``, increasing) are the interval boundaries, ``u`` (``K x n_u``) the
torques, and ``t``/``x`` the knot states: every phase's ``N + 1`` knots, so the time of an
intermediate event appears twice, with the state before and after its impact.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.paths import replace_atomic
from ilc.core.resources import check_file_budget
from ilc.errors import InputError, OutputPathError
from ilc.gait.targets import GaitTargets
from ilc.sim.inputs import PiecewiseConstant

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

FORMAT = "ilc-gait/1"


def is_gait_file(path) -> bool:
    """Whether ``path`` is a JSON gait file of this program (format :data:`FORMAT`)."""
    try:
        with open(path, "rb") as fh:
            data = json.load(fh)
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and data.get("format") == FORMAT


def check_overwritable(path, what: str = "gait file") -> Path:
    """``path`` as a gait file that may be (re)written: absent, empty or a gait file.

    Raises
    ------
    OutputPathError
        For any other file (never overwrite a file this program did not write).
    """
    path = Path(path)
    if path.is_file() and path.stat().st_size and not is_gait_file(path):
        raise OutputPathError(
            f"{what} {path} exists and is not a gait file; move it or choose another name"
        )
    return path


@dataclass
class GaitResult:
    """The outcome of :func:`ilc.gait.optimise_gait` (see the module docstring for arrays).

    Attributes
    ----------
    model, params
        The walker's name and every parameter value.
    targets, cost_name, cost
        What was asked, and the optimal value of the cost.
    converged : bool
        IPOPT reported success and the largest constraint violation is at most 1e-8 (see
        also :attr:`replays`).
    status : str
        IPOPT's return status.
    constraint_violation : float
    period, step_length : float
    x0 : ndarray, shape (n_x,)
        The post-heel-strike start state (periodic).
    t : ndarray, shape (M,)
    x : ndarray, shape (M, n_x)
    breakpoints : ndarray, shape (K + 1,)
    u : ndarray, shape (K, n_u)
    phases : list of str
        The phase of each interval.
    event_times : dict
        Each event's time in the step.
    replay_error : float
        ``max |x_end - x0|`` after the hybrid simulator replays ``u`` from ``x0`` (inf on a
        fall).
    cost_of_transport : float
        Positive mechanical work over ``m g`` times the step length.
    iterations : int
    solve_time_s : float
    """

    model: str
    params: dict[str, float]
    targets: GaitTargets
    cost_name: str
    cost: float
    converged: bool
    status: str
    constraint_violation: float
    period: float
    step_length: float
    x0: np.ndarray
    t: np.ndarray
    x: np.ndarray
    breakpoints: np.ndarray
    u: np.ndarray
    phases: list[str]
    event_times: dict[str, float]
    replay_error: float = math.inf
    cost_of_transport: float = math.nan
    iterations: int = 0
    solve_time_s: float = 0.0
    intervals: int = field(default=0)

    @property
    def replays(self) -> bool:
        """The hybrid simulator walks the gait's step from ``x0`` without falling (a finite
        ``replay_error``). A converged NLP whose gait falls on replay is no usable gait."""
        return math.isfinite(self.replay_error)

    def step_input(self) -> PiecewiseConstant:
        """The torques as a simulator input, held on the optimiser's intervals."""
        return PiecewiseConstant(self.breakpoints, self.u)

    def to_json(self) -> dict:
        """The result as JSON-ready plain data (non-finite numbers as ``None``)."""

        def num(v):
            return None if not math.isfinite(v) else float(v)

        return {
            "format": FORMAT,
            "model": self.model,
            "params": self.params,
            "targets": self.targets.to_json(),
            "cost_name": self.cost_name,
            "cost": float(self.cost),
            "converged": bool(self.converged),
            "status": self.status,
            "constraint_violation": float(self.constraint_violation),
            "period": float(self.period),
            "step_length": float(self.step_length),
            "x0": self.x0.tolist(),
            "t": self.t.tolist(),
            "x": self.x.tolist(),
            "breakpoints": self.breakpoints.tolist(),
            "u": self.u.tolist(),
            "phases": list(self.phases),
            "event_times": dict(self.event_times),
            "replay_error": num(self.replay_error),
            "replays": self.replays,
            "cost_of_transport": num(self.cost_of_transport),
            "iterations": int(self.iterations),
            "solve_time_s": float(self.solve_time_s),
            "intervals": int(self.intervals),
        }

    def save(self, path) -> Path:
        """Write :meth:`to_json` to ``path`` (JSON, replaced atomically); return the path.

        Raises
        ------
        OutputPathError
            If ``path`` is a file that is not a gait file (:func:`check_overwritable`).
        """
        path = check_overwritable(path)
        text = json.dumps(self.to_json(), indent=1) + "\n"
        replace_atomic(path, lambda tmp: Path(tmp).write_text(text), mode=0o644)
        return path

    @classmethod
    def load(cls, path, model: WalkerModel | None = None, params=None) -> GaitResult:
        """Read a saved gait; with ``model``, check it belongs to it: its name, shapes and
        every parameter against ``model.params(**params)`` (default: the model's defaults).

        Raises
        ------
        InputError
            For a file that is not a saved gait, or one of another model or parameters.
        """
        path = Path(path)
        check_file_budget(path, f"the gait file {path}")  # sized before it is read
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"{path}: not a readable gait file ({exc})") from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise InputError(f"{path}: not a gait file (format {FORMAT!r} expected)")
        try:
            out = cls(
                data["model"],
                {k: float(v) for k, v in data["params"].items()},
                GaitTargets(**data["targets"]),
                data["cost_name"],
                float(data["cost"]),
                bool(data["converged"]),
                str(data["status"]),
                float(data["constraint_violation"]),
                float(data["period"]),
                float(data["step_length"]),
                np.asarray(data["x0"], dtype=float),
                np.asarray(data["t"], dtype=float),
                np.asarray(data["x"], dtype=float),
                np.asarray(data["breakpoints"], dtype=float),
                np.asarray(data["u"], dtype=float),
                list(data["phases"]),
                {k: float(v) for k, v in data["event_times"].items()},
                math.inf if data["replay_error"] is None else float(data["replay_error"]),
                math.nan if data["cost_of_transport"] is None else float(data["cost_of_transport"]),
                int(data["iterations"]),
                float(data["solve_time_s"]),
                int(data.get("intervals", 0)),
            )
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as exc:
            raise InputError(f"{path}: malformed gait file ({exc})") from None
        out._validate(path)
        if model is not None:
            out.check(model, params)
        return out

    def _validate(self, path) -> None:
        arrays = {"x0": self.x0, "t": self.t, "x": self.x, "breakpoints": self.breakpoints}
        arrays["u"] = self.u
        for name, value in arrays.items():
            if value.size == 0 or not np.all(np.isfinite(value)):
                raise InputError(f"{path}: {name} must be non-empty and finite")
        if self.x.ndim != 2 or self.x.shape[1] != self.x0.size or len(self.t) != len(self.x):
            raise InputError(f"{path}: t and x must give one state of {self.x0.size} per time")
        if self.u.ndim != 2 or len(self.breakpoints) != len(self.u) + 1:
            raise InputError(f"{path}: u needs one row per interval between breakpoints")
        if self.breakpoints[0] != 0 or np.any(np.diff(self.breakpoints) <= 0):
            raise InputError(f"{path}: breakpoints must start at 0 and increase")
        if len(self.phases) != len(self.u) or not all(isinstance(p, str) for p in self.phases):
            raise InputError(f"{path}: phases must name the phase of every interval")

    def check(self, model: WalkerModel, params=None) -> None:
        """Raise InputError unless this gait is of ``model`` with ``model.params(**params)``
        (default: the model's defaults), parameter by parameter."""
        if model.name != self.model:
            raise InputError(f"the gait is of model {self.model!r}, not {model.name!r}")
        want = model.params(**dict(params or {}))
        if set(self.params) != set(want):
            raise InputError(f"the gait's parameters are not those of model {model.name!r}")
        wrong = [k for k, v in want.items() if not math.isclose(self.params[k], v, rel_tol=1e-12)]
        if wrong:
            raise InputError(
                "the gait was made with other parameters: "
                + ", ".join(f"{k} = {self.params[k]:g} (not {want[k]:g})" for k in wrong)
            )
        phases = {ph["name"] for ph in model.cycle}
        if not set(self.phases) <= phases:
            raise InputError(f"the gait's phases are not those of model {model.name!r}")
        if self.x0.shape != (model.n_x,) or self.u.shape[1:] != (model.n_u,):
            raise InputError(f"the gait's state or input size does not match {model.name!r}")
        if len(self.breakpoints) != len(self.u) + 1:
            raise InputError("the gait's breakpoints and torques do not match")
