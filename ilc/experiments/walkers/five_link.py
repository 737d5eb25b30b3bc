"""Beyond the thesis: a periodic gait of the five-link RABBIT on flat ground.

RABBIT (Chevallereau et al. 2003; ``generated.five_link``) has no passive gait: with its
motors off it falls. Here it walks under a controller in the spirit of hybrid zero dynamics
(virtual constraints, but plain PD on the constraint errors instead of exact feedback
linearisation). Its periodic gait is found by Newton through the step map with the controller
in the loop (the map's Jacobian needs the controller's ``du/dx``, given analytically), and
checked: stability, torques, the no-slip assumption of the pinned stance foot.

The controller and its settings are in :mod:`ilc.experiments.walkers.virtual_constraints`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np

from generated import five_link
from ilc import plots
from ilc.experiments.records import Record, record
from ilc.experiments.walkers.virtual_constraints import SAMPLE_TIME, VirtualConstraintPD
from ilc.plots.animation import animate_walk
from ilc.plots.joints import joint_phase_portraits
from ilc.sim.hybrid import SimulationOptions, Step, WalkResult, walk
from ilc.sim.poincare import FixedPoint, fixed_point

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

__all__ = ["PARAMS", "five_link_gait_study", "ground_reaction"]

SECTION = "five-link RABBIT"
PARAMS: dict[str, float] = {"slope": 0.0}  # flat ground; RABBIT's masses and lengths
MOTOR_LIMIT = 150.0  # N m: the bound the peak torques are checked against
SETTLE_STEPS = 15  # steps walked from the crude guess before Newton
RECORD = SimulationOptions(record_trajectory=True)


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
