"""The C structures of the compiled trial loop (``_walk_trial.c``) and what it returns."""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np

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
        ("measure_work", _INT),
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
        ``sum |u_fb|^2`` over the samples (N^2 m^2) and the actuators' work (J; NaN when the
        trial ran with ``work=False``).
    fall_state : ndarray, shape (n_x,) or None
    n_evals, n_accepted, n_rejected : int
        Dynamics evaluations and Runge-Kutta steps.
    """

    status: int
    samples: np.ndarray
    u_applied: np.ndarray
    sample_phase: np.ndarray
    events: list[tuple]
    t_end: float
    fb_square: float
    positive_work: float
    net_work: float
    fall_state: np.ndarray | None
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
        Each step's duration (s) and its inputs' work (J; NaN when the walk ran with
        ``work=False``).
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
    fall_time: float | None
    fall_state: np.ndarray | None
    fall_start: np.ndarray | None
    n_evals: int
    step_lengths: np.ndarray | None = None
