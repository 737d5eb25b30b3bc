"""The passive jobs: ``ilc walk``'s walk down a slope and ``ilc fixed-point``'s periodic gait.

Each job validates its arguments (messages name its parameters, ``slope_deg``, so that it
serves Python callers too), computes, and returns a typed result whose ``to_json()`` is the
command's JSON contract; the command module only formats it. The walker, its parameters and
its initial state come from :mod:`ilc.cli.walkers`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.cli.walkers import DEFAULT_MODEL, initial_state, walker, walker_params
from ilc.core.resources import check_budget
from ilc.core.spectra import complex_pairs
from ilc.core.validation import positive_int
from ilc.errors import InputError

if TYPE_CHECKING:
    from ilc.sim.poincare import FixedPoint
    from ilc.sim.steps import WalkResult


@dataclass
class WalkJobResult:
    """A passive walk: the kept steps, the fall if any, and whether it was interrupted."""

    slope_deg: float
    params: dict[str, float]
    x0: list[float]
    walk: WalkResult
    model: str = DEFAULT_MODEL
    #: How the walk was integrated: ``{"method": "rk4", "h": ...}`` or the error-controlled
    #: integrator with its ``rtol``/``atol`` (``ilc walk --rtol``).
    integrator: dict | None = None

    @property
    def fell(self) -> bool:
        """Whether the walker fell."""
        return self.walk.fell

    @property
    def interrupted(self) -> bool:
        """Whether the walk was interrupted."""
        return self.walk.interrupted

    def to_json(self) -> dict:
        """The ``ilc walk --json`` record."""
        return self.summary(list(self.step_records()))

    def summary(self, steps) -> dict:
        """The ``ilc walk --json`` record with ``steps`` as its ``"steps"`` (a list, or an
        iterator that :func:`ilc.core.jsonio.write` streams)."""
        w = self.walk
        return {
            "model": self.model,
            "slope_deg": self.slope_deg,
            "params": self.params,
            "x0": self.x0,
            "steps": steps,
            "steps_completed": w.steps_completed,
            "interrupted": w.interrupted,
            "fell": w.fell,
            "fall_reason": w.fall_reason,
            "fall": None
            if w.fall is None
            else {"step": w.fall.step_index, "time": w.fall.time, "reason": w.fall.reason},
            "integrator": self.integrator,
        }

    def step_records(self) -> Iterator[dict]:
        """The kept steps' JSON records, one at a time (the output need not hold them all)."""
        for s in self.walk.steps:
            yield {
                "index": s.index,
                "post_impact": s.x_post.tolist(),
                "pre_impact": s.x_pre.tolist(),
                "t_impact": s.t_impact,
                "step_length": s.step_length,
                "energy_pre": s.energy_pre,
                "energy_post": s.energy_post,
                "ground_height": s.ground_height,
                "event_times": {e.name: e.time for e in s.events},
                "energy_lost": {e.name: e.energy_lost for e in s.events},
            }


def walk_job(
    slope_deg: float,
    steps: int,
    x0: Sequence[float] | None = None,
    g: float | None = None,
    keep: int | None = None,
    record: bool = False,
    progress: Callable[[int], None] | None = None,
    max_memory: int | None = None,
    model: str = DEFAULT_MODEL,
    params: dict[str, float] | None = None,
    roughness: float = 0.0,
    seed: int = 0,
    rtol: float | None = None,
) -> WalkJobResult:
    """Walk ``model`` passively down ``slope_deg`` for ``steps`` steps.

    ``keep`` keeps only the last steps; ``record`` keeps trajectories (for figures);
    ``params`` sets any other parameter of the model; ``roughness`` (m) and ``seed`` make
    the ground rough (:class:`ilc.sim.terrain.RoughGround`); ``rtol`` integrates with error
    control, the walk in compiled calls of many steps (``record`` then is refused).
    """
    from ilc.sim.hybrid import SimulationOptions, check_state, walk, walk_memory_bytes
    from ilc.sim.terrain import RoughGround

    robot = walker(model)
    full = walker_params(slope_deg, g, robot, params)
    start = initial_state(robot, x0)
    options = SimulationOptions(record_trajectory=record, rtol=rtol)
    x0 = check_state(robot, np.array(start), "x0")
    steps = positive_int(steps, "steps")
    check_budget(
        walk_memory_bytes(
            robot, steps, options, None if keep is None else positive_int(keep, "keep")
        ),
        f"a walk of {steps} steps",
        max_memory,
        hint="keep only the last steps (keep=N, --keep last:N)",
    )
    result = walk(
        robot,
        x0,
        steps,
        params=full,
        options=options,
        progress=progress,
        keep=keep,
        max_memory=max_memory,
        terrain=RoughGround(roughness, seed) if roughness else None,
    )
    if result.fall is not None and result.fall.reason == "non_finite_state":
        # x0 is finite: the dynamics at these parameters are not; the input cannot work.
        given = [f"--param {k}={v:g}" for k, v in sorted((params or {}).items())]
        given += [] if g is None else [f"--g {g:g}"]
        raise InputError(
            f"the walk turns non-finite at {' '.join(given) or 'the default parameters'} "
            f"({result.fall}); use values nearer the defaults"
        )
    integrator = (
        {"method": "rk4", "h": options.h}
        if rtol is None
        else {"method": options.method, "rtol": rtol, "atol": rtol}
    )
    return WalkJobResult(slope_deg, robot.params(**full), start, result, robot.name, integrator)


@dataclass
class FixedPointJobResult:
    """A periodic passive gait: its post-impact state, period, multipliers and its events.

    ``event_times`` and ``energy_lost`` are keyed by event (``knee_strike``, ``heel_strike``,
    in the order they happen): the time of the event within the step (s) and the kinetic
    energy its impact takes (J).
    """

    slope_deg: float
    fixed_point: FixedPoint
    event_times: dict[str, float]
    energy_lost: dict[str, float]
    model: str = DEFAULT_MODEL

    def to_json(self) -> dict:
        """The ``ilc fixed-point --json`` record."""
        fp = self.fixed_point
        return {
            "state": fp.state.tolist(),
            "period": fp.period,
            "step_length": fp.step_length,
            "residual": fp.residual,
            "iterations": fp.iterations,
            "multipliers": complex_pairs(fp.multipliers),
            "spectral_radius": fp.spectral_radius,
            "stable": fp.stable,
            "slope_deg": self.slope_deg,
            "model": self.model,
            "event_times": self.event_times,
            "energy_lost": self.energy_lost,
        }


def fixed_point_job(
    slope_deg: float,
    guess: Sequence[float] | None = None,
    g: float | None = None,
    model: str = DEFAULT_MODEL,
    params: dict[str, float] | None = None,
) -> FixedPointJobResult:
    """The passive gait of a slope by Newton on the step map (residual <= 1e-10)."""
    from ilc.sim.hybrid import simulate_step
    from ilc.sim.poincare import NoGaitError, fixed_point

    robot = walker(model)
    full = walker_params(slope_deg, g, robot, params)
    start = initial_state(robot, guess, "guess")
    try:
        fp = fixed_point(robot, np.array(start), params=full)
    except NoGaitError as exc:
        raise InputError(f"slope {slope_deg:g} deg: {exc}") from None
    step = simulate_step(robot, fp.state, None, full)  # the periodic step itself, once more
    return FixedPointJobResult(
        slope_deg,
        fp,
        {e.name: e.time for e in step.events},
        {e.name: e.energy_lost for e in step.events},
        robot.name,
    )
