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
        self._p = ca.DM(model.param_vector(**params))
        self._fn = fn = model.casadi_function
        self.opti = ca.Opti()
        self.expand = expand_graphs(model)
        self.phases: list[PhaseVariables] = []
        self._com, self.mass = fn("center_of_mass"), float(fn("total_mass")(self._p))
        g, slope = self.params["g"], self.params["slope"]
        self._gravity = ca.DM([-g * np.sin(slope), -g * np.cos(slope)])  # docs/conventions.md
        nq = model.n_q
        qs, dqs, us = ca.MX.sym("q", nq), ca.MX.sym("dq", nq), ca.MX.sym("u", model.n_u)
        self._symbols = (qs, dqs, us, ca.vertcat(qs, dqs))
        input_matrix = fn("input_matrix")
        self.joint_rates = ca.Function("w", [self._symbols[3]], [input_matrix(qs, self._p).T @ dqs])
        # The simulator's own fall height and least step (SimulationOptions.limits).
        _, self._min_step, self._min_hip = SimulationOptions().limits(model, self.params)
        torque_cost, work_cost = 0, 0
        for phase in cycle_order(model):
            torque, work = self._add_phase(phase)
            torque_cost, work_cost = torque_cost + torque, work_cost + work
        self._join_phases()
        self._add_targets()
        self._set_cost(torque_cost, work_cost)
        self._set_solver()

    # -- the NLP, piece by piece (in this order: it is the order of IPOPT's constraints) ----
    def _add_phase(self, phase: dict):
        """One phase's variables and constraints; returns its ``(torque, work)`` cost terms."""
        opti, model, N = self.opti, self.model, self.options.intervals
        event = phase["events"][0]
        X, Xm = opti.variable(model.n_x, N + 1), opti.variable(model.n_x, N)
        U, T = opti.variable(model.n_u, N), opti.variable()
        opti.subject_to(opti.bounded(0.02, T, 5.0))
        h = T / N
        dyn = self._fn(phase["dynamics"])
        self._collocation(dyn, X, Xm, U, h)
        self._ground_reaction(dyn, X, U)
        self._path_limits(X, Xm, U)
        self._event(phase, event, X)
        torque = h * ca.sumsqr(U)
        work = self._work(X, Xm, U, h) if self.options.cost == "cost-of-transport" else 0
        self.phases.append(PhaseVariables(phase["name"], event["name"], X, Xm, U, T))
        return torque, work

    def _collocation(self, dyn, X, Xm, U, h) -> None:
        """Hermite-Simpson defects of the phase dynamics ``dyn`` on every interval."""
        N, p = self.options.intervals, self._p
        f = dyn.map(N)
        f0 = f(X[:, :N], U, p)
        f1 = f(X[:, 1:], U, p)
        self.opti.subject_to(Xm == (X[:, :N] + X[:, 1:]) / 2 + h / 8 * (f0 - f1))
        fm = f(Xm, U, p)
        self.opti.subject_to(X[:, 1:] == X[:, :N] + h / 6 * (f0 + 4 * fm + f1))

    def _ground_reaction(self, dyn, X, U) -> None:
        """The stance foot's normal force ``>= 0`` and friction cone, at every knot (its
        torque: the one after it)."""
        opti, N, p, nq = self.opti, self.options.intervals, self._p, self.model.n_q
        qs, dqs, us, xs = self._symbols
        acc = dyn(xs, us, p)[nq:]
        jac = ca.jacobian(self._com(qs, p), qs)
        a_com = jac @ acc + ca.jacobian(jac @ dqs, qs) @ dqs
        force = ca.Function("F", [xs, us], [self.mass * (a_com - self._gravity)]).map(N + 1)
        forces = force(X, ca.horzcat(U, U[:, -1]))
        opti.subject_to(forces[1, :] >= 0)
        mu = self.options.friction
        opti.subject_to(opti.bounded(-mu * forces[1, :], forces[0, :], mu * forces[1, :]))

    def _path_limits(self, X, Xm, U) -> None:
        """The hip above the fall height, joint and torque limits, the swing foot's clearance."""
        opti, options, N, p = self.opti, self.options, self.options.intervals, self._p
        nq = self.model.n_q
        # The hip stays above the simulator's fall height (half its upright height).
        hips = self._fn("hip_position").map(N + 1)(X[:nq, :], p)
        opti.subject_to(hips[1, :] >= self._min_hip)
        for name, (lo, hi) in (options.joint_limits or {}).items():
            i = coordinate_index(self.model, name)
            opti.subject_to(opti.bounded(lo, ca.vec(ca.horzcat(X[i, :], Xm[i, :])), hi))
        if options.torque_limit is not None:
            limit = options.torque_limit
            opti.subject_to(opti.bounded(-limit, ca.vec(U), limit))
        # The swing foot clears the ground once ahead of the stance foot, in every phase.
        foot = self._fn("swing_foot").map(N - 1)(X[:nq, 1:N], p)
        opti.subject_to(foot[1, :] >= options.clearance + SCUFF_SLOPE * _smooth_min0(foot[0, :]))

    def _event(self, phase: dict, event: dict, X) -> None:
        """The event: on its guard at the end, on the armed side before, and armed (as the
        simulator arms it) by the last interior knot; and no joint turns over."""
        opti, N, p, nq, fn = self.opti, self.options.intervals, self._p, self.model.n_q, self._fn
        guard = fn(event["functions"]["guard"])
        opti.subject_to(guard(X[:, N], p) == 0)
        if event["name"] != HEEL_STRIKE:
            inside = guard.map(N - 1)(X[:, 1:N], p) * (-event["direction"])
            opti.subject_to(inside >= 0)
        if phase["monitor"] is not None:
            arm = fn(phase["monitor"])(X[:, N - 1], p)[2]
        else:  # one-phase walkers: the heel strike arms with the swing foot ahead
            arm = fn("swing_foot")(X[:nq, N - 1], p)[0]
        threshold = self._min_step if event["name"] == HEEL_STRIKE else 0.0
        opti.subject_to(arm >= threshold + ARM_MARGIN)
        # No joint turns over.
        opti.subject_to(opti.bounded(-np.pi, ca.vec(X[:nq, :]), np.pi))

    def _work(self, X, Xm, U, h):
        """The phase's positive work, through slacks ``P >= u w``, ``P >= 0`` at the start,
        middle and end of every interval (Simpson's weights): positive work cannot hide
        between sample points."""
        opti, N = self.opti, self.options.intervals
        rate = self.joint_rates.map(N)
        work = 0
        for states, weight in ((X[:, :N], 1), (Xm, 4), (X[:, 1:], 1)):
            power = opti.variable(self.model.n_u, N)
            opti.subject_to(ca.vec(power) >= 0)  # (matrix inequalities: not elementwise)
            opti.subject_to(ca.vec(power - U * rate(states)) >= 0)
            work = work + weight * ca.sum1(ca.sum2(power))
        return h / 6 * work

    def _join_phases(self) -> None:
        """Resets between phases and periodicity through the heel strike."""
        model, fn, p = self.model, self._fn, self._p
        for cur, nxt in zip(self.phases, self.phases[1:] + self.phases[:1], strict=True):
            impact = fn(
                next(
                    e["functions"]["impact"]
                    for ph in model.cycle
                    for e in ph["events"]
                    if e["name"] == cur.event
                )
            )
            self.opti.subject_to(nxt.X[:, 0] == impact(cur.X[:, -1], p))
        self.period = sum(ph.T for ph in self.phases)
        self.step_length = fn("swing_foot")(self.phases[-1].X[: model.n_q, -1], p)[0]

    def _add_targets(self) -> None:
        """The period, step length or speed the targets ask for."""
        opti, targets = self.opti, self.targets
        if targets.period is not None:
            opti.subject_to(self.period == targets.period)
        if targets.step_length is not None:
            opti.subject_to(self.step_length == targets.step_length)
        if targets.speed is not None:
            opti.subject_to(self.step_length == targets.speed * self.period)
            opti.subject_to(self.step_length >= 0.05)

    def _set_cost(self, torque_cost, work_cost) -> None:
        """Mean squared torque, or the cost of transport (work per weight and distance)."""
        if self.options.cost == "torque-squared":
            cost = torque_cost / self.period
        else:  # a little torque-squared keeps the optimum away from bang-bang torques
            weight = self.mass * self.params["g"]
            cost = (work_cost + COT_REGULARISATION * torque_cost) / (weight * self.step_length)
        self.cost = cost
        self.opti.minimize(cost)

    def _set_solver(self) -> None:
        """IPOPT, quiet, with the options' iteration limit and tolerance."""
        self.opti.solver(
            "ipopt",
            {"print_time": False, "ipopt.sb": "yes", "expand": self.expand},
            {
                "print_level": 0,
                "max_iter": self.options.max_iter,
                "tol": self.options.tol,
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
