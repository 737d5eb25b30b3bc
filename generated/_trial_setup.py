"""Setting up the compiled trial loop: the walker's description for C, and the buffers.

:class:`TrialSetup` builds the ``ilc_walker`` structure of one model (its phases' vector
fields and monitors, every reset, energy, swing foot, input matrix), each generated function
with buffers of its own, and the per-shape buffers a trial reads and writes; the calls
themselves are :class:`generated._trial_loop.TrialLoop`'s.
"""

from __future__ import annotations

import ctypes
import math
import threading
from typing import TYPE_CHECKING

import numpy as np

from ._trial_types import (
    _I,
    _INT,
    _P,
    HEEL_STRIKE,
    MAX_EVENTS,
    METHODS,
    WALK_ARRAYS,
    WALK_EVENTS,
    _Fun,
    _Trial,
    _Walker,
)
from .errors import InputError

if TYPE_CHECKING:
    from .protocol import WalkerModel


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


def _first_phase(model: WalkerModel) -> int:
    """The index of the phase that follows the heel strike."""
    names = [p["name"] for p in model.cycle]
    for phase in model.cycle:
        for event in phase["events"]:
            if event["name"] == HEEL_STRIKE:
                return names.index(event["next_phase"])
    raise InputError(f"model {model.name!r} has no heel_strike event")


def _check(model: WalkerModel, rtol: float, atol: float, method: str) -> None:
    """Refuse what the trial loop cannot run (an unknown method, a model that is not a
    walker, no C back end, tolerances out of range)."""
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


def _phases(model: WalkerModel, keep: list) -> tuple[dict, list[str]]:
    """The walker's phases for C: per phase its vector field, monitor, monitor kind and
    events, per event its reset and next phase (arrays kept alive in ``keep``); and the
    events' names in that order."""
    one_phase = not model.multi_phase
    phases = model.cycle
    names = [p["name"] for p in phases]
    dyn, mon, kinds, n_ev, start, imp, nxt, event_names = [], [], [], [], [], [], [], []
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
            event_names.append(event["name"])
    if max(n_ev) > 16 or model.n_x > 64 or model.n_u > 16:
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
    return arrays, event_names


def _input_matrix(model: WalkerModel, params: np.ndarray, keep: list):
    """``(b_const, b_fun)``: ``B`` itself, shape ``(n_q, n_u)``, when it does not depend on
    ``q``, else its compiled function (the other ``None``)."""
    if model.input_matrix_constant:
        # Constant: any q gives it. The C back end returns it column-major.
        b = np.asarray(model.input_matrix._backend().single([np.zeros(model.n_q), params])[0])
        b_const = np.ascontiguousarray(b.reshape(model.n_u, model.n_q).T)  # -> (nq, nu)
        keep.append(b_const)
        return b_const, None
    b_fun = _own(model.input_matrix._backend(), keep)
    keep.append(b_fun)
    return None, b_fun


def _address(a) -> int:
    """The address of a numpy array's data or of a ctypes object."""
    if isinstance(a, np.ndarray):
        return a.ctypes.data
    return ctypes.addressof(a)


class TrialSetup:
    """The compiled step of one walker at one parameter vector and one set of tolerances.

    Parameters
    ----------
    model : WalkerModel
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
        model: WalkerModel,
        params: np.ndarray,
        min_step: float,
        min_hip: float,
        max_time: float,
        rtol: float,
        atol: float,
        event_tol: float,
        max_h: float = math.inf,
        method: str = "dopri5",
    ):
        _check(model, rtol, atol, method)
        self.model, self._lock, keep = model, threading.Lock(), []
        self._keep = keep
        self.params = np.ascontiguousarray(params, dtype=float)
        arrays, self.event_names = _phases(model, keep)
        b_const, b_fun = _input_matrix(model, self.params, keep)
        self._b_const = b_const
        self._energy = _own(model.energy._backend(), keep)
        self._foot = _own(model.swing_foot._backend(), keep)
        self._walker = _Walker(
            model.n_x,
            model.n_u,
            model.n_q,
            len(model.cycle),
            _first_phase(model),
            *(_address(arrays[k]) for k in ("dyn", "mon", "kinds", "n_ev", "start", "imp", "nxt")),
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
        self._last_step = None  # (u_ff, ts, slot) of the last plain step
        self._walker_ref = ctypes.byref(self._walker)

    def set_params(
        self, params: np.ndarray, min_step: float, min_hip: float, max_time: float
    ) -> None:
        """New parameters and limits, in place (a slope schedule changes them every step).

        Parameters
        ----------
        params : ndarray, shape (n_params,)
        min_step, min_hip, max_time : float
            As for the constructor.
        """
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
                self._last_step = None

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
                self._last_step = None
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
        if u_ff is not slot.get("u_given") or u_ff.flags.writeable:
            np.copyto(slot["u_ff"], u_ff)  # (a read-only array seen last time is unchanged)
            slot["u_given"] = u_ff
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
