"""Cyclic ILC that teaches the compass gait to walk (thesis chapter 6): each step is a trial.

Two schemes:

* **Cyclic D-ILC with impulsive torques** (section 6.1): an angular impulse ``tau(k)`` at the
  start of step ``k`` (our reading: ``dq += M^-1 tau``), passive afterwards, updated by eq. 6.1
  ``tau(k+1) = tau(k) + Kd (e(k+1) - e(k))`` with ``e(k) = x* - x0(k)`` (eq. 6.2), ``x*`` the
  thesis initial state.
* **Modified cyclic PD-ILC over the whole step** (sections 6.2-6.3): ZOH torque samples
  ``u(1..M)`` at ``Ts = 0.1`` s, updated by eq. 6.4 against a periodic reference gait
  ``(x*(i), u*(i))`` (:func:`make_reference`).

Non-uniform trial length (section 2.9.8.2). The reference step has ``M`` samples (errors at
the ``M + 1`` instants ``0, Ts, ..., M Ts``). A step of the learner in which ``K`` samples start
before its impact is a trial of length ``K' = min(K, M)``: its states at ``0..(K'-1) Ts`` are
measured and the state at ``K' Ts``, which lies after the impact, is the missing sample,
computed from the swing dynamics (the last input held for one more sample, as if the impact
had not happened). The update takes the shorter of two consecutive steps, ``L = min(K'_k,
K'_{k-1})``, and changes ``u(1..L)`` from ``e(1..L+1)``. The torque samples after an early impact
never act in that step and are left as they are: no error speaks about them, and a later,
longer step will use them again. A step longer than ``M Ts`` holds the last sample. The next
trial starts from the actual post-impact state (cyclic, eq. 5.34): the impact carries the state
error into the next step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np

from ilc.learn.laws import PDModified
from ilc.sim.hybrid import SimulationOptions, WalkerFell, simulate_step
from ilc.sim.inputs import Impulse, SampledFeedback, ZeroOrderHold
from ilc.sim.poincare import fixed_point

THESIS_X0 = np.array([0.2, -0.4, -0.8, 2.1])
THESIS_KD_IMPULSE = np.array([[0.25, 0.0, -0.25, 0.0], [0.0, 0.25, 0.0, 0.25]])  # eq. 6.3
THESIS_KP_PD = np.array([[0.1, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0]])  # section 6.3
THESIS_KD_PD = np.ones((2, 4))  # section 6.3
REFERENCE_TS = 0.1  # section 6.3
REFERENCE_SOURCE_SLOPE = math.radians(-3.0)
REFERENCE_PD = (5.0, 1.0)  # our reference controller: Kp (N m/rad), Kd (N m s/rad), per joint


# -- section 6.1: impulses -------------------------------------------------------------------

@dataclass
class ImpulseRun:
    torques: np.ndarray  # (steps, 2): the impulse applied in each step
    post_impact: np.ndarray  # (steps, 4)
    rms_state_error: np.ndarray
    fell: bool
    fall: Optional[object]
    steps: List = field(default_factory=list)


def impulse_dilc(model, steps: int, params: Optional[dict] = None, kd: np.ndarray = THESIS_KD_IMPULSE,
                 x_star: np.ndarray = THESIS_X0, record_trajectory: bool = False,
                 progress: Optional[Callable[[int, float, float], None]] = None) -> ImpulseRun:
    """Cyclic D-ILC with one impulse per step (eqs. 6.1-6.3), from ``x0 = x*`` and ``tau = 0``."""
    params = dict(params or {})
    options = SimulationOptions(record_trajectory=record_trajectory)
    x, tau = x_star.copy(), np.zeros(model.n_u)
    e_prev = x_star - x
    torques, posts, rms, kept = [], [], [], []
    fall = None
    for k in range(steps):
        try:
            step = simulate_step(model, x, Impulse(tau), params, options, step_index=k)
        except WalkerFell as exc:
            fall = exc.fall
            break
        torques.append(tau.copy())
        x = step.x_post
        posts.append(x)
        e = x_star - x
        rms.append(float(np.sqrt(np.mean(e**2))))
        if record_trajectory:
            kept.append(step)
        tau = tau + kd @ (e - e_prev)
        e_prev = e
        if not np.all(np.isfinite(tau)):
            raise ValueError(f"D-ILC diverged at step {k}: non-finite torque")
        if progress:
            progress(k, rms[-1], float(np.linalg.norm(tau)))
    return ImpulseRun(np.array(torques).reshape(-1, model.n_u), np.array(posts).reshape(-1, model.n_x),
                      np.array(rms), fall is not None, fall, kept)


# -- sections 6.2-6.3: reference gait -----------------------------------------------------------

@dataclass
class WalkerReference:
    """A periodic flat-ground gait sampled for learning.

    ``x`` holds the states at ``0, Ts, ..., M Ts`` (the last ones past the impact are
    computed from the swing dynamics), ``u`` the ``M`` torque samples, ``x0`` the
    post-impact fixed point, ``period`` the step time and ``multipliers`` the closed-loop
    (reference controller) Floquet multipliers.
    """

    x: np.ndarray
    u: np.ndarray
    x0: np.ndarray
    period: float
    sample_time: float
    multipliers: np.ndarray
    controller: Dict

    @property
    def samples(self) -> int:
        return self.u.shape[0]


def reference_controller(model, sample_time: float = REFERENCE_TS, gains=REFERENCE_PD,
                         source_slope: float = REFERENCE_SOURCE_SLOPE, params: Optional[dict] = None):
    """The PD controller that produces the reference gait (documented choice).

    It tracks the passive gait of the ``source_slope`` downhill walker, time-indexed from the
    start of the step, on flat ground: ``u = G_flat(q_p) - G_slope(q_p) + Kp (q_p - q) +
    Kd (dq_p - dq)``. The first term is the gravity difference, which alone would make the
    flat-ground robot follow the slope gait exactly in continuous time; sampled at 0.1 s it is
    only close, and the PD terms correct it. With the default gains the closed loop has a
    stable periodic gait (multipliers about 0.51); much larger gains make it unstable at this
    sample time.
    """
    params = dict(params or {})
    slope_params = dict(params, slope=source_slope)
    passive = fixed_point(model, THESIS_X0, params=slope_params)
    h = 1e-3
    target = model.rollout(passive.state, np.zeros(model.n_u), h, int(passive.period / h) + 1500, **slope_params)
    kp, kd = gains
    k_fb = np.hstack([kp * np.eye(model.n_q), kd * np.eye(model.n_q)])

    def target_at(t):
        return target[min(int(round(t / h)), len(target) - 1)]

    def law(k, t, x):
        xr = target_at(t)
        ff = model.gravity(xr[: model.n_q], **dict(params, slope=0.0)) - model.gravity(xr[: model.n_q], **slope_params)
        return ff + k_fb @ (xr - x)

    controller = SampledFeedback(law, sample_time, model.n_u, jacobian=lambda k, t, x: -k_fb)
    return controller, passive


def make_reference(model, sample_time: float = REFERENCE_TS, gains=REFERENCE_PD, params: Optional[dict] = None
                   ) -> WalkerReference:
    """The closed-loop periodic gait of :func:`reference_controller`, found by Newton (exactly periodic)."""
    params = dict(params or {}, slope=0.0)
    controller, passive = reference_controller(model, sample_time, gains, params=params)
    fp = fixed_point(model, passive.state, controller, params=params)
    inputs = fp.step.inputs
    m = inputs.shape[0]
    x = sample_states(model, fp.state, inputs, sample_time, m, params)
    return WalkerReference(x, inputs, fp.state, fp.period, sample_time, fp.multipliers,
                           {"type": "PD + gravity-difference feedforward", "tracks": "passive gait of a -3 deg slope",
                            "kp": gains[0], "kd": gains[1], "sample_time": sample_time})


def sample_states(model, x0, inputs, ts, m, params, h_max: float = 1e-3) -> np.ndarray:
    """States at ``0, Ts, ..., m Ts`` under ZOH ``inputs`` by the swing dynamics alone (no impact)."""
    n = max(1, int(math.ceil(ts / h_max - 1e-9)))
    out = [np.asarray(x0, dtype=float)]
    for k in range(m):
        u = inputs[min(k, len(inputs) - 1)]
        out.append(model.rollout(out[-1], u, ts / n, n, **params)[-1])
    return np.array(out)


# -- one learning trial --------------------------------------------------------------------------

@dataclass
class Trial:
    """One step as a learning trial. ``x_samples`` holds the ``K' = min(K, M)`` measured sample
    states (``K`` samples started before the impact) and one more: the state at ``K' Ts``,
    measured if the step lasted that long, else computed from the swing dynamics."""

    x_samples: np.ndarray  # (min(K, M) + 1, 4)
    u_applied: np.ndarray  # (K, 2): what acted (feedforward + feedback)
    x_post: np.ndarray
    t_impact: float
    samples_before_impact: int

    @property
    def length(self) -> int:
        """Samples this trial can teach: ``min(K, M)``."""
        return len(self.x_samples) - 1


def run_trial(model, x0, u_ff: np.ndarray, reference: WalkerReference, params: dict, feedback_gain: float = 0.0,
              k_fb: Optional[np.ndarray] = None, options: SimulationOptions = SimulationOptions(),
              step_index: int = 0) -> Trial:
    """One step under feedforward samples ``u_ff`` plus ``feedback_gain * k_fb (x*(i) - x)``."""
    m, ts = reference.samples, reference.sample_time
    seen: List[np.ndarray] = []

    def law(k, t, x):
        seen.append(np.array(x))
        i = min(k, m - 1)
        u = u_ff[i].copy()
        if feedback_gain:
            u += feedback_gain * (k_fb @ (reference.x[min(k, m)] - x))
        return u

    step = simulate_step(model, x0, SampledFeedback(law, ts, model.n_u), params, options, step_index)
    applied = step.inputs
    k_seen = len(seen)  # samples started before the impact
    xs = [np.asarray(x) for x in seen[: m + 1]]
    if k_seen <= m:  # the instant k_seen * Ts lies after the impact: compute it from the swing dynamics
        n = max(1, int(math.ceil(ts / options.h - 1e-9)))
        xs.append(model.rollout(seen[-1], applied[k_seen - 1], ts / n, n, **params)[-1])
    return Trial(np.array(xs), applied, step.x_post, step.t_impact, k_seen)


# -- linearised learning loop ---------------------------------------------------------------------

def dims(n=4, p=2, q=4):
    """The plant dimensions a lifted law needs (the walker's state is measured, ``C = I``)."""
    return type("Dims", (), {"n": n, "p": p, "q": q})()


def learning_operator(model, reference: WalkerReference, kp, kd, params: Optional[dict] = None) -> np.ndarray:
    """Jacobian of one learning step ``[x0, U] -> [x0', U']`` at the reference (feedforward only).

    ``x0' = P(x0, U)`` (post-impact state; sensitivities through the compiled rollout and the
    impact, with the event-time correction) and ``U' = U + G (X* - X(x0, U))`` (eq. 6.4 lifted),
    where ``X`` are the sample states (sensitivities of the swing flow, chained per sample).
    """
    g = PDModified(kp, kd).lifted(dims(model.n_x, model.n_u, model.n_x), reference.samples).gain
    return _assemble(operator_parts(model, reference, params), g)


def operator_parts(model, reference: WalkerReference, params: Optional[dict] = None):
    """The gain-independent pieces of :func:`learning_operator`: ``([P_x, P_u], S_x, S_u)``."""
    params = dict(params or {}, slope=0.0)
    m, ts = reference.samples, reference.sample_time
    n, p = model.n_x, model.n_u
    step = simulate_step(model, reference.x0, ZeroOrderHold(reference.u, ts, after="hold"), params,
                         sensitivities=True)
    p_u = np.zeros((n, m * p))
    for j, block in enumerate(step.sensitivity.post_u):
        p_u[:, j * p:(j + 1) * p] = block
    nsub = max(1, int(math.ceil(ts / 1e-3 - 1e-9)))
    s_x = np.zeros(((m + 1) * n, n))
    s_u = np.zeros(((m + 1) * n, m * p))
    phi, gam = np.eye(n), np.zeros((n, m * p))
    s_x[:n] = phi
    for k in range(m):
        _, a, b = model.rollout_sens(reference.x[k], reference.u[k], ts / nsub, nsub, **params)
        phi, gam = a @ phi, a @ gam
        gam[:, k * p:(k + 1) * p] += b
        s_x[(k + 1) * n:(k + 2) * n], s_u[(k + 1) * n:(k + 2) * n] = phi, gam
    return np.hstack([step.sensitivity.post_x0, p_u]), s_x, s_u


def _assemble(parts, g):
    top, s_x, s_u = parts
    return np.vstack([top, np.hstack([-g @ s_x, np.eye(s_u.shape[1]) - g @ s_u])])


def spectral_radius(op: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(op))))


def multipliers_sorted(op: np.ndarray) -> np.ndarray:
    """Eigenvalues by decreasing modulus."""
    eig = np.linalg.eigvals(op)
    return eig[np.argsort(-np.abs(eig), kind="stable")]


def design_gains(model, reference: WalkerReference, params: Optional[dict] = None, mass_margin: float = 0.15,
                 start=(THESIS_KP_PD, THESIS_KD_PD), iterations: int = 4000):
    """Gains minimising the worst spectral radius of the learning operator over the nominal
    model and the models with both masses ``(1 +- mass_margin)`` (the robustness margin).

    Nelder-Mead over the 16 entries of ``Kp`` and ``Kd``, started from the section 6.3 gains
    scaled by 0.1. Returns ``(kp, kd, worst_radius, nominal_radius)``.
    """
    from scipy.optimize import minimize

    params = dict(params or {})
    variants = [params] + [dict(params, m=model.defaults["m"] * s, m_h=model.defaults["m_h"] * s)
                           for s in (1 - mass_margin, 1 + mass_margin)]
    parts = [operator_parts(model, reference, v) for v in variants]
    lift = lambda theta: PDModified(theta[:8].reshape(2, 4), theta[8:].reshape(2, 4)).lifted(
        dims(), reference.samples).gain

    def worst(theta):
        g = lift(theta)
        return max(spectral_radius(_assemble(pt, g)) for pt in parts)

    theta0 = np.concatenate([0.1 * start[0].ravel(), 0.1 * start[1].ravel()])
    res = minimize(worst, theta0, method="Nelder-Mead",
                   options={"maxiter": iterations, "maxfev": iterations, "xatol": 1e-7, "fatol": 1e-10})
    kp, kd = res.x[:8].reshape(2, 4), res.x[8:].reshape(2, 4)
    return kp, kd, float(res.fun), spectral_radius(_assemble(parts[0], lift(res.x)))


# -- the learning run -----------------------------------------------------------------------------

def slope_continuation(start: float, steps: int) -> Callable[[int], float]:
    """Ground slope ``start`` (rad) flattened linearly to 0 over ``steps`` steps, then flat."""
    def slope(k: int) -> float:
        return start * max(0.0, 1.0 - k / max(steps, 1))
    return slope


def feedback_fade(hold: int, fade: int) -> Callable[[int], float]:
    """Reference PD feedback at full strength for ``hold`` steps, then linearly to zero over ``fade``."""
    def gain(k: int) -> float:
        if k < hold:
            return 1.0
        return max(0.0, 1.0 - (k - hold) / max(fade, 1))
    return gain


@dataclass
class PDRun:
    u: np.ndarray  # (steps, M, 2) feedforward used in each step
    x0: np.ndarray  # (steps, 4) post-impact state starting each step
    rms_state_error: np.ndarray
    rms_input_error: np.ndarray
    torque_norm: np.ndarray
    feedback_gain: np.ndarray
    fell: bool = False
    fall: Optional[object] = None
    message: str = ""

    @property
    def steps_completed(self) -> int:
        return len(self.rms_state_error)


HISTORY_SCALARS = ("rms_state", "rms_input", "torque", "alpha")  # after u and x0, per row


def history_width(model, samples: int) -> int:
    """Float64 columns of one history row: ``u`` (``samples * n_u``), ``x0`` and 4 scalars."""
    return samples * model.n_u + model.n_x + len(HISTORY_SCALARS)


def pd_ilc(model, reference: WalkerReference, steps: int, kp, kd, params: Optional[dict] = None,
           u_init: Optional[np.ndarray] = None, x_init: Optional[np.ndarray] = None,
           feedback: Optional[Callable[[int], float]] = None, fb_gains=REFERENCE_PD,
           slope: Optional[Callable[[int], float]] = None, divergence_bound: float = 10.0,
           progress: Optional[Callable[[int, float, float], None]] = None,
           state: Optional[Dict] = None, on_step: Optional[Callable[[int, Dict], None]] = None) -> PDRun:
    """Modified cyclic PD-ILC (eq. 6.4) over whole steps, cyclic through the impacts.

    ``feedback(k)`` scales the reference PD feedback around ``x*(i)`` in step ``k`` (default:
    none); ``slope(k)`` sets the ground slope of step ``k`` (default: the ``params`` slope).
    ``state`` (``k``, ``x0``, ``u``, ``n_prev``, ``history``: >= ``k`` rows of
    :func:`history_width` columns) resumes a run; ``on_step(k, state)`` follows every step.
    ``state`` is one dict updated by a single ``dict.update``: at any instant (say, on
    ``KeyboardInterrupt``) it holds the last completed step, ready to checkpoint.
    """
    params = dict(params or {})
    params.setdefault("slope", 0.0)
    m, n_u, n_x = reference.samples, model.n_u, model.n_x
    laws_by_length = {}

    def law_for(length):
        if length not in laws_by_length:
            laws_by_length[length] = PDModified(kp, kd).lifted(dims(n_x, n_u, n_x), max(length, 2))
        return laws_by_length[length]

    k_fb = np.hstack([fb_gains[0] * np.eye(model.n_q), fb_gains[1] * np.eye(model.n_q)])
    if state is None:
        state = {"k": 0, "x0": reference.x0 if x_init is None else np.asarray(x_init, float),
                 "u": np.zeros((m, n_u)) if u_init is None else np.asarray(u_init, float),
                 "n_prev": m}
    rows = state["k"]
    # Preallocated (the caller checks the memory budget): no per-step Python lists.
    hist = np.empty((max(steps, rows), history_width(model, m)))
    if rows:
        hist[:rows] = np.asarray(state["history"])[:rows]
    state["history"] = hist
    x0, u = np.array(state["x0"], dtype=float), np.array(state["u"], dtype=float)
    fall, message = None, ""
    for k in range(state["k"], steps):
        alpha = feedback(k) if feedback else 0.0
        step_params = params if slope is None else dict(params, slope=slope(k))
        try:
            trial = run_trial(model, x0, u, reference, step_params, alpha, k_fb, step_index=k)
        except WalkerFell as exc:
            fall, message = exc.fall, f"the walker fell in step {k}: {exc.fall.reason} at t = {exc.fall.time:.3f} s"
            break
        length = min(trial.length, state["n_prev"])  # the shorter of two consecutive steps
        e = reference.x[: length + 1] - trial.x_samples[: length + 1]
        rms_x = float(np.sqrt(np.mean(e**2)))
        rms_u = float(np.sqrt(np.mean((reference.u - u) ** 2)))
        hist[k, : m * n_u], hist[k, m * n_u: m * n_u + n_x] = u.ravel(), x0
        hist[k, m * n_u + n_x:] = rms_x, rms_u, float(np.linalg.norm(u)), alpha
        rows = k + 1
        if not math.isfinite(rms_x) or rms_x > divergence_bound:
            message = f"learning diverged in step {k}: RMS state error {rms_x:.3g}"
            break
        if length >= 2:
            u = u.copy()
            u[:length] = law_for(length).update(u[:length].ravel(), e.ravel()).reshape(length, n_u)
        x0 = trial.x_post
        state.update(k=k + 1, x0=x0, u=u, n_prev=trial.length)
        if progress:
            progress(k, rms_x, float(np.linalg.norm(u)))
        if on_step:
            on_step(k, state)
    used = hist[:rows]  # copies, so that the preallocated rows can be freed
    return PDRun(used[:, : m * n_u].reshape(rows, m, n_u).copy(),
                 used[:, m * n_u: m * n_u + n_x].copy(),
                 *(used[:, m * n_u + n_x + i].copy() for i in range(len(HISTORY_SCALARS))),
                 fall is not None, fall, message)


def input_block_radii(op: np.ndarray, n_x: int, p: int) -> List[float]:
    """Spectral radius of the input-error block restricted to each input's samples (ankle, hip)."""
    block = op[n_x:, n_x:]
    out = []
    for j in range(p):
        idx = np.arange(j, block.shape[0], p)
        out.append(spectral_radius(block[np.ix_(idx, idx)]))
    return out


def learning_converges(model, reference: WalkerReference, kp, kd, fraction: float, steps: int = 600,
                       tol: float = 1e-8, params: Optional[dict] = None) -> bool:
    """Does learning from ``(1 - fraction) u*`` (feedforward only, flat ground, from ``x*(1)``)
    reach an RMS state error below ``tol`` within ``steps``, without a fall or divergence?"""
    run = pd_ilc(model, reference, steps, kp, kd, params, u_init=(1.0 - fraction) * reference.u)
    return bool(not run.fell and not run.message and run.rms_state_error[-1] < tol)


def torque_basin(model, reference: WalkerReference, kp, kd, steps: int = 600, resolution: float = 1 / 64,
                 params: Optional[dict] = None) -> float:
    """The largest initial torque error (fraction of ``u*``) from which learning converges, by bisection."""
    lo, hi = 0.0, 1.0
    if learning_converges(model, reference, kp, kd, hi, steps, params=params):
        return hi
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if learning_converges(model, reference, kp, kd, mid, steps, params=params):
            lo = mid
        else:
            hi = mid
    return lo
