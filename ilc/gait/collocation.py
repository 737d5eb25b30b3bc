"""The gait NLP: Hermite-Simpson collocation of every phase, joined by the generated resets.

Decision variables per phase ``j`` (in cycle order from the phase after the heel strike):
knot states ``X_j`` (``n_x x (N + 1)``), midpoint states ``Xm_j`` (``n_x x N``), one torque
per interval ``U_j`` (``n_u x N``, held constant: the replay applies it as
:class:`ilc.sim.inputs.PiecewiseConstant`) and the phase duration ``T_j``. Constraints:

* collocation defects of the phase's generated dynamics ``f(x, u, params)`` on every interval
  (``h = T_j / N``): ``Xm = (X_k + X_k+1)/2 + h/8 (f_k - f_k+1)``,
  ``X_k+1 = X_k + h/6 (f_k + 4 f_m + f_k+1)``;
* each phase ends on its event's guard (``g(X_N) = 0``), stays on the armed side of it before
  (``-direction * g >= 0`` at the interior knots; the heel strike's guard is the swing foot's
  height, below) and is armed, as the simulator arms it, by the last interior knot (the
  arming value of ``phase_monitor_*``, or the swing foot ahead by ``1e-3 l``);
* in every phase the swing foot clears ``clearance`` once it is ahead of the stance foot
  (behind it, the legs are taken to retract, docs/conventions.md); no joint turns over
  (``|q| <= pi``);
* the next phase starts at the event's reset of the end state (the generated ``impact*``), and
  the first phase starts at the heel-strike reset of the last phase's end (periodicity);
* the targets, the stance foot's normal force ``>= 0`` and friction cone at every knot (from
  the centre-of-mass acceleration, ``F = m (a_com - g)``), the hip above half its upright
  height (where the simulator calls a fall), torque limits.

Nothing is re-derived: every model quantity is a generated CasADi function, differentiated by
CasADi (exact Hessians for IPOPT).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ilc.errors import InputError
from ilc.sim.multiphase import HEEL_STRIKE, first_phase
from ilc.sim.steps import SimulationOptions

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

COT_REGULARISATION = 1e-3  # weight of the torque-squared term in the cost-of-transport cost
ARM_MARGIN = 1e-4  # armed strictly, as the simulator's latch needs
SCUFF_SLOPE = 10.0  # behind the stance foot the foot may dip by 10 x its distance behind


def cycle_order(model: WalkerModel) -> list[dict]:
    """The phases in the order a step visits them, from the phase after the heel strike."""
    by_name = {ph["name"]: ph for ph in model.cycle}
    order, name = [], first_phase(model)
    while True:
        phase = by_name[name]
        order.append(phase)
        if len(phase["events"]) != 1:
            raise InputError(f"phase {name!r}: gait optimisation needs one event per phase")
        event = phase["events"][0]
        if event["name"] == HEEL_STRIKE:
            return order
        name = event["next_phase"]
        if len(order) > len(by_name):
            raise InputError(f"model {model.name!r}: the cycle never reaches the heel strike")


# Expanding the NLP to SX makes IPOPT's evaluations 4-5x faster for small walkers, but its
# graph grows by megabytes per interval for large ones (RABBIT: 6 MB per interval, no faster).
EXPAND_MAX_COORDINATES = 3


def expand_graphs(model: WalkerModel) -> bool:
    """Whether the NLP's CasADi graphs are expanded to scalar form (few coordinates only)."""
    return model.n_q <= EXPAND_MAX_COORDINATES


def memory_estimate(model: WalkerModel, options) -> float:
    """Bytes the NLP needs, roughly (measured: kneed walker expanded 2.5 MB per interval,
    RABBIT unexpanded 75 MB in all), for the budget check before building it."""
    per_interval = 3e6 if expand_graphs(model) else 3e5
    return 1e8 + per_interval * options.intervals * len(cycle_order(model))


def coordinate_index(model: WalkerModel, name: str) -> int:
    """The index of the coordinate ``name`` in ``model.coordinates``.

    Raises
    ------
    InputError
        If the model has no such coordinate (named in a joint limit).
    """
    if name not in model.coordinates:
        raise InputError(
            f"joint limits: {model.name} has no coordinate {name!r}; "
            f"coordinates: {', '.join(model.coordinates)}"
        )
    return model.coordinates.index(name)


def _smooth_min0(v, eps=1e-4):
    """``min(0, v)``, smoothed over ``eps``."""
    return (v - ca.sqrt(v * v + eps * eps)) / 2


@dataclass
class PhaseVariables:
    """The decision variables of one phase: knot states ``X`` (n_x, N+1), midpoint states
    ``Xm`` (n_x, N), torques ``U`` (n_u, N) and duration ``T``, ending at ``event``."""

    name: str
    event: str
    X: ca.MX
    Xm: ca.MX
    U: ca.MX
    T: ca.MX


class GaitNLP:
    """The collocation NLP of one walker, parameters and targets (see the module docstring).

    ``opti`` is a :class:`casadi.Opti`; :meth:`set_guess` and :meth:`solve` use it. ``phases``
    holds the decision variables per phase.
    """

    def __init__(self, model: WalkerModel, params: dict[str, float], targets, options):
        self.model, self.targets, self.options = model, targets, options
        self.params = model.params(**params)
        p = ca.DM(model.param_vector(**params))
        fn = model.casadi_function
        nx, nu, nq = model.n_x, model.n_u, model.n_q
        N = options.intervals
        opti = ca.Opti()
        self.opti = opti
        self.expand = expand_graphs(model)
        self.phases: list[PhaseVariables] = []
        com, mass = fn("center_of_mass"), float(fn("total_mass")(p))
        self.mass = mass
        g, slope = self.params["g"], self.params["slope"]
        gravity = ca.DM([-g * np.sin(slope), -g * np.cos(slope)])  # docs/conventions.md
        qs, dqs, us = ca.MX.sym("q", nq), ca.MX.sym("dq", nq), ca.MX.sym("u", nu)
        xs = ca.vertcat(qs, dqs)
        input_matrix = fn("input_matrix")
        joint_rates = ca.Function("w", [xs], [input_matrix(qs, p).T @ dqs])
        self.joint_rates = joint_rates
        # The simulator's own fall height and least step (SimulationOptions.limits).
        _, min_step, min_hip = SimulationOptions().limits(model, self.params)
        torque_cost, work_cost = 0, 0
        for phase in cycle_order(model):
            event = phase["events"][0]
            X, Xm = opti.variable(nx, N + 1), opti.variable(nx, N)
            U, T = opti.variable(nu, N), opti.variable()
            opti.subject_to(opti.bounded(0.02, T, 5.0))
            h = T / N
            dyn = fn(phase["dynamics"])
            f = dyn.map(N)
            f0 = f(X[:, :N], U, p)
            f1 = f(X[:, 1:], U, p)
            opti.subject_to(Xm == (X[:, :N] + X[:, 1:]) / 2 + h / 8 * (f0 - f1))
            fm = f(Xm, U, p)
            opti.subject_to(X[:, 1:] == X[:, :N] + h / 6 * (f0 + 4 * fm + f1))
            # Ground reaction at the stance foot, at every knot (its torque: the one after it).
            acc = dyn(xs, us, p)[nq:]
            jac = ca.jacobian(com(qs, p), qs)
            a_com = jac @ acc + ca.jacobian(jac @ dqs, qs) @ dqs
            force = ca.Function("F", [xs, us], [mass * (a_com - gravity)]).map(N + 1)
            forces = force(X, ca.horzcat(U, U[:, -1]))
            opti.subject_to(forces[1, :] >= 0)
            mu = options.friction
            opti.subject_to(opti.bounded(-mu * forces[1, :], forces[0, :], mu * forces[1, :]))
            # The hip stays above the simulator's fall height (half its upright height).
            hips = fn("hip_position").map(N + 1)(X[:nq, :], p)
            opti.subject_to(hips[1, :] >= min_hip)
            for name, (lo, hi) in (options.joint_limits or {}).items():
                i = coordinate_index(model, name)
                opti.subject_to(opti.bounded(lo, ca.vec(ca.horzcat(X[i, :], Xm[i, :])), hi))
            if options.torque_limit is not None:
                limit = options.torque_limit
                opti.subject_to(opti.bounded(-limit, ca.vec(U), limit))
            # The swing foot clears the ground once ahead of the stance foot, in every phase.
            foot = fn("swing_foot").map(N - 1)(X[:nq, 1:N], p)
            opti.subject_to(
                foot[1, :] >= options.clearance + SCUFF_SLOPE * _smooth_min0(foot[0, :])
            )
            # The event: on its guard at the end, on the armed side before, and armed (as the
            # simulator arms it) by the last interior knot.
            guard = fn(event["functions"]["guard"])
            opti.subject_to(guard(X[:, N], p) == 0)
            if event["name"] != HEEL_STRIKE:
                inside = guard.map(N - 1)(X[:, 1:N], p) * (-event["direction"])
                opti.subject_to(inside >= 0)
            if phase["monitor"] is not None:
                arm = fn(phase["monitor"])(X[:, N - 1], p)[2]
            else:  # one-phase walkers: the heel strike arms with the swing foot ahead
                arm = fn("swing_foot")(X[:nq, N - 1], p)[0]
            threshold = min_step if event["name"] == HEEL_STRIKE else 0.0
            opti.subject_to(arm >= threshold + ARM_MARGIN)
            # No joint turns over.
            opti.subject_to(opti.bounded(-np.pi, ca.vec(X[:nq, :]), np.pi))
            torque_cost = torque_cost + h * ca.sumsqr(U)
            if options.cost == "cost-of-transport":
                # Slacks P >= u w, P >= 0 at the start, middle and end of every interval
                # (Simpson's weights): positive work cannot hide between sample points.
                rate = joint_rates.map(N)
                work = 0
                for states, weight in ((X[:, :N], 1), (Xm, 4), (X[:, 1:], 1)):
                    power = opti.variable(nu, N)
                    opti.subject_to(ca.vec(power) >= 0)  # (matrix inequalities: not elementwise)
                    opti.subject_to(ca.vec(power - U * rate(states)) >= 0)
                    work = work + weight * ca.sum1(ca.sum2(power))
                work_cost = work_cost + h / 6 * work
            self.phases.append(PhaseVariables(phase["name"], event["name"], X, Xm, U, T))
        # Resets between phases and periodicity through the heel strike.
        for cur, nxt in zip(self.phases, self.phases[1:] + self.phases[:1], strict=True):
            impact = fn(
                next(
                    e["functions"]["impact"]
                    for ph in model.cycle
                    for e in ph["events"]
                    if e["name"] == cur.event
                )
            )
            opti.subject_to(nxt.X[:, 0] == impact(cur.X[:, -1], p))
        self.period = sum(ph.T for ph in self.phases)
        self.step_length = fn("swing_foot")(self.phases[-1].X[:nq, -1], p)[0]
        if targets.period is not None:
            opti.subject_to(self.period == targets.period)
        if targets.step_length is not None:
            opti.subject_to(self.step_length == targets.step_length)
        if targets.speed is not None:
            opti.subject_to(self.step_length == targets.speed * self.period)
            opti.subject_to(self.step_length >= 0.05)
        if options.cost == "torque-squared":
            cost = torque_cost / self.period
        else:  # a little torque-squared keeps the optimum away from bang-bang torques
            cost = (work_cost + COT_REGULARISATION * torque_cost) / (mass * g * self.step_length)
        self.cost = cost
        opti.minimize(cost)
        opti.solver(
            "ipopt",
            {"print_time": False, "ipopt.sb": "yes", "expand": self.expand},
            {
                "print_level": 0,
                "max_iter": options.max_iter,
                "tol": options.tol,
                "constr_viol_tol": 1e-10,
            },
        )

    # -- guesses and solutions -----------------------------------------------------------
    def set_guess(self, phases: list[dict[str, np.ndarray]]) -> None:
        """``phases[j]``: ``X`` (n_x, N+1), ``Xm`` (n_x, N), ``U`` (n_u, N), ``T`` (s)."""
        for var, guess in zip(self.phases, phases, strict=False):
            for key in ("X", "Xm", "U", "T"):
                self.opti.set_initial(getattr(var, key), guess[key])

    def functions(self):
        """``(f, g)``: the cost and the constraints as CasADi functions of the decision vector
        (for checks: their AD gradients against finite differences)."""
        x = self.opti.x
        return ca.Function("f", [x], [self.opti.f]), ca.Function("g", [x], [self.opti.g])
