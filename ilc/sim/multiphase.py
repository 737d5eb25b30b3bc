"""One step of a walker with several phases (a kneed walker: knee free, knee strike, straight).

A step starts in the phase that follows the heel strike and runs phase after phase until the
heel strike. Each phase is integrated by the compiled loop ``walk_phase`` (one call per input
sample, or per ``chunk_time`` for a constant input), which stops at the first armed event or
fall. The event is located inside the last RK4 interval by Newton on the step length, its
reset (impact, relabelling) applied, and the *same* input sample goes on in the next phase
for the rest of the sample. The heel strike ends the step.

Sensitivities are chained per sample through every phase and every intermediate event
(:class:`ilc.sim.sensitivity.SampleChain`, the saltation matrices).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from generated.events import WalkEvent
from ilc.errors import InputError, WalkerFell
from ilc.sim.energy import PositiveWork
from ilc.sim.sampling import (
    TrajectoryRecorder,
    apply_impulse,
    input_sample,
    sample_key,
    segment_grid,
)
from ilc.sim.sensitivity import SampleChain
from ilc.sim.steps import EventRecord, Fall, SimulationOptions, Step

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.sim.inputs import StepInput

HEEL_STRIKE = "heel_strike"


def first_phase(model: WalkerModel) -> str:
    """The name of the phase that follows the heel strike: where every step starts."""
    for phase in model.cycle:
        for event in phase["events"]:
            if event["name"] == HEEL_STRIKE:
                return event["next_phase"]
    raise InputError(f"model {model.name!r} has no heel_strike event")


def _fn(model: WalkerModel, event: dict, key: str):
    """The generated function ``key`` (``impact``, ``guard_jac`` ...) of a declared event."""
    return getattr(model, event["functions"][key])


def locate_event(
    model: WalkerModel,
    event: dict,
    x_i: np.ndarray,
    u: np.ndarray,
    hh: float,
    s_lo: float,
    s_hi: float,
    params: dict,
    tol: float,
    offset: float = 0.0,
) -> float:
    """Root in ``(0, hh]`` of the signed guard, less ``offset``, after an RK4 step of length
    ``s`` from ``x_i``.

    ``s_lo > offset >= s_hi`` are the signed guard at both ends (``offset``: the next
    foothold's height for a heel strike on rough ground). Newton, safeguarded by bisection.

    Parameters
    ----------
    model : WalkerModel
    event : dict
        The event's declaration (``model.cycle``): its ``direction`` and ``rk4_guard``.
    x_i : ndarray, shape (n_x,)
        The state at the start of the RK4 interval.
    u : ndarray, shape (n_u,)
        The input held over it.
    hh : float
        The interval's length (s).
    s_lo, s_hi : float
        The signed guard at its ends.
    params : dict
        Model parameters.
    tol : float
        The root's tolerance (s).
    offset : float
        The guard's level.

    Returns
    -------
    float
        The RK4 step length ``s`` from ``x_i`` to the event.
    """
    sign = -float(event["direction"])
    rk4_guard = _fn(model, event, "rk4_guard")
    lo, hi = 0.0, hh
    s_lo, s_hi = s_lo - offset, s_hi - offset
    s = hh * s_lo / (s_lo - s_hi)
    for _ in range(60):
        val, slope = rk4_guard(x_i, u, s, **params)
        val, slope = sign * float(val) - offset, sign * float(slope)
        if val > 0:
            lo = s
        else:
            hi = s
        if val == 0.0:
            return s
        s_new = s - val / slope if slope != 0 else math.inf
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) < tol or hi - lo < tol:
            return min(s_new, hh)
        s = s_new
    return s


class _PhaseRun:
    """One step's phases while they run: the time, state, phase and its arming flags, and the
    events, input samples and trajectory so far (the loop is :func:`simulate_phases`)."""

    def __init__(
        self,
        model: WalkerModel,
        x: np.ndarray,
        params: dict,
        options: SimulationOptions,
        step_index: int,
        chain: SampleChain | None,
        ground_height: float,
        work: PositiveWork | None,
    ):
        self.model, self.params, self.options = model, params, options
        self.step_index, self.chain, self.work = step_index, chain, work
        self.ground_height = ground_height
        self.max_time, self.min_step, self.hip_min = options.limits(model, params)
        self.t, self.x = 0.0, x
        self.events: list[EventRecord] = []
        self.inputs: list[np.ndarray] = []
        self.rec = TrajectoryRecorder(options.record_trajectory, x)
        self.enter(model.phase(first_phase(model)))

    def enter(self, phase: dict) -> None:
        """Start ``phase``: none of its events armed yet."""
        self.phase = phase
        self.armed = np.zeros(len(phase["events"]), dtype=bool)
        heel = [e["name"] == HEEL_STRIKE for e in phase["events"]]
        self.arm_min = [self.min_step if h else 0.0 for h in heel]
        self.offsets = [self.ground_height if h else 0.0 for h in heel]

    def fall(self, reason: str, time: float, state: np.ndarray):
        """Raise the :class:`WalkerFell` of a fall in this step."""
        raise WalkerFell(Fall(self.step_index, float(time), reason, np.asarray(state, dtype=float)))

    def run_sample(self, u: np.ndarray, t_end: float, sample_id: int, du_dx) -> bool:
        """The phases under the input ``u`` until ``t_end`` (the end of its sample), every
        intermediate event's reset applied; true when the heel strike ended the step."""
        while True:
            n_seg, hh = segment_grid(t_end - self.t, self.options.h)
            traj, mon, code, fired, self.armed = self.model.walk_phase(
                self.phase["name"],
                self.x,
                u,
                hh,
                n_seg,
                self.arm_min,
                self.armed,
                self.hip_min,
                offsets=self.offsets,
                **self.params,
            )
            if code == WalkEvent.NONE:
                self._advance(traj, u, hh, n_seg, t_end)
                return False
            if code != WalkEvent.PHASE_EVENT:
                self.fall(WalkEvent(code).fall_reason, self.t + (len(traj) - 1) * hh, traj[-1])
            event, x_pre, x_post, t_event, salt = self._to_event(traj, mon, fired, u, hh)
            if event["name"] == HEEL_STRIKE:
                self._heel_strike(event, x_pre, sample_id, du_dx, salt)
                return True
            self._reset(event, x_pre, x_post, u, t_event, salt)
            if t_end - self.t <= 1e-12:
                self.t = t_end
                return False

    def _advance(self, traj, u, hh, n_seg, t_end) -> None:
        """No event in this sample's rest of the phase: take the whole segment."""
        if self.work is not None:
            self.work.add(traj, u, hh)
        if self.chain is not None:
            sens = self.model.rollout_sens(
                self.x, u, hh, n_seg, phase=self.phase["name"], **self.params
            )
            self.chain.flow(*sens[1:])
        self.rec.segment(self.t, hh, traj, n_seg)
        self.t, self.x = t_end, traj[-1]

    def _first_hit(self, traj, mon, fired, u, hh) -> tuple[float, int]:
        """``(s, j)``: the earliest of the events that fired in the last RK4 interval, ``s``
        into it."""
        i = len(traj) - 2
        hits = []
        for j in fired:
            ev = self.phase["events"][j]
            s_lo, s_hi = mon[i, 1 + 2 * j], mon[i + 1, 1 + 2 * j]
            at = locate_event(
                self.model,
                ev,
                traj[i],
                u,
                hh,
                s_lo,
                s_hi,
                self.params,
                self.options.event_tol,
                self.offsets[j],
            )
            hits.append((at, j))
        return min(hits)

    def _to_event(self, traj, mon, fired, u, hh):
        """Integrate up to the first event of the last interval and record it: ``(event,
        x_pre, x_post, t_event, salt)``, ``salt`` the vector field and guard gradient before
        it (for the sensitivities; ``None`` without them)."""
        model, params, phase, chain = self.model, self.params, self.phase, self.chain
        i = len(traj) - 2
        s, j = self._first_hit(traj, mon, fired, u, hh)
        event = phase["events"][j]
        x_pre = getattr(model, phase["rk4_step"])(traj[i], u, s, **params)
        if self.work is not None:
            self.work.add(traj[: i + 1], u, hh)
            self.work.add_interval(traj[i], x_pre, u, s)
        x_post = _fn(model, event, "impact")(x_pre, **params)
        t_event = self.t + i * hh + s
        salt = None
        if chain is not None:
            if i > 0:
                chain.flow(*model.rollout_sens(self.x, u, hh, i, phase=phase["name"], **params)[1:])
            _, phi_s, gam_s = getattr(model, phase["rk4_step_sens"])(traj[i], u, s, **params)
            chain.flow(phi_s, gam_s)
            f_minus = getattr(model, phase["dynamics"])(x_pre, u, **params)
            salt = (f_minus, _fn(model, event, "guard_jac")(x_pre, **params))
        self.rec.segment(self.t, hh, traj, i)
        self.rec.point(t_event, x_pre)
        self.events.append(EventRecord.of(model, event["name"], t_event, x_pre, x_post, params))
        return event, x_pre, x_post, t_event, salt

    def _heel_strike(self, event, x_pre, sample_id, du_dx, salt) -> None:
        """The heel strike ends the step: its sensitivity, with them."""
        if self.chain is not None:
            self.chain.end_sample(sample_id, du_dx)
            d_impact = _fn(self.model, event, "impact_jac")(x_pre, **self.params)
            self.events[-1].sensitivity = self.chain.heel_strike(d_impact, *salt)

    def _reset(self, event, x_pre, x_post, u, t_event, salt) -> None:
        """An intermediate event: on in its next phase from the reset state."""
        self.enter(self.model.phase(event["next_phase"]))
        if self.chain is not None:
            f_plus = getattr(self.model, self.phase["dynamics"])(x_post, u, **self.params)
            d_reset = _fn(self.model, event, "impact_jac")(x_pre, **self.params)
            f_minus, dg = salt
            self.chain.event(d_reset, f_minus, f_plus, dg)
        self.rec.point(t_event, x_post)
        self.t, self.x = t_event, x_post


def simulate_phases(
    model: WalkerModel,
    x: np.ndarray,
    step_input: StepInput,
    params: dict,
    options: SimulationOptions,
    step_index: int,
    chain: SampleChain | None,
    sample_time: float | None,
    ground_height: float = 0.0,
    work: PositiveWork | None = None,
) -> tuple[list[EventRecord], list[np.ndarray], tuple[np.ndarray | None, np.ndarray | None]]:
    """The phases of one step from the post-impulse state ``x``, sample after sample.

    Parameters
    ----------
    model : WalkerModel
        A walker with several phases.
    x : ndarray, shape (n_x,)
        The state after the step's impulse.
    step_input : StepInput
    params : dict
        Model parameters.
    options : SimulationOptions
    step_index : int
        For a :class:`~ilc.sim.steps.Fall`.
    chain : SampleChain or None
        The sensitivities, pushed sample by sample.
    sample_time : float or None
        The input's sample time (``None``: one input per ``options.chunk_time``).
    ground_height : float
        The next foothold's height (m).
    work : PositiveWork, optional
        Accumulates the inputs' work.

    Returns
    -------
    events : list of EventRecord
        Every event, the heel strike last (with a chain its sensitivity is in
        ``events[-1].sensitivity``).
    inputs : list of ndarray, shape (n_u,)
        The input samples used.
    (t, x_rec) : ndarray, shape (N,), and ndarray, shape (N, n_x)
        The recorded trajectory, ``(None, None)`` unless ``options.record_trajectory``.

    Raises
    ------
    WalkerFell
        On a fall.
    """
    run = _PhaseRun(model, x, params, options, step_index, chain, ground_height, work)
    breaks = getattr(step_input, "breakpoints", None)
    seg_t = sample_time if sample_time is not None else options.chunk_time
    k = 0
    while True:
        u, du_dx = input_sample(model, step_input, k, run.t, run.x, chain is not None)
        run.inputs.append(u)
        sample_id = sample_key(step_input, sample_time, k)
        t_end = run.t + seg_t if breaks is None else step_input.sample_end(k, options.chunk_time)
        if run.run_sample(u, t_end, sample_id, du_dx):
            return run.events, run.inputs, run.rec.result()
        if chain is not None:
            chain.end_sample(sample_id, du_dx)
        k += 1
        if run.t >= run.max_time - 1e-12:
            run.fall("no_heel_strike", run.t, run.x)


def multi_phase_step(
    model: WalkerModel,
    x_start: np.ndarray,
    step_input: StepInput,
    params: dict,
    options: SimulationOptions,
    step_index: int,
    sensitivities: bool,
    ground_height: float = 0.0,
) -> Step:
    """:func:`ilc.sim.hybrid.simulate_step` for a walker with several phases: its
    :class:`~ilc.sim.steps.Step`, the heel strike's values in the step's own fields.

    Parameters
    ----------
    model, x_start, step_input, params, options, step_index, sensitivities, ground_height
        As for :func:`~ilc.sim.hybrid.simulate_step` (``x_start`` checked, shape ``(n_x,)``;
        ``step_input`` not ``None``).

    Returns
    -------
    Step
    """
    chain = SampleChain(model.n_x, model.n_u) if sensitivities else None
    work = PositiveWork(model, params) if options.measure_work else None
    x = apply_impulse(model, x_start, step_input, params, chain)
    events, inputs, (rec_t, rec_x) = simulate_phases(
        model,
        x,
        step_input,
        params,
        options,
        step_index,
        chain,
        step_input.sample_time,
        ground_height,
        work,
    )
    step_len = float(model.swing_foot(events[-1].x_pre[: model.n_q], **params)[0])
    return Step.from_heel(
        step_index,
        x_start,
        events,
        step_len,
        np.array(inputs),
        step_input.sample_time,
        ground_height=ground_height,
        positive_work=None if work is None else work.positive,
        net_work=None if work is None else work.net,
        t=rec_t,
        x=rec_x,
    )
