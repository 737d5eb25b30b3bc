"""The walking-phase loop of multi-phase walkers (``ilc_walk_phase`` in ``_support.c``).

One compiled call integrates a phase with RK4 under a constant input and stops at the first
armed event or fall. The CasADi fallback below runs the same rules in Python (same numbers).
"""

from __future__ import annotations

import ctypes

import numpy as np

from .events import WalkEvent

_P = ctypes.c_void_p
_I = ctypes.c_longlong
_ARGTYPES = [_P, _P, _I, _I, _I, _P, _P, _P, _P, _P, _P, _P, ctypes.c_double] + [_P] * 13


def _ptr(a: np.ndarray) -> int:
    return a.ctypes.data


def walk_phase_c(step, monitor, x0, u, h, params, n_steps, arm_min, armed, min_hip, offset):
    """C back end: ``step`` and ``monitor`` are :class:`generated._backends.CFunction`.

    Returns ``(trajectory, monitor_values, event, fired, armed)``: ``fired`` is the tuple of
    event indices that fired in the last interval, ``armed`` the updated flags.
    """
    lib = step._library.lib
    fn = lib.ilc_walk_phase
    if fn.argtypes is None:
        fn.restype, fn.argtypes = ctypes.c_int, _ARGTYPES
    nx, n_events = x0.size, len(arm_min)
    traj = np.empty((n_steps + 1, nx))
    mon = np.empty((n_steps + 1, 1 + 2 * n_events))
    ins = [np.ascontiguousarray(a, dtype=float) for a in (x0, u, [h], params, arm_min, offset)]
    armed_c = np.ascontiguousarray(armed, dtype=np.intc)
    n_done, event, fired = _I(), ctypes.c_int(), ctypes.c_int()
    with step._lock, monitor._lock:
        rc = fn(
            step._fptr,
            monitor._fptr,
            n_steps,
            nx,
            n_events,
            *[_ptr(a) for a in ins[:4]],
            _ptr(ins[4]),
            _ptr(ins[5]),
            _ptr(armed_c),
            min_hip,
            _ptr(traj),
            _ptr(mon),
            ctypes.byref(n_done),
            ctypes.byref(event),
            ctypes.byref(fired),
            step._barg,
            step._bres,
            step._iw_p.value,
            step._w_p.value,
            monitor._barg,
            monitor._bres,
            monitor._iw_p.value,
            monitor._w_p.value,
        )
    if rc:
        raise RuntimeError(f"generated function {step.name} reported an error")
    k = int(n_done.value)
    which = tuple(i for i in range(n_events) if fired.value >> i & 1)
    return traj[: k + 1], mon[: k + 1], WalkEvent(event.value), which, armed_c.astype(bool)


def walk_phase_casadi(step, monitor, x0, u, h, params, n_steps, arm_min, armed, min_hip, offset):
    """CasADi back end of :func:`walk_phase_c`, in the same order of checks."""
    n_events = len(arm_min)
    arm_min = np.asarray(arm_min, dtype=float)
    offset = np.asarray(offset, dtype=float)
    armed = np.array(armed, dtype=bool)
    traj = step.rollout(x0, u, 0, h, params, n_steps)
    finite = np.all(np.isfinite(traj), axis=1)
    first_bad = int(np.argmin(finite)) if not finite.all() else n_steps + 1
    mon = np.full((n_steps + 1, 1 + 2 * n_events), np.nan)
    if first_bad > 0:  # (the first state is checked finite by the caller)
        mon[:first_bad] = monitor.batch([traj[:first_bad], params], [True, False], first_bad)[0]
    armed |= mon[0, 2::2] > arm_min
    for k in range(1, n_steps + 1):
        cut = traj[: k + 1], mon[: k + 1]
        if k == first_bad:
            return (*cut, WalkEvent.NON_FINITE_STATE, (), armed)
        s0, s1 = mon[k - 1, 1::2] - offset, mon[k, 1::2] - offset
        which = tuple(i for i in range(n_events) if armed[i] and s0[i] > 0 >= s1[i])
        if which:
            return (*cut, WalkEvent.HEEL_STRIKE, which, armed)
        if mon[k, 0] <= 0:
            return (*cut, WalkEvent.STANCE_LEG_HORIZONTAL, (), armed)
        if mon[k, 0] < min_hip:
            return (*cut, WalkEvent.HIP_TOO_LOW, (), armed)
        armed |= mon[k, 2::2] > arm_min
    return traj, mon, WalkEvent.NONE, (), armed
