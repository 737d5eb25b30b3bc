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
from typing import List, Optional, Tuple

import numpy as np

from .errors import InputError

_P, _I, _D, _INT = ctypes.c_void_p, ctypes.c_longlong, ctypes.c_double, ctypes.c_int
HEEL_STRIKE = "heel_strike"
MAX_EVENTS = 64  # per step: far more resets than any declared cycle has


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
    events : list of (str, float, ndarray, ndarray)
        ``(name, time, x_pre, x_post)`` of every event, the heel strike last.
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
    events: List[Tuple[str, float, np.ndarray, np.ndarray]]
    t_end: float
    fb_square: float
    positive_work: float
    net_work: float
    fall_state: Optional[np.ndarray]
    n_evals: int
    n_accepted: int
    n_rejected: int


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
    """

    def __init__(
        self, model, params, min_step, min_hip, max_time, rtol, atol, event_tol, max_h=math.inf
    ):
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

        def addr(a):
            if isinstance(a, np.ndarray):
                return a.ctypes.data
            return ctypes.addressof(a)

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
        )
        self.max_time = float(max_time)
        self._fn = model.dynamics._backend()._library.lib.ilc_walk_trial
        self._fn.restype, self._fn.argtypes = _INT, [_P, _P]
        self._bufs = {}

    def _buffers(self, m, ts):
        key = (m, ts)
        bufs = self._bufs.get(key)
        if bufs is None:
            nx, nu = self.model.n_x, self.model.n_u
            k_max = int(math.ceil(self.max_time / ts)) + 2
            bufs = dict(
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
                k_max=k_max,
            )
            self._bufs = {key: bufs}  # one shape at a time: the learning loop keeps its M, Ts
        return bufs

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
        nx, nu = model.n_x, model.n_u
        u_ff = np.ascontiguousarray(u_ff, dtype=float)
        m = u_ff.shape[0]
        x_ref = np.ascontiguousarray(x_ref, dtype=float)
        if u_ff.shape != (m, nu) or m < 1 or x_ref.shape != (m + 1, nx):
            raise InputError(
                f"trial loop: u_ff must be (M, {nu}) and x_ref (M + 1, {nx}); got "
                f"{u_ff.shape} and {x_ref.shape}"
            )
        if gain is None:
            gain, alpha = np.zeros((1, nu, nx)), 0.0
        gain = np.ascontiguousarray(gain, dtype=float)
        gain = gain[None] if gain.ndim == 2 else gain
        if gain.shape[1:] != (nu, nx) or gain.shape[0] not in (1, m):
            raise InputError(f"trial loop: gain must be ({nu}, {nx}) or ({m}, {nu}, {nx})")
        x0 = np.ascontiguousarray(x0, dtype=float)
        b = self._buffers(m, float(ts))
        tr = _Trial()
        tr.x0, tr.u_ff, tr.m, tr.ts = x0.ctypes.data, u_ff.ctypes.data, m, float(ts)
        tr.x_ref, tr.gain, tr.n_gain = x_ref.ctypes.data, gain.ctypes.data, gain.shape[0]
        tr.alpha, tr.ground = float(alpha), float(ground)
        tr.max_samples, tr.max_events = b["k_max"], MAX_EVENTS
        tr.samples, tr.u_applied = b["samples"].ctypes.data, b["u"].ctypes.data
        tr.sample_phase = b["phase"].ctypes.data
        tr.x_pre, tr.x_post = b["pre"].ctypes.data, b["post"].ctypes.data
        tr.event_id, tr.event_t = b["eid"].ctypes.data, b["et"].ctypes.data
        tr.event_pre, tr.event_post = b["epre"].ctypes.data, b["epost"].ctypes.data
        tr.fall_x = b["fall"].ctypes.data
        tr.h = 0.0  # each trial chooses its first step: a trial depends on its inputs alone
        with self._lock:
            if self._fn(ctypes.byref(self._walker), ctypes.byref(tr)):
                raise RuntimeError(f"{model.name}: a generated function reported an error")
        k = int(tr.k_started)
        n_ev = int(tr.n_events_out)
        events = [
            (
                self.event_names[int(b["eid"][i])],
                float(b["et"][i]),
                b["epre"][i].copy(),
                b["epost"][i].copy(),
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
        )
