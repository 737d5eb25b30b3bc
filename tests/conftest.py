"""Shared fixtures: SymPy derivations, lambdified reference functions and random samples.

The references here are *independent* of the generated code: SymPy expressions evaluated by
``lambdify`` and numpy linear algebra, never CasADi.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shared_runs
import sympy as sp

import generated
from symbolic import derive
from symbolic.mechanism import Link, PointMass
from symbolic.models import MODEL_MODULES, load

ROOT = Path(__file__).resolve().parent.parent
MODELS = MODEL_MODULES
WALKERS = tuple(n for n in MODELS if load(n).walking is not None)


def rel_err(a, b) -> float:
    """Norm-wise relative error of ``a`` against the reference ``b``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


@functools.cache
def derivation(name):
    return derive(load(name))


class Reference:
    """Lambdified SymPy quantities of one model, evaluated with numpy only."""

    def __init__(self, name):
        d = derivation(name)
        self.d, self.name = d, name
        self.mech = load(name)
        q, dq, p = list(d.q), list(d.dq), list(d.params)

        def lam(args, expr):
            return sp.lambdify(args, expr, modules="numpy")

        self._M = lam([q, p], d.mass_matrix)
        self._C = lam([q, dq, p], d.coriolis_matrix)
        self._G = lam([q, p], d.gravity_vector)
        self._B = lam([q, p], d.input_matrix)
        self._D = lam([p], d.damping_matrix)
        self._KE = lam([q, dq, p], d.kinetic_energy)
        self._PE = lam([q, p], d.potential_energy)
        a_lin, b_lin = d.linearisation
        self._A, self._Bl = lam([p], a_lin), lam([p], b_lin)
        self.bodies = {}
        for body in self.mech.bodies:
            pos = body.position if isinstance(body, PointMass) else body.com
            jac = sp.Matrix(pos).jacobian(d.q)
            ang = sp.Matrix([body.angle]).jacobian(d.q) if isinstance(body, Link) else None
            self.bodies[body.name] = dict(
                mass=lam([p], body.mass),
                pos=lam([q, p], sp.Matrix(pos)),
                jac=lam([q, p], jac),
                inertia=lam([p], body.inertia) if isinstance(body, Link) else None,
                ang_jac=lam([q, p], ang) if ang is not None else None,
            )
        if self.mech.walking is not None:
            self._guard = lam([q, p], d.guard)
            self._foot = lam([q, p], d.foot_position)
            qe = list(d.extended_coordinates)
            self._Me = lam([qe, p], d.extended_mass_matrix)
            self._J = lam([qe, p], d.extended_foot_jacobian)
            self.relabel = np.array(d.relabel, dtype=float)
            self.events = {}
            for phase in d.phases:
                for event in phase.events:
                    held = d.event_locks(phase, event)
                    contact = None
                    if event.contact is not None:
                        contact = lam([qe, p], d._contact_jacobian(event.contact))
                    relabel = np.eye(d.n) if event.relabel is None else event.relabel
                    self.events[event.name] = dict(
                        phase=phase.name,
                        held=[d.mechanism.coordinates.index(c) for c in held],
                        contact=contact,
                        relabel=np.array(relabel, dtype=float),
                    )

    def mass_matrix(self, q, p):
        return np.array(self._M(q, p), dtype=float)

    def coriolis(self, q, dq, p):
        return np.array(self._C(q, dq, p), dtype=float)

    def gravity(self, q, p):
        return np.array(self._G(q, p), dtype=float).ravel()

    def input_matrix(self, q, p):
        return np.array(self._B(q, p), dtype=float)

    def damping(self, p):
        return np.array(self._D(p), dtype=float)

    def dynamics(self, x, u, p):
        n = self.d.n
        q, dq = x[:n], x[n:]
        rhs = (
            self.input_matrix(q, p) @ u
            - self.coriolis(q, dq, p) @ dq
            - self.gravity(q, p)
            - self.damping(p) @ dq
        )
        return np.concatenate([dq, np.linalg.solve(self.mass_matrix(q, p), rhs)])

    def energy(self, x, p):
        n = self.d.n
        return float(self._KE(x[:n], x[n:], p)), float(self._PE(x[:n], p))

    def linearize(self, p):
        return np.array(self._A(p), dtype=float), np.array(self._Bl(p), dtype=float)

    def guard(self, x, p):
        return float(self._guard(x[: self.d.n], p))

    def reset_matrix(self, q, p):
        """The heel strike's reset, by numpy (see :meth:`event_reset_matrix`)."""
        return self.event_reset_matrix("heel_strike", q, p)

    def impact(self, x, p):
        return self.event_impact("heel_strike", x, p)

    def event_reset_matrix(self, name, q, p):
        """Any event's reset by numpy: a KKT system with the contact (if any) and every held
        coordinate as constraint rows, on the floating base when there is a contact."""
        ev, n = self.events[name], self.d.n
        if ev["contact"] is None:
            me = self.mass_matrix(q, p)
            cons = np.zeros((0, n))
        else:
            qe = np.concatenate([q, [0.0, 0.0]])
            me = np.array(self._Me(qe, p), dtype=float)
            cons = np.array(ev["contact"](qe, p), dtype=float)
        size = me.shape[0]
        locks = np.eye(size)[ev["held"]]
        cons = np.vstack([cons, locks])
        k = cons.shape[0]
        kkt = np.block([[me, -cons.T], [cons, np.zeros((k, k))]])
        rhs = np.vstack([me[:, :n], np.zeros((k, n))])
        return ev["relabel"] @ np.linalg.solve(kkt, rhs)[:n]

    def event_impact(self, name, x, p):
        n = self.d.n
        reset = self.event_reset_matrix(name, x[:n], p)
        return np.concatenate([self.events[name]["relabel"] @ x[:n], reset @ x[n:]])

    def phase_dynamics(self, phase, x, u, p):
        """``[dq, ddq]`` with the phase's locked rows at zero acceleration."""
        n = self.d.n
        locked = [
            self.d.mechanism.coordinates.index(c)
            for ph in self.d.phases
            if ph.name == phase
            for c in ph.locked
        ]
        free = [i for i in range(n) if i not in locked]
        q, dq = x[:n], x[n:]
        rhs = (
            self.input_matrix(q, p) @ u
            - self.coriolis(q, dq, p) @ dq
            - self.gravity(q, p)
            - self.damping(p) @ dq
        )
        ddq = np.zeros(n)
        m = self.mass_matrix(q, p)
        ddq[free] = np.linalg.solve(m[np.ix_(free, free)], rhs[free])
        return np.concatenate([dq, ddq])

    def body_state(self, body, q, dq, p):
        b = self.bodies[body]
        pos = np.array(b["pos"](q, p), dtype=float).ravel()
        vel = np.array(b["jac"](q, p), dtype=float) @ dq
        omega = float((np.array(b["ang_jac"](q, p), dtype=float) @ dq)[0]) if b["ang_jac"] else 0.0
        inertia = float(b["inertia"](p)) if b["inertia"] else 0.0
        return float(b["mass"](p)), pos, vel, inertia, omega

    def angular_momentum(self, x, p, about, bodies=None):
        """Angular momentum (z) of ``bodies`` (default: all) about the point ``about``."""
        n = self.d.n
        total = 0.0
        for name in bodies or self.bodies:
            m, pos, vel, inertia, omega = self.body_state(name, x[:n], x[n:], p)
            r = pos - about
            total += m * (r[0] * vel[1] - r[1] * vel[0]) + inertia * omega
        return total

    def foot(self, q, p):
        return np.array(self._foot(q, p), dtype=float).ravel()


@functools.cache
def reference(name) -> Reference:
    return Reference(name)


def model(name):
    return generated.get(name)


def random_params(name, rng) -> dict:
    """Random valid parameters: defaults scaled by 0.6-1.4; slopes within +-0.15 rad."""
    out = {}
    for p in model(name).parameters:
        if p.name == "slope":
            out[p.name] = float(rng.uniform(-0.15, 0.15))
        elif p.default == 0:
            out[p.name] = float(rng.uniform(0.0, 1.0))
        else:
            out[p.name] = float(p.default * rng.uniform(0.6, 1.4))
    return out


def random_state(name, rng, scale=1.0) -> np.ndarray:
    n = model(name).n_q
    return np.concatenate([rng.uniform(-0.6, 0.6, n) * scale, rng.uniform(-2.0, 2.0, n) * scale])


def pvec(name, params) -> np.ndarray:
    return model(name).param_vector(**params)


def guard_state(name, rng, q1=None) -> np.ndarray:
    """A pre-impact state of a walker: swing foot on the ground ahead.

    The legs are mirror images about the hip, which puts the swing foot on the ground: the
    relabelled first two coordinates are the negated ones (``q2 = -2 q1`` for the compass
    gaits). The smallest change of ``q2..qn`` from their draw that makes ``(R q)[:2] = -q[:2]``
    gives it for any walker's relabelling ``R``. Coordinates locked in the heel strike's phase
    (a straight knee) sit at their lock values, at rest.
    """
    gen = model(name)
    n = gen.n_q
    heel_phase = next(
        ph for ph in gen.cycle if any(e["name"] == "heel_strike" for e in ph["events"])
    )
    locked = [gen.coordinates.index(c) for c in heel_phase["locks"]]
    q1 = rng.uniform(-0.4, -0.1) if q1 is None else q1
    q = np.zeros(n)
    q[0] = q1
    if n > 2:
        q[2:] = rng.uniform(-0.3, 0.3, n - 2)
    q[locked] = heel_phase["lock_values"]
    free = [i for i in range(1, n) if i not in locked]
    a = reference(name).relabel[:2] + np.eye(n)[:2]
    q[free] -= np.linalg.lstsq(a[:, free], a @ q, rcond=None)[0]
    dq = rng.uniform(-2.0, 2.0, n)
    dq[locked] = 0.0
    return np.concatenate([q, dq])


def run_python(code: str, env_extra=None, timeout=300) -> subprocess.CompletedProcess:
    env = dict(os.environ, **(env_extra or {}))
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory) -> shared_runs.Reproduction:
    """One quick ``reproduce.run`` of every experiment, shared by the session's workers."""
    return shared_runs.reproduction(tmp_path_factory)


@pytest.fixture(scope="session")
def chapter_run(tmp_path_factory):
    """``chapter_run(name)``: the session's one quick ``ilc experiment name`` run."""
    return functools.cache(functools.partial(shared_runs.chapter, tmp_path_factory))


def pytest_collection_modifyitems(items):
    shared_runs.schedule_shared_runs_first(items)
