"""What a simulated step and walk produce: options, falls, sensitivities, steps, walks.

These records are shared by the simulator (:mod:`ilc.sim.hybrid`), the Poincare analysis and
everything that learns from steps; they hold numbers only, no simulation code.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from generated.events import WalkEvent
from ilc.core.validation import positive_finite
from ilc.errors import InputError

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

# The compiled loop's falls (generated.events.WalkEvent), plus the one the simulator adds.
FALL_REASONS = (
    WalkEvent.HIP_TOO_LOW.fall_reason,
    WalkEvent.STANCE_LEG_HORIZONTAL.fall_reason,
    "no_heel_strike",
    WalkEvent.NON_FINITE_STATE.fall_reason,
)


INTEGRATORS = ("dopri5", "dop853")
DOP853_BELOW = 1e-8  # rtol under which the 8th-order pair needs fewer evaluations (measured)


@dataclass(frozen=True)
class SimulationOptions:
    """Numerical settings of the hybrid simulator.

    ``h`` is the largest RK4 step (segments are split evenly, so the actual step is at most
    ``h``); with ``h = 1e-3`` the post-impact states of the compass gait agree with an
    ``rtol = 1e-12`` ``solve_ivp`` reference to about 1e-11 over 20 steps.
    ``min_hip_height`` defaults to half the hip height at the upright equilibrium (so a
    falling walker reports ``hip_too_low`` before ``stance_leg_horizontal``, which then needs
    ``min_hip_height=0``).

    The limits that depend on the robot's size default to its own scales, with ``l`` the
    upright hip height and ``T = sqrt(l / g)``: ``max_step_time = 10 T`` (3.19 s for the
    compass gait; 10 time units for the simplest walker, whose step takes 3.88) and
    ``min_step_length = 1e-3 l``. Give a number to fix either.

    ``rtol`` (with ``atol``, default ``rtol``) asks for error-controlled integration instead
    of the fixed-step RK4: Dormand-Prince 5(4), or 8(5,3) for tight tolerances
    (``integrator``, default by :attr:`method`), events located inside the step, a whole step
    in one compiled call (``generated/_walk_trial.c``). It serves the learning
    trials (:func:`ilc.walker.trials.run_trial`); the default stays the RK4, which every
    chapter-3-6 result and checkpoint was computed with, bit for bit.
    """

    h: float = 1e-3
    chunk_time: float = 1.0
    max_step_time: float | None = None
    min_step_length: float | None = None
    min_hip_height: float | None = None
    event_tol: float = 1e-13
    record_trajectory: bool = False
    measure_work: bool = False
    rtol: float | None = None
    atol: float | None = None
    integrator: str | None = None

    def __post_init__(self):
        for name in ("h", "chunk_time", "max_step_time", "event_tol", "rtol", "atol"):
            v = getattr(self, name)
            if v is None and name in ("max_step_time", "rtol", "atol"):
                continue
            positive_finite(v, f"SimulationOptions.{name}")
        if self.atol is not None and self.rtol is None:
            raise InputError("SimulationOptions.atol needs rtol (error-controlled integration)")
        if self.integrator is not None and self.integrator not in INTEGRATORS:
            raise InputError(
                f"SimulationOptions.integrator must be one of {', '.join(INTEGRATORS)}, "
                f"got {self.integrator!r}"
            )
        if self.integrator is not None and self.rtol is None:
            raise InputError("SimulationOptions.integrator needs rtol (error-controlled)")
        if self.rtol is not None and not 1e-14 <= self.rtol <= 1e-2:
            raise InputError(f"SimulationOptions.rtol must lie in [1e-14, 1e-2], got {self.rtol:g}")
        if self.min_step_length is not None and not self.min_step_length >= 0:
            raise InputError("SimulationOptions.min_step_length must be >= 0")

    @property
    def method(self) -> str | None:
        """The error-controlled integrator (``None`` for the RK4): ``integrator``, or by
        default Dormand-Prince 8(5,3) below ``rtol`` :data:`DOP853_BELOW`, 5(4) above."""
        if self.rtol is None:
            return None
        if self.integrator is not None:
            return self.integrator
        return "dop853" if self.rtol < DOP853_BELOW else "dopri5"

    def limits(self, model: WalkerModel, params: dict) -> tuple[float, float, float]:
        """``(max_step_time, min_step_length, min_hip_height)`` for ``model``: the values
        given, or the defaults from its scales (above).

        Parameters
        ----------
        model : WalkerModel
        params : dict
            Model parameters (``slope`` ...).

        Returns
        -------
        tuple of float
            The step-time limit (s), the heel strike's arming distance (m) and the fall
            height (m).
        """
        height = upright_hip_height(model, params)
        g = model.params(**params).get("g", 9.81)  # every walker here declares g
        max_time = self.max_step_time
        if max_time is None:
            max_time = 10.0 * math.sqrt(height / g)
        min_step = 1e-3 * height if self.min_step_length is None else self.min_step_length
        min_hip = 0.5 * height if self.min_hip_height is None else self.min_hip_height
        return max_time, min_step, min_hip


#: The default options (frozen): the default argument of every simulation function.
DEFAULT_OPTIONS = SimulationOptions()


@dataclass
class Fall:
    """Where, when and why a walker fell.

    Attributes
    ----------
    step_index : int
        The step in which it fell (0-based within the walk).
    time : float
        Seconds since the start of that step.
    reason : str
        One of :data:`FALL_REASONS`.
    state : ndarray, shape (n_x,)
        The state at the fall.
    """

    step_index: int
    time: float
    reason: str
    state: np.ndarray

    def __str__(self) -> str:
        return f"fell in step {self.step_index} at t = {self.time:.4f} s: {self.reason}"


@dataclass
class StepSensitivity:
    """Derivatives of the step outcome, with the event-time correction (saltation).

    ``post_x0 = d x_post / d x_start``; ``post_u[j] = d x_post / d u_j`` for each input sample
    ``j`` (for a constant input, one entry); ``time_x0``, ``time_u[j]``: derivatives of the
    impact time. ``pre_*`` are the same for the pre-impact state. ``sample_x0[k]`` and
    ``sample_u[k][j]`` are ``d x((k+1) Ts) / d x_start`` and ``d x((k+1) Ts) / d u_j`` at the
    end of every input sample completed before the heel strike (sampled inputs: the measured
    sample states of a learning trial). ``local_x[k]``, ``local_u[k]`` are sample ``k``'s own
    map from its start state and its input (with its feedback folded in) to its end state;
    the last one's end is the post-impact state (the heel strike with its event-time term).
    """

    post_x0: np.ndarray
    post_u: list[np.ndarray]
    pre_x0: np.ndarray
    pre_u: list[np.ndarray]
    time_x0: np.ndarray
    time_u: list[np.ndarray]
    sample_x0: list[np.ndarray] = field(default_factory=list)
    sample_u: list[list[np.ndarray]] = field(default_factory=list)
    local_x: list[np.ndarray] = field(default_factory=list)
    local_u: list[np.ndarray] = field(default_factory=list)


@dataclass
class EventRecord:
    """One event of a step (a knee strike, the heel strike): when, and the states around it.

    ``time`` is seconds since the start of the step; energies are in joules, the potential
    about the stance foot of the step (the configuration does not change at an impact).
    ``sensitivity`` is set on the heel strike of a step simulated with sensitivities.
    """

    name: str
    time: float
    x_pre: np.ndarray
    x_post: np.ndarray
    kinetic_pre: float
    kinetic_post: float
    potential: float
    sensitivity: StepSensitivity | None = None

    @property
    def energy_lost(self) -> float:
        """Kinetic energy lost at the event (J)."""
        return self.kinetic_pre - self.kinetic_post

    @classmethod
    def of(
        cls,
        model: WalkerModel,
        name: str,
        time: float,
        x_pre: np.ndarray,
        x_post: np.ndarray,
        params: dict,
    ) -> EventRecord:
        """The record of an event, its energies from ``model.energy``.

        Parameters
        ----------
        model : WalkerModel
        name : str
            The event's name (``"heel_strike"``, ``"knee_strike"`` ...).
        time : float
            Seconds since the start of the step.
        x_pre, x_post : ndarray, shape (n_x,)
            The states just before and just after the event.
        params : dict
            Model parameters.

        Returns
        -------
        EventRecord
        """
        ke_pre, pe = model.energy(x_pre, **params)
        ke_post, _ = model.energy(x_post, **params)
        return cls(name, float(time), x_pre, x_post, float(ke_pre), float(ke_post), float(pe))


@dataclass
class Step:
    """One completed step. Energies are in joules; ``potential`` is taken about the old
    stance foot, so ``kinetic_pre + potential`` and ``kinetic_post + potential`` are the energy
    just before and just after the impact (the configuration does not change at impact)."""

    index: int
    x_start: np.ndarray
    x_pre: np.ndarray
    x_post: np.ndarray
    t_impact: float
    step_length: float
    kinetic_pre: float
    kinetic_post: float
    potential: float
    inputs: np.ndarray
    sample_time: float | None = None
    t: np.ndarray | None = None
    x: np.ndarray | None = None
    sensitivity: StepSensitivity | None = None
    #: Every event of the step in order, the heel strike last (one-phase walkers: only it).
    events: tuple[EventRecord, ...] = ()
    #: Height of the foothold it landed on above its stance foot's ground line (m).
    ground_height: float = 0.0
    #: Positive work of the inputs over the step (J), with ``SimulationOptions.measure_work``
    #: (:mod:`ilc.sim.energy`; an impulse at the start of the step is not counted).
    positive_work: float | None = None
    #: Net work of the inputs over the step (J), likewise.
    net_work: float | None = None

    @classmethod
    def from_heel(
        cls,
        index: int,
        x_start: np.ndarray,
        events: Sequence[EventRecord],
        step_length: float,
        inputs: np.ndarray,
        sample_time: float | None = None,
        *,
        ground_height: float = 0.0,
        positive_work: float | None = None,
        net_work: float | None = None,
        t: np.ndarray | None = None,
        x: np.ndarray | None = None,
    ) -> Step:
        """The step whose events are ``events``, the last one its heel strike: the heel
        strike's states, time, energies and sensitivity become the step's own fields.

        Parameters
        ----------
        index, step_length, sample_time, ground_height, positive_work, net_work
            The step's fields of these names (the work ``None`` when not measured).
        x_start : ndarray, shape (n_x,)
            The state at the start of the step (before an impulse).
        events : sequence of EventRecord
            Every event of the step in order, the heel strike last.
        inputs : ndarray, shape (K, n_u)
            The input samples (or segments) used.
        t : ndarray, shape (N,), optional
        x : ndarray, shape (N, n_x), optional
            The recorded trajectory (``SimulationOptions.record_trajectory``).

        Returns
        -------
        Step
        """
        heel = events[-1]
        return cls(
            index,
            x_start,
            heel.x_pre,
            heel.x_post,
            heel.time,
            step_length,
            heel.kinetic_pre,
            heel.kinetic_post,
            heel.potential,
            inputs,
            sample_time,
            t,
            x,
            heel.sensitivity,
            tuple(events),
            float(ground_height),
            positive_work,
            net_work,
        )

    @property
    def energy_pre(self) -> float:
        """The energy just before the impact (J)."""
        return self.kinetic_pre + self.potential

    @property
    def energy_post(self) -> float:
        """The energy just after the impact (J)."""
        return self.kinetic_post + self.potential


@dataclass
class WalkResult:
    """The steps of a walk (all, or the last ``keep``), its fall and whether it was cut short.

    ``steps_completed`` counts every completed step, also those not kept; ``interrupted``
    is true when a ``KeyboardInterrupt`` (SIGINT, or SIGTERM turned into one by the command
    line) ended the walk early: the steps up to then are kept.
    """

    steps: list[Step] = field(default_factory=list)
    fall: Fall | None = None
    steps_completed: int = 0
    interrupted: bool = False

    @property
    def fell(self) -> bool:
        """Whether the walk ended in a fall."""
        return self.fall is not None

    @property
    def fall_reason(self) -> str | None:
        """The fall's reason (:data:`FALL_REASONS`), ``None`` without a fall."""
        return None if self.fall is None else self.fall.reason

    def post_impact_states(self) -> np.ndarray:
        """The kept steps' post-impact states, shape ``(S, n_x)``."""
        return np.array([s.x_post for s in self.steps])


def upright_hip_height(model: WalkerModel, params: dict) -> float:
    """Hip height above the ground line with the stance leg vertical in the world (m)."""
    q = np.zeros(model.n_q)
    q[0] = -params.get("slope", 0.0)
    return float(model.hip_position(q, **params)[1])
