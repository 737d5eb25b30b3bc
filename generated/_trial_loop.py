"""A whole step in one compiled call: ``ilc_walk_trial`` in ``_walk_trial.c``.

Dormand-Prince 5(4) with error control (``rtol``, ``atol``: scipy's RK45 rules), the input of
every sample computed in C (ZOH feedforward plus a linear feedback about a sampled reference),
events located on the dense output to ``event_tol`` seconds, every reset of a multi-phase
walker, falls, the actuators' work (Simpson on the dense output) and the learning trial's
missing sample. :class:`TrialLoop` holds the walker's description and every buffer, so one
trial costs one ``ctypes`` call and a few copies.

The C back end is needed: with CasADi's evaluator (no C compiler) construction raises
:class:`~generated.errors.InputError`.
"""

from __future__ import annotations

import ctypes
import math
import threading
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from .errors import InputError

_P, _I, _D, _INT = ctypes.c_void_p, ctypes.c_longlong, ctypes.c_double, ctypes.c_int
HEEL_STRIKE = "heel_strike"
MAX_EVENTS = 64  # per step: far more resets than any declared cycle has
METHODS = {"dopri5": 5, "dop853": 8}
WALK_EVENTS = 8  # per step of a walk (ilc_walk_many)
WALK_ARRAYS = (
    "starts",
    "pres",
    "posts",
    "times",
    "work",
    "net",
    "n_events",
    "ev_id",
    "ev_t",
    "ev_pre",
    "ev_post",
)


class _Fun(ctypes.Structure):
    _fields_ = [("f", _P), ("arg", _P), ("res", _P), ("iw", _P), ("w", _P)]


class _Walker(ctypes.Structure):
    _fields_ = [
        ("nx", _I),
        ("nu", _I),
        ("nq", _I),
        ("n_phases", _INT),
        ("first_phase", _INT),
        ("dynamics", _P),
        ("monitor", _P),
        ("monitor_kind", _P),
        ("n_events", _P),
        ("event_start", _P),
        ("impact", _P),
        ("next_phase", _P),
        ("params", _P),
        ("b_const", _P),
        ("b_fun", _P),
        ("min_step", _D),
        ("min_hip", _D),
        ("max_time", _D),
        ("rtol", _D),
        ("atol", _D),
        ("event_tol", _D),
        ("max_h", _D),
        ("method", _INT),
        ("energy", _P),
        ("swing_foot", _P),
    ]


class _Trial(ctypes.Structure):
    _fields_ = [
        ("x0", _P),
        ("u_ff", _P),
        ("m", _I),
        ("ts", _D),
        ("x_ref", _P),
        ("gain", _P),
        ("n_gain", _I),
        ("alpha", _D),
        ("ground", _D),
        ("max_samples", _I),
        ("max_events", _I),
        ("samples", _P),
        ("n_samples", _I),
        ("u_applied", _P),
        ("sample_phase", _P),
        ("k_started", _I),
        ("fb_square", _D),
        ("positive_work", _D),
        ("net_work", _D),
        ("t_end", _D),
        ("x_pre", _P),
        ("x_post", _P),
        ("event_id", _P),
        ("event_t", _P),
        ("event_pre", _P),
        ("event_post", _P),
        ("n_events_out", _I),
        ("status", _INT),
        ("fall_t", _D),
        ("fall_x", _P),
        ("n_evals", _I),
        ("n_accepted", _I),
        ("n_rejected", _I),
        ("h", _D),
        ("missing", _INT),
        ("event_energy", _P),
        ("step_length", _D),
    ]


#: ``status`` codes of a trial that did not end in a heel strike: the fall reasons of
#: :class:`ilc.sim.steps.Fall` (6 and 7 are numerical failures, reported as non-finite).
STATUS_REASON = {
    2: "hip_too_low",
    3: "stance_leg_horizontal",
    4: "non_finite_state",
    5: "no_heel_strike",
    6: "non_finite_state",
    7: "no_heel_strike",
}


@dataclass
class TrialOutcome:
    """What one compiled trial returned (``K`` samples started, ``E`` events).

    Attributes
    ----------
    status : int
        0 for a heel strike, else a key of :data:`STATUS_REASON`.
    samples : ndarray, shape (min(K, M) + 1, n_x)
        The sample states, then the missing sample (the state at ``K Ts`` by the dynamics of
        the phase sample ``K - 1`` started in) when ``K <= M``.
    u_applied : ndarray, shape (K, n_u)
    sample_phase : ndarray of int, shape (K,)
        The phase (index in ``model.cycle``) each sample started in.
    events : list of (str, float, ndarray, ndarray, float, float, float)
        ``(name, time, x_pre, x_post, kinetic_pre, kinetic_post, potential)`` of every event,
        the heel strike last.
    step_length : float
        The swing foot's x at the heel strike (m).
    t_end : float
        The heel strike's time, or the fall's.
    fb_square, positive_work, net_work : float
        ``sum |u_fb|^2`` over the samples (N^2 m^2) and the actuators' work (J).
    fall_state : ndarray, shape (n_x,) or None
    n_evals, n_accepted, n_rejected : int
        Dynamics evaluations and Runge-Kutta steps.
    """

    status: int
    samples: np.ndarray
    u_applied: np.ndarray
    sample_phase: np.ndarray
    events: List[tuple]
    t_end: float
    fb_square: float
    positive_work: float
    net_work: float
    fall_state: Optional[np.ndarray]
    n_evals: int
    n_accepted: int
    n_rejected: int
    step_length: float = math.nan


@dataclass
class WalkOutcome:
    """What one compiled walk returned (``S`` steps completed).

    Attributes
    ----------
    steps : int
        ``S``.
    starts, pres, posts : ndarray, shape (S, n_x)
        Each step's start state (before its impulse), pre- and post-impact states.
    times, positive_work, net_work : ndarray, shape (S,)
        Each step's duration (s) and its inputs' work (J).
    events : list of list of tuple
        Per step, the events as in :attr:`TrialOutcome.events`.
    step_lengths : ndarray, shape (S,)
    status : int
        0, or the fall's code (:data:`STATUS_REASON`) in step ``S``.
    fall_time : float or None
    fall_state : ndarray, shape (n_x,), or None
    fall_start : ndarray, shape (n_x,), or None
        The start state of the step that fell.
    n_evals : int
        Dynamics evaluations in all.
    """

    steps: int
    starts: np.ndarray
    pres: np.ndarray
    posts: np.ndarray
    times: np.ndarray
    positive_work: np.ndarray
    net_work: np.ndarray
    events: list
    status: int
    fall_time: Optional[float]
    fall_state: Optional[np.ndarray]
    fall_start: Optional[np.ndarray]
    n_evals: int
    step_lengths: Optional[np.ndarray] = None


def _own(cfun, keep: list) -> _Fun:
    """An ``_Fun`` for a compiled function, with buffers of its own (no shared locks)."""
    lib = cfun._library.lib
    sizes = [_I() for _ in range(4)]
    getattr(lib, cfun.name + "_work")(*[ctypes.byref(s) for s in sizes])
    sz_arg, sz_res, sz_iw, sz_w = (max(int(s.value), 4) for s in sizes)
    arg, res = (_P * sz_arg)(), (_P * sz_res)()
    iw, w = np.zeros(sz_iw, dtype=np.int64), np.zeros(sz_w)
    keep += [arg, res, iw, w]
    return _Fun(
        cfun._fptr, ctypes.addressof(arg), ctypes.addressof(res), iw.ctypes.data, w.ctypes.data
    )


def _first_phase(model) -> int:
    names = [p["name"] for p in model.cycle]
    for phase in model.cycle:
        for event in phase["events"]:
            if event["name"] == HEEL_STRIKE:
                return names.index(event["next_phase"])
    raise InputError(f"model {model.name!r} has no heel_strike event")


class TrialLoop:
    """The compiled step of one walker at one parameter vector and one set of tolerances.

    Parameters
    ----------
    model : generated.Model
        A walker (one phase or several), loaded with the C back end.
    params : ndarray, shape (n_params,)
        The parameter vector (``model.param_vector(...)``).
    min_step, min_hip, max_time : float
        The heel strike's arming distance (m), the fall height (m) and the step-time limit (s).
    rtol, atol : float
        The error tolerances (scipy's RK45 norm: RMS of ``err / (atol + rtol |y|)``).
    event_tol : float
        The events' time tolerance (s).
    max_h : float
        The largest step (s).
    method : str
        ``"dopri5"`` (Dormand-Prince 5(4), events on its quartic dense output) or ``"dop853"``
        (Dormand-Prince 8(5,3), events located by re-stepping: its states have the method's
        own accuracy), with scipy's error norms and step-size rules.
    """

    def __init__(
        self,
        model,
        params,
        min_step,
        min_hip,
        max_time,
        rtol,
        atol,
        event_tol,
        max_h=math.inf,
        method="dopri5",
    ):
        if method not in METHODS:
            raise InputError(f"integrator must be one of {', '.join(METHODS)}, got {method!r}")
        if not model.is_walker:
            raise InputError(f"model {model.name!r} declares no contacts: no trial loop")
        if model.load() != "c":
            raise InputError(
                "error-controlled integration (rtol) needs the compiled C back end; "
                "install a C compiler (gcc) or use the fixed-step RK4 (no rtol)"
            )
        for name, value in (("rtol", rtol), ("atol", atol)):
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be positive and finite, got {value!r}")
        if rtol < 1e-14:
            raise InputError(f"rtol {rtol:g} is below what double precision can deliver (1e-14)")
        self.model, self._lock, keep = model, threading.Lock(), []
        self._keep = keep
        nx, nu, nq = model.n_x, model.n_u, model.n_q
        self.params = np.ascontiguousarray(params, dtype=float)
        one_phase = not model.multi_phase
        phases = model.cycle
        names = [p["name"] for p in phases]
        dyn, mon, kinds, n_ev, start, imp, nxt, self.event_names = [], [], [], [], [], [], [], []
        for phase in phases:
            dyn.append(_own(getattr(model, phase["dynamics"])._backend(), keep))
            mname = "walk_monitor" if one_phase else phase["monitor"]
            mon.append(_own(getattr(model, mname)._backend(), keep))
            kinds.append(0 if one_phase else 1)
            start.append(len(imp))
            n_ev.append(len(phase["events"]))
            for event in phase["events"]:
                imp.append(_own(getattr(model, event["functions"]["impact"])._backend(), keep))
                last = event["name"] == HEEL_STRIKE
                nxt.append(-1 if last else names.index(event["next_phase"]))
                self.event_names.append(event["name"])
        if max(n_ev) > 16 or nx > 64 or nu > 16:
            raise InputError(f"model {model.name!r} is too large for the trial loop")
        arrays = dict(
            dyn=(_Fun * len(dyn))(*dyn),
            mon=(_Fun * len(mon))(*mon),
            kinds=np.array(kinds, dtype=np.intc),
            n_ev=np.array(n_ev, dtype=np.intc),
            start=np.array(start, dtype=np.intc),
            imp=(_Fun * len(imp))(*imp),
            nxt=np.array(nxt, dtype=np.intc),
        )
        keep.append(arrays)
        b_const, b_fun = None, None
        if model.input_matrix_constant:
            # Constant: any q gives it. The C back end returns it column-major.
            b = np.asarray(model.input_matrix._backend().single([np.zeros(nq), self.params])[0])
            b_const = np.ascontiguousarray(b.reshape(nu, nq).T)  # column-major out -> (nq, nu)
            keep.append(b_const)
        else:
            b_fun = _own(model.input_matrix._backend(), keep)
            keep.append(b_fun)
        self._b_const = b_const

        def addr(a):
            if isinstance(a, np.ndarray):
                return a.ctypes.data
            return ctypes.addressof(a)

        self._energy = _own(model.energy._backend(), keep)
        self._foot = _own(model.swing_foot._backend(), keep)
        self._walker = _Walker(
            nx,
            nu,
            nq,
            len(phases),
            _first_phase(model),
            addr(arrays["dyn"]),
            addr(arrays["mon"]),
            addr(arrays["kinds"]),
            addr(arrays["n_ev"]),
            addr(arrays["start"]),
            addr(arrays["imp"]),
            addr(arrays["nxt"]),
            self.params.ctypes.data,
            None if b_const is None else b_const.ctypes.data,
            None if b_fun is None else ctypes.addressof(b_fun),
            float(min_step),
            float(min_hip),
            float(max_time),
            float(rtol),
            float(atol),
            float(event_tol),
            float(max_h),
            METHODS[method],
            ctypes.addressof(self._energy),
            ctypes.addressof(self._foot),
        )
        self.max_time, self.method = float(max_time), method
        lib = model.dynamics._backend()._library.lib
        self._fn = lib.ilc_walk_trial
        self._fn.restype, self._fn.argtypes = _INT, [_P, _P]
        self._fn_many = lib.ilc_walk_many
        self._fn_many.restype = _INT
        self._fn_many.argtypes = [_P, _P, _I, _P, _P, _P] + [_P] * 11 + [_I, _P, _P, _P, _P]
        self._impulse = None
        self._slots, self._outs = {}, {}
        self._walker_ref = ctypes.byref(self._walker)

    def set_params(self, params, min_step, min_hip, max_time) -> None:
        """New parameters and limits, in place (a slope schedule changes them every step)."""
        params = np.asarray(params, dtype=float)
        if params.shape != self.params.shape:
            raise InputError(f"trial loop: params must have shape {self.params.shape}")
        with self._lock:
            np.copyto(self.params, params)
            if self._b_const is not None:
                b = self.model.input_matrix._backend().single([np.zeros(self.model.n_q), params])
                np.copyto(self._b_const, np.asarray(b[0]).reshape(self.model.n_u, -1).T)
            w = self._walker
            w.min_step, w.min_hip = float(min_step), float(min_hip)
            if float(max_time) != self.max_time:
                self.max_time = w.max_time = float(max_time)
                self._slots.clear()  # their sample buffers are sized by max_time

    def _slot(self, m, ts, n_gain):
        """Buffers for trials of ``m`` samples of ``ts`` and ``n_gain`` gains, with a ``_Trial``
        pointing at them: a call copies its inputs in and reads its outputs out (pointers are
        taken once: numpy's ``.ctypes`` costs a microsecond a time)."""
        key = (m, ts, n_gain)
        slot = self._slots.get(key)
        if slot is None:
            nx, nu = self.model.n_x, self.model.n_u
            k_max = int(math.ceil(self.max_time / ts)) + 2
            slot = dict(
                x0=np.zeros(nx),
                u_ff=np.zeros((m, nu)),
                x_ref=np.zeros((m + 1, nx)),
                gain=np.zeros((n_gain, nu, nx)),
                samples=np.empty((m + 1, nx)),
                u=np.empty((k_max, nu)),
                phase=np.empty(k_max, dtype=np.intc),
                pre=np.empty(nx),
                post=np.empty(nx),
                eid=np.empty(MAX_EVENTS, dtype=np.intc),
                et=np.empty(MAX_EVENTS),
                epre=np.empty((MAX_EVENTS, nx)),
                epost=np.empty((MAX_EVENTS, nx)),
                fall=np.empty(nx),
                energy=np.empty((MAX_EVENTS, 3)),
            )
            tr = _Trial()
            tr.x0, tr.u_ff, tr.m, tr.ts = slot["x0"].ctypes.data, slot["u_ff"].ctypes.data, m, ts
            tr.x_ref, tr.gain = slot["x_ref"].ctypes.data, slot["gain"].ctypes.data
            tr.n_gain, tr.max_samples, tr.max_events = n_gain, k_max, MAX_EVENTS
            tr.samples, tr.u_applied = slot["samples"].ctypes.data, slot["u"].ctypes.data
            tr.sample_phase = slot["phase"].ctypes.data
            tr.x_pre, tr.x_post = slot["pre"].ctypes.data, slot["post"].ctypes.data
            tr.event_id, tr.event_t = slot["eid"].ctypes.data, slot["et"].ctypes.data
            tr.event_pre, tr.event_post = slot["epre"].ctypes.data, slot["epost"].ctypes.data
            tr.fall_x = slot["fall"].ctypes.data
            tr.event_energy = slot["energy"].ctypes.data
            slot["trial"], slot["trial_ref"] = tr, ctypes.byref(tr)
            if len(self._slots) >= 4:
                self._slots.clear()
            self._slots[key] = slot
        return slot

    def _trial(self, u_ff, ts, x_ref, gain, alpha, missing):
        """The slot for these inputs, inputs checked and copied in (call under the lock)."""
        model = self.model
        nx, nu = model.n_x, model.n_u
        u_ff = np.asarray(u_ff, dtype=float)
        m = u_ff.shape[0]
        if u_ff.shape != (m, nu) or m < 1:
            raise InputError(f"trial loop: u_ff must be (M, {nu}), got {u_ff.shape}")
        if x_ref is not None and np.shape(x_ref) != (m + 1, nx):
            raise InputError(f"trial loop: x_ref must be ({m + 1}, {nx}), got {np.shape(x_ref)}")
        if gain is None or not alpha:
            gain, alpha = None, 0.0
        else:
            gain = np.asarray(gain, dtype=float)
            gain = gain[None] if gain.ndim == 2 else gain
            if gain.shape[1:] != (nu, nx) or gain.shape[0] not in (1, m):
                raise InputError(f"trial loop: gain must be ({nu}, {nx}) or ({m}, {nu}, {nx})")
        slot = self._slot(m, float(ts), 1 if gain is None else gain.shape[0])
        np.copyto(slot["u_ff"], u_ff)
        if x_ref is not None:
            np.copyto(slot["x_ref"], x_ref)
        if gain is not None:
            np.copyto(slot["gain"], gain)
        tr = slot["trial"]
        tr.alpha = float(alpha)
        tr.h = 0.0  # each trial chooses its first step: a trial depends on its inputs alone
        tr.missing = int(bool(missing))
        return slot

    def _walk_out(self, n):
        out = self._outs.get(n)
        if out is None:
            nx, ev_max = self.model.n_x, WALK_EVENTS
            out = dict(
                starts=np.empty((n, nx)),
                pres=np.empty((n, nx)),
                posts=np.empty((n, nx)),
                times=np.empty(n),
                work=np.empty(n),
                net=np.empty(n),
                n_events=np.zeros(n, dtype=np.int64),
                ev_id=np.empty((n, ev_max), dtype=np.intc),
                ev_t=np.empty((n, ev_max)),
                ev_pre=np.empty((n, ev_max, nx)),
                ev_post=np.empty((n, ev_max, nx)),
                grounds=np.zeros(n),
                tau=np.zeros(self.model.n_u),
                n_done=_I(),
                n_evals=_I(),
                ev_energy=np.empty((n, ev_max, 3)),
                lengths=np.empty(n),
            )
            out["pointers"] = [out[k].ctypes.data for k in WALK_ARRAYS]
            if len(self._outs) >= 4:
                self._outs.clear()
            self._outs[n] = out
        return out

    def walk(self, x0, n_steps, u_ff, ts, grounds=None, tau=None) -> "WalkOutcome":
        """``n_steps`` steps in one compiled call, the same input every step.

        Parameters
        ----------
        x0 : ndarray, shape (n_x,)
            The first step's start (post-impact) state.
        n_steps : int
        u_ff : ndarray, shape (M, n_u)
            Every step's samples (the last held on).
        ts : float
            Their sample time (s).
        grounds : ndarray, shape (n_steps,), optional
            The foothold height of every step (m); default flat.
        tau : ndarray, shape (n_u,), optional
            An angular impulse at the start of every step (``velocity_impulse``).
        """
        model = self.model
        n = int(n_steps)
        with self._lock:
            slot = self._trial(u_ff, ts, None, None, 0.0, False)
            np.copyto(slot["x0"], x0)
            out = self._walk_out(n)
            ground_ptr = tau_ptr = impulse = None
            if grounds is not None:
                np.copyto(out["grounds"], grounds)
                ground_ptr = out["grounds"].ctypes.data
            if tau is not None:
                np.copyto(out["tau"], tau)
                tau_ptr = out["tau"].ctypes.data
                if self._impulse is None:
                    self._impulse = _own(model.velocity_impulse._backend(), self._keep)
                impulse = ctypes.byref(self._impulse)
            rc = self._fn_many(
                self._walker_ref,
                slot["trial_ref"],
                n,
                ground_ptr,
                impulse,
                tau_ptr,
                *out["pointers"],
                WALK_EVENTS,
                ctypes.byref(out["n_done"]),
                ctypes.byref(out["n_evals"]),
                out["ev_energy"].ctypes.data,
                out["lengths"].ctypes.data,
            )
            if rc:
                raise RuntimeError(f"{model.name}: a generated function reported an error")
            tr = slot["trial"]
            done = int(out["n_done"].value)
            names = self.event_names
            counts = out["n_events"]
            events = [
                [
                    (
                        names[out["ev_id"][k, e]],
                        float(out["ev_t"][k, e]),
                        out["ev_pre"][k, e].copy(),
                        out["ev_post"][k, e].copy(),
                        *out["ev_energy"][k, e].tolist(),
                    )
                    for e in range(counts[k])
                ]
                for k in range(done)
            ]
            fell = tr.status != 0
            return WalkOutcome(
                done,
                out["starts"][:done].copy(),
                out["pres"][:done].copy(),
                out["posts"][:done].copy(),
                out["times"][:done].copy(),
                out["work"][:done].copy(),
                out["net"][:done].copy(),
                events,
                int(tr.status),
                float(tr.fall_t) if fell else None,
                slot["fall"].copy() if fell else None,
                out["starts"][done].copy() if fell and done < n else None,
                int(out["n_evals"].value),
                out["lengths"][:done].copy(),
            )

    def step(self, x0, u_ff, ts, ground=0.0):
        """One step of a walk (no feedback, no missing sample), with the least overhead.

        Returns
        -------
        tuple
            ``(status, events, t_end, positive_work, net_work, step_length, fall_state)``:
            ``events`` as in :attr:`TrialOutcome.events`, ``t_end`` the heel strike's or
            the fall's time, ``fall_state`` ``None`` unless it fell.
        """
        with self._lock:
            b = self._trial(u_ff, ts, None, None, 0.0, False)
            np.copyto(b["x0"], x0)
            tr = b["trial"]
            tr.ground = ground
            if self._fn(self._walker_ref, b["trial_ref"]):
                raise RuntimeError(f"{self.model.name}: a generated function reported an error")
            names, ids, times = self.event_names, b["eid"], b["et"]
            pre, post, energy = b["epre"], b["epost"], b["energy"]
            events = [
                (names[ids[i]], float(times[i]), pre[i].copy(), post[i].copy(), *energy[i].tolist())
                for i in range(tr.n_events_out)
            ]
            status = tr.status
            return (
                status,
                events,
                tr.fall_t if status else tr.t_end,
                tr.positive_work,
                tr.net_work,
                tr.step_length,
                b["fall"].copy() if status else None,
            )

    def run(self, x0, u_ff, ts, x_ref, gain=None, alpha=0.0, ground=0.0) -> TrialOutcome:
        """One step from ``x0``.

        Parameters
        ----------
        x0 : ndarray, shape (n_x,)
        u_ff : ndarray, shape (M, n_u)
            Feedforward samples; the last is held past ``M Ts``.
        ts : float
            The sample time (s).
        x_ref : ndarray, shape (M + 1, n_x)
            The feedback's target at the sample instants.
        gain : ndarray, shape (n_u, n_x) or (M, n_u, n_x), optional
            The feedback gain (one, or one per sample ``min(k, M - 1)``).
        alpha : float
            The feedback's scale: ``u = u_ff + alpha K_k (x*(min(k, M)) - x)``.
        ground : float
            The next foothold's height (m).
        """
        model = self.model
        m = len(u_ff)
        with self._lock:
            b = self._trial(u_ff, ts, x_ref, gain, alpha, True)
            np.copyto(b["x0"], x0)
            tr = b["trial"]
            tr.ground = float(ground)
            if self._fn(self._walker_ref, b["trial_ref"]):
                raise RuntimeError(f"{model.name}: a generated function reported an error")
            k = int(tr.k_started)
            n_ev = int(tr.n_events_out)
            events = [
                (
                    self.event_names[int(b["eid"][i])],
                    float(b["et"][i]),
                    b["epre"][i].copy(),
                    b["epost"][i].copy(),
                    *b["energy"][i].tolist(),
                )
                for i in range(n_ev)
            ]
            ok = tr.status == 0
            return TrialOutcome(
                int(tr.status),
                b["samples"][: int(tr.n_samples) if ok else min(k, m + 1)].copy(),
                b["u"][:k].copy(),
                b["phase"][:k].copy(),
                events,
                float(tr.t_end if ok else tr.fall_t),
                float(tr.fb_square),
                float(tr.positive_work),
                float(tr.net_work),
                None if ok else b["fall"].copy(),
                int(tr.n_evals),
                int(tr.n_accepted),
                int(tr.n_rejected),
                float(tr.step_length),
            )
