"""One step of a walker with several phases (a kneed walker: knee free, knee strike, straight).

A step starts in the phase that follows the heel strike and runs phase after phase until the
heel strike. Each phase is integrated by the compiled loop ``walk_phase`` (one call per input
sample, or per ``chunk_time`` for a constant input), which stops at the first armed event or
fall. The event is located inside the last RK4 interval by Newton on the step length, its
reset (impact, relabelling) applied, and the *same* input sample goes on in the next phase
for the rest of the sample. The heel strike ends the step.

Sensitivities are chained per sample: within a sample, ``dx/d(x_sample_start, u)`` runs
through every phase and every intermediate event with the saltation matrix

    S = DR (I + f- tau_x) - f+ tau_x,    tau_x = -dg / (dg . f-),

(``DR`` the reset's Jacobian, ``f-``/``f+`` the vector fields before and after, ``g`` the
guard), so perturbations stay referred to the nominal times at which the input samples
switch. The heel strike ends the section, as for one-phase walkers (:mod:`ilc.sim.hybrid`).
"""

from __future__ import annotations

import math
from typing import List

import numpy as np

from generated.events import WalkEvent
from ilc.core.validation import finite_vector
from ilc.errors import InputError, WalkerFell
from ilc.sim.energy import PositiveWork
from ilc.sim.steps import EventRecord, Fall, Step, StepSensitivity

HEEL_STRIKE = "heel_strike"


def first_phase(model) -> str:
    """The phase that follows the heel strike: where every step starts."""
    for phase in model.cycle:
        for event in phase["events"]:
            if event["name"] == HEEL_STRIKE:
                return event["next_phase"]
    raise InputError(f"model {model.name!r} has no heel_strike event")


def _fn(model, event, key):
    return getattr(model, event["functions"][key])


def locate_event(model, event, x_i, u, hh, s_lo, s_hi, params, tol, offset=0.0) -> float:
    """Root in ``(0, hh]`` of the signed guard, less ``offset``, after an RK4 step of length
    ``s`` from ``x_i``.

    ``s_lo > offset >= s_hi`` are the signed guard at both ends (``offset``: the next
    foothold's height for a heel strike on rough ground). Newton, safeguarded by bisection.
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


class SampleChain:
    """``dx/dx_start`` and ``dx/du_j`` over a step, pushed one input sample at a time, plus the
    local ``(Phi, Gamma) = dx/d(x_sample_start, u)`` of the sample in progress."""

    def __init__(self, nx, nu):
        self.phi = np.eye(nx)
        self.gam = {}
        self.nx, self.nu = nx, nu
        self.boundaries = []  # (phi, {j: gam_j}) at the end of every completed sample
        self.local = []  # (A_k, B_k): each sample's own map from its start state and input
        self.start_sample()

    def start_sample(self):
        self.loc_phi, self.loc_gam = np.eye(self.nx), np.zeros((self.nx, self.nu))

    def flow(self, phi_seg, gam_seg):
        self.loc_phi = phi_seg @ self.loc_phi
        self.loc_gam = phi_seg @ self.loc_gam + gam_seg

    def event(self, d_reset, f_minus, f_plus, dg):
        """Apply the saltation matrix of an intermediate event (see the module docstring)."""
        rate = float(dg @ f_minus)
        if abs(rate) < 1e-12:
            raise InputError("an event is tangential to its guard: sensitivities undefined")
        tau_x, tau_u = -(dg @ self.loc_phi) / rate, -(dg @ self.loc_gam) / rate
        self.loc_phi = d_reset @ (self.loc_phi + np.outer(f_minus, tau_x)) - np.outer(f_plus, tau_x)
        self.loc_gam = d_reset @ (self.loc_gam + np.outer(f_minus, tau_u)) - np.outer(f_plus, tau_u)

    def end_sample(self, sample_id, du_dx):
        phi, gam = self.loc_phi, self.loc_gam
        if du_dx is not None:  # u = law(x_sample_start)
            phi = phi + gam @ np.asarray(du_dx, dtype=float)
        self.phi = phi @ self.phi
        for j in self.gam:
            self.gam[j] = phi @ self.gam[j]
        self.gam[sample_id] = self.gam.get(sample_id, 0) + gam
        self.boundaries.append((self.phi, dict(self.gam)))  # chained products: never mutated
        self.local.append((phi, gam))
        self.start_sample()

    def heel_strike(self, d_impact, f_minus, dg) -> StepSensitivity:
        rate = float(dg @ f_minus)
        if abs(rate) < 1e-12:
            raise InputError(
                "heel strike is tangential to the ground (guard rate ~ 0): sensitivities undefined"
            )
        keys = sorted(self.gam)
        time_x0 = -(dg @ self.phi) / rate
        pre_x0 = self.phi + np.outer(f_minus, time_x0)
        time_u = [-(dg @ self.gam[j]) / rate for j in keys]
        pre_u = [self.gam[j] + np.outer(f_minus, tu) for j, tu in zip(keys, time_u)]
        # The last sample's own map runs to the post-impact state (with its event-time term).
        a_last, b_last = self.local[-1]
        tau_a, tau_b = -(dg @ a_last) / rate, -(dg @ b_last) / rate
        self.local[-1] = (
            d_impact @ (a_last + np.outer(f_minus, tau_a)),
            d_impact @ (b_last + np.outer(f_minus, tau_b)),
        )
        # The last boundary is the heel strike's own (partial) sample, not a sample instant.
        samples = [
            (phi, [g.get(j, np.zeros((self.nx, self.nu))) for j in keys])
            for phi, g in self.boundaries[:-1]
        ]
        return StepSensitivity(
            d_impact @ pre_x0,
            [d_impact @ p for p in pre_u],
            pre_x0,
            pre_u,
            time_x0,
            time_u,
            [phi for phi, _ in samples],
            [g for _, g in samples],
            [a for a, _ in self.local],
            [b for _, b in self.local],
        )


def simulate_phases(
    model,
    x,
    step_input,
    params,
    options,
    step_index,
    chain,
    sample_time,
    ground_height=0.0,
    work=None,
):
    """The phases of one step from the post-impulse state ``x``.

    Returns ``(events, inputs, t, x_rec)``: the :class:`EventRecord` of every event (the last
    is the heel strike), the input samples used, and the recorded times and states (``None``
    unless ``options.record_trajectory``). With a :class:`SampleChain`, its heel-strike
    sensitivity is in ``events[-1].sensitivity``.
    """
    max_time, min_step, hip_min = options.limits(model, params)
    seg_t = sample_time if sample_time is not None else options.chunk_time
    phase = model.phase(first_phase(model))
    armed = np.zeros(len(phase["events"]), dtype=bool)
    t, k = 0.0, 0
    events: List[EventRecord] = []
    inputs: List[np.ndarray] = []
    ts_rec, xs_rec = [np.array([0.0])], [x[None, :]]
    record = options.record_trajectory

    def fall(reason, time, state):
        raise WalkerFell(Fall(step_index, float(time), reason, np.asarray(state, dtype=float)))

    while True:
        u = finite_vector(step_input.sample(k, t, x), model.input_names, f"input sample {k}")
        du_dx = step_input.sample_jacobian(k, t, x) if chain is not None else None
        inputs.append(u)
        breaks = getattr(step_input, "breakpoints", None)
        sample_id = k if sample_time is not None or breaks is not None else 0
        t_end = t + seg_t if breaks is None else step_input.sample_end(k, options.chunk_time)
        while True:  # the phases within this sample
            rem = t_end - t
            n_seg = max(1, int(math.ceil(rem / options.h - 1e-9)))
            hh = rem / n_seg
            heel = [e["name"] == HEEL_STRIKE for e in phase["events"]]
            arm_min = [min_step if h else 0.0 for h in heel]
            offsets = [ground_height if h else 0.0 for h in heel]
            traj, mon, code, fired, armed = model.walk_phase(
                phase["name"], x, u, hh, n_seg, arm_min, armed, hip_min, offsets=offsets, **params
            )
            if code == WalkEvent.NONE:
                if work is not None:
                    work.add(traj, u, hh)
                if chain is not None:
                    chain.flow(
                        *model.rollout_sens(x, u, hh, n_seg, phase=phase["name"], **params)[1:]
                    )
                if record:
                    ts_rec.append(t + hh * np.arange(1, n_seg + 1))
                    xs_rec.append(traj[1:])
                t, x = t_end, traj[-1]
                break
            if code != WalkEvent.PHASE_EVENT:
                fall(WalkEvent(code).fall_reason, t + (len(traj) - 1) * hh, traj[-1])
            i = len(traj) - 2
            hits = []
            for j in fired:
                ev = phase["events"][j]
                s_lo, s_hi = mon[i, 1 + 2 * j], mon[i + 1, 1 + 2 * j]
                at = locate_event(
                    model, ev, traj[i], u, hh, s_lo, s_hi, params, options.event_tol, offsets[j]
                )
                hits.append((at, j))
            s, j = min(hits)
            event = phase["events"][j]
            step_fn = getattr(model, phase["rk4_step"])
            x_pre = step_fn(traj[i], u, s, **params)
            if work is not None:
                work.add(traj[: i + 1], u, hh)
                work.add_interval(traj[i], x_pre, u, s)
            x_post = _fn(model, event, "impact")(x_pre, **params)
            t_event = t + i * hh + s
            if chain is not None:
                if i > 0:
                    chain.flow(*model.rollout_sens(x, u, hh, i, phase=phase["name"], **params)[1:])
                _, phi_s, gam_s = getattr(model, phase["rk4_step_sens"])(traj[i], u, s, **params)
                chain.flow(phi_s, gam_s)
            if record:
                ts_rec += [t + hh * np.arange(1, i + 1), np.array([t_event])]
                xs_rec += [traj[1 : i + 1], x_pre[None, :]]
            f_minus = getattr(model, phase["dynamics"])(x_pre, u, **params)
            dg = _fn(model, event, "guard_jac")(x_pre, **params)
            events.append(EventRecord.of(model, event["name"], t_event, x_pre, x_post, params))
            if event["name"] == HEEL_STRIKE:
                if chain is not None:
                    chain.end_sample(sample_id, du_dx)
                    d_impact = _fn(model, event, "impact_jac")(x_pre, **params)
                    events[-1].sensitivity = chain.heel_strike(d_impact, f_minus, dg)
                rec = (np.concatenate(ts_rec), np.vstack(xs_rec)) if record else (None, None)
                return events, inputs, rec
            phase = model.phase(event["next_phase"])
            armed = np.zeros(len(phase["events"]), dtype=bool)
            if chain is not None:
                f_plus = getattr(model, phase["dynamics"])(x_post, u, **params)
                d_reset = _fn(model, event, "impact_jac")(x_pre, **params)
                chain.event(d_reset, f_minus, f_plus, dg)
            if record:
                ts_rec.append(np.array([t_event]))
                xs_rec.append(x_post[None, :])
            t, x = t_event, x_post
            if t_end - t <= 1e-12:
                t = t_end
                break
        if chain is not None:
            chain.end_sample(sample_id, du_dx)
        k += 1
        if t >= max_time - 1e-12:
            fall("no_heel_strike", t, x)


def multi_phase_step(
    model, x_start, step_input, params, options, step_index, sensitivities, ground_height=0.0
):
    """:func:`ilc.sim.hybrid.simulate_step` for a walker with several phases: its
    :class:`~ilc.sim.steps.Step`, the heel strike's values in the step's own fields."""
    chain = SampleChain(model.n_x, model.n_u) if sensitivities else None
    work = PositiveWork(model, params) if options.measure_work else None
    x = x_start
    tau = step_input.impulse()
    if tau is not None:
        tau = finite_vector(tau, model.input_names, "impulse")
        x, jx, ju = model.velocity_impulse(x, tau, **params)
        if chain is not None:
            chain.phi = jx
            chain.gam[-1] = ju  # the impulse is sample -1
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
    heel = events[-1]
    step_len = float(model.swing_foot(heel.x_pre[: model.n_q], **params)[0])
    return Step(
        step_index,
        x_start,
        heel.x_pre,
        heel.x_post,
        heel.time,
        step_len,
        heel.kinetic_pre,
        heel.kinetic_post,
        heel.potential,
        np.array(inputs),
        step_input.sample_time,
        rec_t,
        rec_x,
        heel.sensitivity,
        tuple(events),
        float(ground_height),
        None if work is None else work.positive,
        None if work is None else work.net,
    )
