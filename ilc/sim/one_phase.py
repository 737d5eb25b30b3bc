"""One step of a walker with one phase (the compass gait, the five-link walker) on the RK4 grid.

The swing phase is integrated in segments by the generated RK4 walking loop
(``walk_segment``: one compiled call per input sample, or per ``chunk_time`` when the input
is constant), which stops at the first event; the heel strike is located inside the last RK4
interval by Newton on its length and the impact map applied (:mod:`ilc.sim.hybrid` tells the
rules). Sensitivities, work and the recorded trajectory are gathered segment by segment.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from generated.events import WalkEvent
from ilc.errors import WalkerFell
from ilc.sim.energy import PositiveWork
from ilc.sim.multiphase import locate_event
from ilc.sim.sampling import (
    TrajectoryRecorder,
    apply_impulse,
    input_sample,
    sample_key,
    segment_grid,
)
from ilc.sim.sensitivity import SampleChain
from ilc.sim.steps import EventRecord, Fall, SimulationOptions, Step, StepSensitivity

if TYPE_CHECKING:
    from generated.protocol import WalkerModel
    from ilc.sim.inputs import StepInput


def one_phase_step(
    model: WalkerModel,
    x_start: np.ndarray,
    step_input: StepInput,
    params: dict,
    options: SimulationOptions,
    limits: tuple[float, float, float],
    step_index: int,
    sensitivities: bool,
    ground_height: float = 0.0,
) -> Step:
    """:func:`ilc.sim.hybrid.simulate_step` for a walker with one phase.

    Parameters
    ----------
    model, step_input, params, options, step_index, sensitivities, ground_height
        As for :func:`~ilc.sim.hybrid.simulate_step` (``step_input`` not ``None``).
    x_start : ndarray, shape (n_x,)
        The checked start state.
    limits : tuple of float
        ``options.limits(model, params)``.

    Returns
    -------
    Step
    """
    chain = SampleChain(model.n_x, model.n_u) if sensitivities else None
    work = PositiveWork(model, params) if options.measure_work else None
    x = apply_impulse(model, x_start, step_input, params, chain)
    swing = _Swing(model, x, params, options, limits, step_index, ground_height, chain, work)
    heel, step_length = swing.heel_strike(*swing.until_heel_strike(step_input))
    rec_t, rec_x = swing.rec.result()
    return Step.from_heel(
        step_index,
        x_start,
        [heel],
        step_length,
        np.array(swing.inputs),
        step_input.sample_time,
        ground_height=ground_height,
        positive_work=None if work is None else work.positive,
        net_work=None if work is None else work.net,
        t=rec_t,
        x=rec_x,
    )


class _Swing:
    """The swing phase of a one-phase walker's step on the RK4 grid: segment after segment
    (one per input sample, or per ``chunk_time``) until the one with the heel strike, which
    :meth:`heel_strike` locates and applies."""

    def __init__(
        self,
        model: WalkerModel,
        x: np.ndarray,
        params: dict,
        options: SimulationOptions,
        limits: tuple[float, float, float],
        step_index: int,
        ground_height: float,
        chain: SampleChain | None,
        work: PositiveWork | None,
    ):
        self.model, self.params, self.options = model, params, options
        self.max_time, self.min_step, self.hip_min = limits
        self.step_index, self.ground_height = step_index, ground_height
        self.chain, self.work = chain, work
        self.t, self.x = 0.0, x
        self.inputs: list[np.ndarray] = []
        self.rec = TrajectoryRecorder(options.record_trajectory, x)

    def fall(self, reason: str, time: float, state: np.ndarray):
        """Raise the :class:`WalkerFell` of a fall in this step."""
        raise WalkerFell(Fall(self.step_index, float(time), reason, np.asarray(state, dtype=float)))

    def until_heel_strike(self, step_input: StepInput) -> tuple:
        """Integrate whole segments until the heel strike's: that segment's ``(traj, mon, u,
        hh, sample_id, du_dx)``, ``self.t`` and ``self.x`` its start."""
        options, chain = self.options, self.chain
        breaks = getattr(step_input, "breakpoints", None)
        sample_time = step_input.sample_time
        seg_t = sample_time if sample_time is not None else options.chunk_time
        n_seg, hh = segment_grid(seg_t, options.h)
        k = 0
        while True:
            u, du_dx = input_sample(self.model, step_input, k, self.t, self.x, chain is not None)
            self.inputs.append(u)
            sample_id = sample_key(step_input, sample_time, k)
            if breaks is not None:  # samples of their own lengths (PiecewiseConstant)
                seg_t = step_input.sample_end(k, options.chunk_time) - self.t
                n_seg, hh = segment_grid(seg_t, options.h)
            traj, mon, event = self.model.walk_segment(
                self.x,
                u,
                hh,
                n_seg,
                self.min_step,
                self.hip_min,
                ground_height=self.ground_height,
                **self.params,
            )
            if event == WalkEvent.HEEL_STRIKE:
                return traj, mon, u, hh, sample_id, du_dx
            if event != WalkEvent.NONE:
                self.fall(WalkEvent(event).fall_reason, self.t + (len(traj) - 1) * hh, traj[-1])
            self._whole_segment(traj, u, hh, n_seg, sample_id, du_dx)
            self.t += seg_t
            self.x = traj[-1]
            k += 1
            if self.t >= self.max_time - 1e-12:
                self.fall("no_heel_strike", self.t, self.x)

    def _whole_segment(self, traj, u, hh, n_seg, sample_id, du_dx) -> None:
        """A segment without an event: its sensitivities, work and record."""
        if self.chain is not None:
            _, phi_seg, gam_seg = self.model.rollout_sens(self.x, u, hh, n_seg, **self.params)
            self.chain.flow(phi_seg, gam_seg)
            self.chain.end_sample(sample_id, du_dx)
        if self.work is not None:
            self.work.add(traj, u, hh)
        self.rec.segment(self.t, hh, traj, n_seg)

    def heel_strike(self, traj, mon, u, hh, sample_id, du_dx) -> tuple[EventRecord, float]:
        """The heel strike inside ``(traj[-2], traj[-1]]``, located by Newton on the length
        ``s`` of the last RK4 step: its record (sensitivity included) and the step length."""
        model, params = self.model, self.params
        i = len(traj) - 2
        x_i = traj[i]
        heel = model.cycle[0]["events"][0]  # one phase, one event: the heel strike
        s = locate_event(
            model,
            heel,
            x_i,
            u,
            hh,
            mon[i, 0],
            mon[i + 1, 0],
            params,
            self.options.event_tol,
            self.ground_height,
        )
        x_pre = model.rk4_step(x_i, u, s, **params)
        if self.work is not None:
            self.work.add(traj[: i + 1], u, hh)
            self.work.add_interval(x_i, x_pre, u, s)
        t_imp = self.t + i * hh + s
        x_post = model.impact(x_pre, **params)
        record = EventRecord.of(model, "heel_strike", t_imp, x_pre, x_post, params)
        step_length = float(model.swing_foot(x_pre[: model.n_q], **params)[0])
        self.rec.segment(self.t, hh, traj, i)
        self.rec.point(t_imp, x_pre)
        if self.chain is not None:
            record.sensitivity = self._sensitivity(x_i, x_pre, u, hh, i, s, sample_id, du_dx)
        return record, step_length

    def _sensitivity(self, x_i, x_pre, u, hh, i, s, sample_id, du_dx) -> StepSensitivity:
        """The chain through the heel strike's segment, and the step's sensitivities."""
        model, params, chain = self.model, self.params, self.chain
        if i > 0:
            chain.flow(*model.rollout_sens(self.x, u, hh, i, **params)[1:])
        chain.flow(*model.rk4_step_sens(x_i, u, s, **params)[1:])
        chain.end_sample(sample_id, du_dx)
        return chain.heel_strike(
            model.impact_jac(x_pre, **params),
            model.dynamics(x_pre, u, **params),
            model.guard_jac(x_pre, **params),
        )
