"""Beyond the thesis: a periodic gait of the five-link RABBIT on flat ground.

RABBIT (Chevallereau et al. 2003; ``generated.five_link``) has no passive gait: with its
motors off it falls. Here it walks under a controller in the spirit of hybrid zero dynamics
(virtual constraints, but plain PD on the constraint errors instead of exact feedback
linearisation). Its periodic gait is found by Newton through the step map with the controller
in the loop (the map's Jacobian needs the controller's ``du/dx``, given analytically), and
checked: stability, torques, the no-slip assumption of the pinned stance foot.

The controller (:class:`VirtualConstraintPD`)
---------------------------------------------
The phase variable is the stance tibia angle ``q1``; it decreases monotonically over a step.
``s = (q1 - q1+) / (q1- - q1+)``, with ``q1+ = alpha - k0/2`` and ``q1- = -alpha - k0/2``, runs
from 0 to 1 while the stance *virtual leg* (the line from the stance foot to the hip, angle
``q1 + q2/2`` from the vertical, tibia and femur being equally long) sweeps from ``+alpha`` to
``-alpha``. The four actuated coordinates follow ``h(q1) = (q2d, q3d, q4d, q5d)``:

- ``q2d = k0``: the stance knee held slightly bent, away from the straight-knee singularity;
  the stance virtual leg then has a fixed length;
- ``q3d = torso - q1 - k0``: the torso's absolute angle ``q1 + q2 + q3`` held at ``torso``;
- ``q5d = -k0 - A b(s)``: the swing knee bent like the stance knee, plus a bump ``b(s) =
  c s^p (1 - s)`` (``c`` scales its peak to 1; ``s`` clipped to [0, 1]) that shortens the swing
  leg for foot clearance;
- ``q4d = phi - q1 - k0`` with ``phi = -(q1 + k0/2) - q5d/2``: the swing femur's absolute angle
  chosen so that the swing virtual leg (hip to swing foot) mirrors the stance one.

The actuated rows get ``tau_a = -Kp (q_a - h) - Kd (dq_a - h'(q1) dq1)`` and the motors
``u = B_a^-1 tau_a``, with ``B_a`` the actuated rows of the model's input matrix; ``u`` is
computed once per sample and held (zero-order hold).

Why these settings (chosen by hand, not optimised)
--------------------------------------------------
- ``k0 = 0.15`` rad: the stance knee off its singularity, the virtual leg still 0.798 m long.
- ``torso = -0.06`` rad: the torso, the heaviest link, leans slightly forward, into the step.
- ``alpha = 0.26`` rad: a nominal step of ``2 (0.798 m) sin(alpha) = 0.41 m`` (0.37 m walked).
- ``A = 0.5``, ``p = 2.5``: the bump is flat at ``s = 0`` (``p > 1``: no knee demand jumps
  after the impact), peaks at ``s = p/(p + 1) = 0.71`` and falls with slope ``-c`` at ``s = 1``:
  the straightening knee brings the foot down through the ground at a nonzero rate (no
  grazing heel strike).
- ``Kp = 300, Kd = 30`` (``150, 15`` on the swing knee, whose own inertia, about 0.38 kg m^2 at
  the gait, is the smallest): with the diagonal inertias at the gait (about 2 kg m^2 for the
  torso and swing hip) the loops close at 12-20 rad/s with damping ratios 0.6-1.
- 2 ms samples: short against those loops and the 0.9 s step; two 1 ms RK4 steps each.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np

from generated import five_link
from ilc import plots
from ilc.core.differences import central_differences
from ilc.experiments.records import Record, record
from ilc.plots.animation import animate_walk
from ilc.plots.joints import joint_phase_portraits
from ilc.sim.hybrid import SimulationOptions, Step, WalkResult, walk
from ilc.sim.inputs import SampledFeedback
from ilc.sim.poincare import FixedPoint, fixed_point

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = ["PARAMS", "VirtualConstraintPD", "five_link_gait_study", "ground_reaction"]

SECTION = "five-link RABBIT"
PARAMS: dict[str, float] = {"slope": 0.0}  # flat ground; RABBIT's masses and lengths
STANCE_KNEE = 0.15  # k0 (rad): stance-knee flexion, also the swing knee's at the step's ends
TORSO_ANGLE = -0.06  # rad: the torso's absolute angle (negative: leaning forward)
LEG_SWEEP = 0.26  # alpha (rad): the virtual stance leg sweeps from +alpha to -alpha
BUMP_HEIGHT = 0.5  # A (rad): the swing knee's extra flexion at the bump's peak
BUMP_POWER = 2.5  # p: the bump s^p (1 - s), skewed late
KP = (300.0, 300.0, 300.0, 150.0)  # on (q2, q3, q4, q5), N m / rad
KD = (30.0, 30.0, 30.0, 15.0)  # N m s / rad
SAMPLE_TIME = 0.002  # s
MOTOR_LIMIT = 150.0  # N m: the bound the peak torques are checked against
SETTLE_STEPS = 15  # steps walked from the crude guess before Newton
RECORD = SimulationOptions(record_trajectory=True)


class VirtualConstraintPD:
    """Virtual constraints ``q_a = h(q1)`` on RABBIT's actuated coordinates, enforced by PD.

    Parameters
    ----------
    model : generated walker model, optional
        The five-link walker (default ``generated.five_link``); its ``input_matrix`` gives
        ``B`` (5 x 4), which must not depend on the configuration.
    params : dict, optional
        Model parameters for ``input_matrix``.
    k0, torso, alpha, bump, power : float, optional
        The gait settings (module docstring): stance-knee flexion, torso angle, virtual-leg
        sweep, swing-knee bump height and power.
    kp, kd : sequence of 4 floats, optional
        PD gains on ``(q2, q3, q4, q5)``.
    sample_time : float, optional
        The zero-order-hold sample time of :meth:`step_input` (s).

    Raises
    ------
    ValueError
        If ``B`` depends on the configuration (the analytic Jacobian assumes it does not), or
        its actuated rows are singular.
    """

    def __init__(
        self,
        model: WalkerModel = five_link,
        params: dict | None = None,
        k0: float = STANCE_KNEE,
        torso: float = TORSO_ANGLE,
        alpha: float = LEG_SWEEP,
        bump: float = BUMP_HEIGHT,
        power: float = BUMP_POWER,
        kp: Sequence[float] = KP,
        kd: Sequence[float] = KD,
        sample_time: float = SAMPLE_TIME,
    ):
        params = dict(params or {})
        n_q, n_u = model.n_q, model.n_u

        def b_of(q):
            return np.asarray(model.input_matrix(q, **params), dtype=float).reshape(n_q, n_u)

        b = b_of(np.zeros(n_q))
        if not np.allclose(b, b_of(np.linspace(-0.4, 0.5, n_q)), rtol=0.0, atol=1e-12):
            raise ValueError("VirtualConstraintPD needs a configuration-independent B(q)")
        #: ndarray, shape (4, 4): ``B_a^-1``, motor torques from actuated-row torques.
        self.actuation = np.linalg.inv(b[1:, :])
        self.k0, self.torso, self.alpha = float(k0), float(torso), float(alpha)
        self.bump_height, self.power = float(bump), float(power)
        self.kp, self.kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
        self.sample_time = float(sample_time)
        self.q1_start = alpha - k0 / 2  # s = 0
        self.q1_end = -alpha - k0 / 2  # s = 1
        self.ds_dq1 = 1.0 / (self.q1_end - self.q1_start)
        peak = power / (power + 1.0)
        self.bump_scale = 1.0 / (peak**power * (1.0 - peak))

    def phase(self, q1: float) -> float:
        """The phase ``s`` (0 at the step's start, 1 at the nominal heel strike), unclipped."""
        return (q1 - self.q1_start) * self.ds_dq1

    def bump(self, q1: float) -> tuple[float, float, float]:
        """``b`` and its first and second derivatives in ``q1`` (zero outside ``0 < s < 1``)."""
        s, p, c, ds = self.phase(q1), self.power, self.bump_scale, self.ds_dq1
        if not 0.0 < s < 1.0:
            return 0.0, 0.0, 0.0
        b = c * s**p * (1 - s)
        db = c * (p * s ** (p - 1) * (1 - s) - s**p) * ds
        ddb = c * (p * (p - 1) * s ** (p - 2) - (p + 1) * p * s ** (p - 1)) * ds**2
        return b, db, ddb

    def desired(self, q1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``h(q1)``, ``h'(q1)``, ``h''(q1)``, each shape (4,), for ``(q2, q3, q4, q5)``."""
        k0, a = self.k0, self.bump_height
        b, db, ddb = self.bump(q1)
        q5, d5, dd5 = -k0 - a * b, -a * db, -a * ddb
        phi = -(q1 + k0 / 2) - q5 / 2  # the swing femur's absolute angle
        h = np.array([k0, self.torso - q1 - k0, phi - q1 - k0, q5])
        dh = np.array([0.0, -1.0, -2.0 - d5 / 2, d5])
        ddh = np.array([0.0, 0.0, -dd5 / 2, dd5])
        return h, dh, ddh

    def law(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """Motor torques ``u``, shape (4,), at state ``x`` (10,); ``k``, ``t`` are unused."""
        q, dq = x[:5], x[5:]
        h, dh, _ = self.desired(q[0])
        tau = -self.kp * (q[1:] - h) - self.kd * (dq[1:] - dh * dq[0])
        return self.actuation @ tau

    def jacobian(self, k: int, t: float, x: np.ndarray) -> np.ndarray:
        """``du/dx``, shape (4, 10), of :meth:`law` at ``x``."""
        _, dh, ddh = self.desired(x[0])
        dtau = np.zeros((4, 10))
        dtau[:, 1:5] = -np.diag(self.kp)
        dtau[:, 6:10] = -np.diag(self.kd)
        dtau[:, 0] = self.kp * dh + self.kd * ddh * x[5]
        dtau[:, 5] = self.kd * dh
        return self.actuation @ dtau

    def jacobian_error(self, states: np.ndarray, eps: float = 1e-6) -> float:
        """Largest entry of :meth:`jacobian` minus central differences of :meth:`law` (step
        ``eps``), over the rows of ``states`` (shape ``(K, 10)``)."""
        gaps = []
        for x in np.atleast_2d(states):
            fd = central_differences(lambda z: self.law(0, 0, z), x, eps)
            gaps.append(np.max(np.abs(fd - self.jacobian(0, 0, x))))
        return float(max(gaps))

    def step_input(self) -> SampledFeedback:
        """The law as a per-step input (same every step), with its Jacobian."""
        return SampledFeedback(self.law, self.sample_time, n_u=4, jacobian=self.jacobian)

    def guess(self, dq1: float = -1.0) -> np.ndarray:
        """A crude post-impact state, shape (10,): on the constraints at ``s = 0``, with the
        stance tibia turning at ``dq1`` (rad/s) and the others following ``h'``."""
        h, dh, _ = self.desired(self.q1_start)
        return np.r_[self.q1_start, h, dq1, dh * dq1]


def ground_reaction(model: WalkerModel, step: Step, params: dict) -> tuple[np.ndarray, np.ndarray]:
    """The force of the ground on the stance foot over a recorded step, ``m (a_com - g)``.

    The centre of mass's acceleration is a central second difference of
    ``model.center_of_mass`` along the trajectory, taken only where the two intervals are equal
    (not at the located heel strike). Ground frame: ``x`` along the ground, ``y`` its normal;
    gravity is ``(-g sin slope, -g cos slope)``.

    Returns
    -------
    t : ndarray, shape (M,)
        The times of the differences' middle samples (s).
    force : ndarray, shape (M, 2)
        Tangential and normal force (N).
    """
    full = model.params(**params)
    g, slope = full["g"], full["slope"]
    com = np.asarray(model.center_of_mass(step.x[:, : model.n_q], **params), dtype=float)
    dt = np.diff(step.t)
    even = np.abs(dt[:-1] - dt[1:]) < 1e-12
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / (dt[:-1, None] ** 2)
    gravity = np.array([-g * np.sin(slope), -g * np.cos(slope)])
    force = float(model.total_mass(**params)) * (acc[even] - gravity)
    return step.t[1:-1][even], force


def _torque_figure(step: Step, t_force, force, weight: float, path: Path) -> Path:
    """Motor torques (held samples) and the stance-foot force over one periodic step."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.6), sharex=True)
    u = step.inputs
    edges = np.minimum(SAMPLE_TIME * np.arange(len(u) + 1), step.t_impact)
    for i, name in enumerate(five_link.input_names):
        top.stairs(u[:, i], edges, label=name.removeprefix("u_").replace("_", " "), lw=1.2)
    top.set_ylabel("motor torque (N m)")
    top.set_title("RABBIT: one step of the periodic gait")
    top.legend(loc="best", fontsize=8, ncol=2)
    top.grid(alpha=0.3)
    bottom.plot(t_force, force[:, 1], label="normal")
    bottom.plot(t_force, force[:, 0], label="tangential")
    bottom.axhline(weight, color="k", ls="--", lw=1.0, label="weight m g")
    bottom.axhline(0.0, color="k", lw=0.5)
    xlabel, ylabel = "time in the step t (s)", "force on the stance foot (N)"
    return plots.finish(fig, bottom, path, "", xlabel, ylabel)


def _distances(result: WalkResult, x_star: np.ndarray) -> np.ndarray:
    """Max-norm distance of every post-impact state of ``result`` from ``x_star``; ``inf`` on
    a fall."""
    d = [np.max(np.abs(st.x_post - x_star)) for st in result.steps]
    return np.array(d + [np.inf] * bool(result.fell))


def five_link_gait_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """RABBIT's controlled gait on flat ground: fixed point, stability, torques, ground force.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Walk 6 steps instead of 20 from the gait and from the kicked start.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    model, params, fig_dir = five_link, dict(PARAMS), Path(fig_dir)
    run = _walk_the_gait(params, 6 if quick else 20)
    t_force, force = ground_reaction(model, run.step, params)
    weight = float(model.total_mass(**params)) * model.params(**params)["g"]
    title = f"RABBIT, flat ground: {min(4, run.steps)} steps of the controlled gait"
    last = WalkResult(run.gait.steps[-4:])
    plots.stick_diagram(model, last, params, fig_dir / "fig_walkers_4_rabbit_stick.png", title)
    title = "RABBIT: every joint, from the gait with its rates 5 % faster"
    joint_phase_portraits(model, run.kicked, fig_dir / "fig_walkers_5_rabbit_joints.png", title)
    _torque_figure(run.step, t_force, force, weight, fig_dir / "fig_walkers_6_rabbit_torques.png")
    last = WalkResult(run.gait.steps[-(2 if quick else 3) :])
    animate_walk(model, last, params, fig_dir / "anim_walkers_rabbit.gif", "RABBIT")
    return _gait_records(run, params) + _walk_records(run, force, weight)


@dataclass(frozen=True)
class _Run:
    """RABBIT's controller and gait, the walks from it and from a kicked start."""

    ctrl: VirtualConstraintPD
    fp: FixedPoint
    gait: WalkResult  # ``steps`` steps from the fixed point, recorded
    kick: np.ndarray  # the kicked start, shape (10,)
    kicked: WalkResult  # ``steps`` steps from it, recorded
    steps: int

    @property
    def step(self) -> Step:
        """The periodic step, recorded."""
        return self.gait.steps[0]


def _walk_the_gait(params: dict, n: int) -> _Run:
    """Settle from the crude guess, find the fixed point, and walk ``n`` steps from it and from
    it with every rate 5 % faster."""
    model = five_link
    ctrl = VirtualConstraintPD(model, params)
    law = ctrl.step_input()
    settle = walk(model, ctrl.guess(), SETTLE_STEPS, inputs=law, params=params)
    fp = fixed_point(model, settle.steps[-1].x_post, law, params, tol=1e-12)
    gait = walk(model, fp.state, n, inputs=law, params=params, options=RECORD)
    kick = fp.state * np.r_[np.ones(5), 1.05 * np.ones(5)]  # every rate 5 % faster
    kicked = walk(model, kick, n, inputs=law, params=params, options=RECORD)
    return _Run(ctrl, fp, gait, kick, kicked, n)


def _rec(quantity: str, value: Any, **checked: Any) -> Record:
    return record(f"RABBIT: {quantity}", SECTION, None, value, **checked)


def _gait_records(run: _Run, params: dict) -> list[Record]:
    """The gait: residual, stability, period and step length, torques, controller Jacobian."""
    model, ctrl, fp, step = five_link, run.ctrl, run.fp, run.step
    pre, start = step.x_pre[:5], fp.state[:5]
    foot_x = float(model.swing_foot(pre, **params)[0])
    hip = model.hip_position(pre, **params) - model.hip_position(start, **params)
    peak = np.max(np.abs(step.inputs), axis=0)
    jac_gap = ctrl.jacobian_error(step.x[np.array([1, 2, 3]) * len(step.x) // 4])
    mult, lead = np.abs(fp.multipliers), complex(np.round(fp.multipliers[0], 3)) + 0j
    nominal = -float(model.swing_foot(ctrl.guess()[:5], **params)[0])  # feet apart at s = 0
    return [
        _rec(
            "fixed point residual",
            fp.residual,
            check=fp.residual <= 1e-10,
            what="Newton through the controlled step map converged: ||P(x) - x|| <= 1e-10",
            note=f"{SETTLE_STEPS} steps from a crude guess, then {fp.iterations} Newton iterations",
        ),
        _rec(
            "spectral radius of the step map",
            round(fp.spectral_radius, 6),
            check=fp.stable,
            what="the controlled gait is stable: every multiplier inside the unit circle",
            note=(
                f"the largest {lead.real:.3f}{lead.imag:+.3f}i; the next "
                f"in modulus {mult[1]:.3f}; {int(np.sum(mult < 1e-10))} are below 1e-10"
            ),
        ),
        _rec(
            "period (s) and step length (m)",
            [round(fp.period, 6), round(fp.step_length, 6)],
            check=(
                fp.period > 0
                and fp.step_length > 0
                and abs(fp.step_length - foot_x) < 1e-12
                and abs(hip[0] - fp.step_length) < 1e-9
            ),
            what=(
                "positive; the step length is the swing foot's x at heel strike, and the hip "
                "advances by exactly it over the step"
            ),
            note=(
                f"{fp.step_length / fp.period:.3f} m/s; the constraints' nominal step (both "
                f"feet down at s = 0 and 1) is 2 r sin(alpha) = {nominal:.3f} m"
            ),
        ),
        _rec(
            "peak |torque| per motor over the step (N m)",
            [round(float(v), 2) for v in peak],
            check=bool(np.all(peak < MOTOR_LIMIT)),
            what=f"every motor below {MOTOR_LIMIT:g} N m",
            note=", ".join(model.input_names) + " (fig_walkers_6)",
        ),
        _rec(
            "controller du/dx against finite differences",
            jac_gap,
            check=jac_gap < 1e-6,
            what="the analytic 4 x 10 Jacobian vs central differences, at 3 states of the step",
            note="Newton's step-map Jacobian chains it through every 2 ms sample",
        ),
    ]


def _walk_records(run: _Run, force: np.ndarray, weight: float) -> list[Record]:
    """The walks: from the gait, from the kicked start; the phase variable; the ground force
    (``force``: tangential and normal, shape (samples, 2))."""
    fp, gait, kick, n, step = run.fp, run.gait, run.kick, run.steps, run.step
    friction = float(np.max(np.abs(force[:, 0] / force[:, 1])))
    drift = float(np.max(_distances(gait, fp.state)))
    dev0, devs = float(np.max(np.abs(kick - fp.state))), _distances(run.kicked, fp.state)
    rate = float(devs[-1] / devs[-2]) if len(devs) > 1 else np.inf  # ~ the spectral radius
    dq1_max = float(np.max(step.x[:, 5]))
    return [
        _rec(
            "steps walked from the fixed point",
            len(gait.steps),
            check=not gait.fell and len(gait.steps) == n and drift < 1e-8,
            what=f"all {n} steps, post-impact states within 1e-8 of the gait",
            note=f"largest drift {drift:.1e} (fig_walkers_4, anim_walkers_rabbit)",
        ),
        _rec(
            "distance to the gait after a 5 % faster start, last step's ratio",
            [float(devs[-1]), round(rate, 4)],
            check=np.isfinite(devs[-1])
            and devs[-1] < dev0
            and abs(rate - fp.spectral_radius) < 0.05,
            what=(
                f"after {n} steps from every rate x1.05, closer than the start ({dev0:.3f}); the "
                "distance shrinks per step by the spectral radius (+-0.05)"
            ),
            note=(
                f"max-norm of post-impact state minus the gait's; largest {np.max(devs):.3f} "
                f"after step {int(np.argmax(devs)) + 1} (fig_walkers_5)"
            ),
        ),
        _rec(
            "phase variable rate dq1, largest over the step (rad/s)",
            round(dq1_max, 6),
            check=dq1_max < 0,
            what="q1 decreases throughout the step: a valid phase variable",
            note="the constraints h(q1) are followed forward in q1 only",
        ),
        _rec(
            "stance-foot normal force over the step, min and max (N)",
            [round(float(force[:, 1].min()), 1), round(float(force[:, 1].max()), 1)],
            check=bool(np.all(force[:, 1] > 0)),
            what="the ground pushes on the pinned stance foot throughout: it does not lift off",
            note=(
                f"m (a_com - g) by second differences of the COM; weight {weight:.0f} N; "
                f"max |tangential/normal| {friction:.3f} (fig_walkers_6)"
            ),
        ),
    ]
