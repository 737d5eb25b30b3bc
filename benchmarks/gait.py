"""Benchmarks of gait optimisation (:func:`ilc.gait.optimise_gait`, collocation and IPOPT).

``gait_opt_compass_flat`` times the compass gait's torque-squared gait on flat ground
(period 0.7 s, step length 0.5 m) against the NLP a user would otherwise write: single
shooting through our compiled simulator, solved by ``scipy.optimize.minimize`` SLSQP. Its
decision variables are the post-impact start state ``x0`` and ``K`` zero-order-hold torque
samples of ``T / K`` seconds (as many as our collocation intervals); its objective is
``sum |u_k|^2 (T / K) / T``; its equality constraints are periodicity (``x_post = x0``), the
impact time (``= T``) and the step length (``= L``), with exact Jacobians from the
simulator's event-corrected sensitivities (the swing foot's ``x`` is differentiated in ``q``
by central differences). It starts where our NLP does: the thesis state and zero torques.

``gait_opt_five_link`` times the five-link (RABBIT) gait on flat ground (period 0.6 s, step
length 0.45 m) against a 60 s budget, reporting its cost and replay error.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from benchmarks.timing import best, entry

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

GROUP = "gait"
ORDER = 80
STEMS = {"gait_opt": 80}

FLAT = {"slope": 0.0}
COMPASS = (0.7, 0.5)  # period (s), step length (m)
FIVE_LINK = (0.6, 0.45)
FIVE_LINK_BUDGET_S = 60.0
FELL = 1e3  # the constraint values SLSQP sees at a trial point where the walker falls


class ShootingGait:
    """The single-shooting gait NLP of a one-phase walker (see the module docstring).

    The decision vector is ``z = [x0, u_0, ..., u_{K-1}]``. One simulation with sensitivities
    serves the constraints and their Jacobian at the same ``z`` (cached on ``z``). Samples
    held past ``K T / K`` (an impact after ``T``) are the last sample, so their derivatives
    add to its column.
    """

    def __init__(
        self,
        model: WalkerModel,
        params: dict[str, float],
        period: float,
        step_length: float,
        samples: int,
    ):
        self.model, self.params = model, dict(params)
        self.T, self.L, self.K = period, step_length, samples
        self.n_x, self.n_u, self.n_q = model.n_x, model.n_u, model.n_q
        self.simulations = self.falls = 0
        self._key = None
        self._value = None

    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(x0, u)`` of the decision vector: shapes ``(n_x,)`` and ``(K, n_u)``."""
        return z[: self.n_x], z[self.n_x :].reshape(self.K, self.n_u)

    def cost(self, z: np.ndarray) -> float:
        """The mean squared torque ``sum |u_k|^2 (T / K) / T``."""
        _, u = self.split(z)
        return float(np.sum(u * u) * (self.T / self.K) / self.T)

    def cost_grad(self, z: np.ndarray) -> np.ndarray:
        """The cost's gradient, shape ``z.shape``."""
        g = np.zeros_like(z)
        g[self.n_x :] = 2.0 * z[self.n_x :] * (self.T / self.K) / self.T
        return g

    def constraints(self, z: np.ndarray) -> np.ndarray:
        """Periodicity, impact time and step length residuals, shape ``(n_x + 2,)``."""
        return self._evaluate(z)[0]

    def constraints_jac(self, z: np.ndarray) -> np.ndarray:
        """The constraints' Jacobian, shape ``(n_x + 2, z.size)``."""
        return self._evaluate(z)[1]

    def _foot_x_jac(self, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
        """d(swing foot x)/dq by central differences, shape ``(n_q,)``."""
        jac = np.empty(self.n_q)
        for i in range(self.n_q):
            e = np.zeros(self.n_q)
            e[i] = eps
            hi = self.model.swing_foot(q + e, **self.params)[0]
            lo = self.model.swing_foot(q - e, **self.params)[0]
            jac[i] = (hi - lo) / (2 * eps)
        return jac

    def _evaluate(self, z: np.ndarray):
        key = z.tobytes()
        if key == self._key:
            return self._value
        from ilc.errors import InputError, WalkerFell
        from ilc.sim.hybrid import simulate_step
        from ilc.sim.inputs import ZeroOrderHold

        x0, u = self.split(z)
        nx, nu, n_con = self.n_x, self.n_u, self.n_x + 2
        jac = np.zeros((n_con, z.size))
        try:
            step = simulate_step(
                self.model,
                x0,
                ZeroOrderHold(u, self.T / self.K, after="hold"),
                self.params,
                sensitivities=True,
            )
        except (WalkerFell, InputError):  # a fall (or a grazing strike) at a trial point
            self.falls += 1
            self._key, self._value = key, (np.full(n_con, FELL), jac)
            return self._value
        self.simulations += 1
        sens = step.sensitivity
        foot = self._foot_x_jac(step.x_pre[: self.n_q])
        con = np.concatenate(
            [step.x_post - x0, [step.t_impact - self.T, step.step_length - self.L]]
        )
        jac[:nx, :nx] = sens.post_x0 - np.eye(nx)
        jac[nx, :nx] = sens.time_x0
        jac[nx + 1, :nx] = foot @ sens.pre_x0[: self.n_q]
        for j in range(len(sens.post_u)):
            c = nx + nu * min(j, self.K - 1)
            jac[:nx, c : c + nu] += sens.post_u[j]
            jac[nx, c : c + nu] += sens.time_u[j]
            jac[nx + 1, c : c + nu] += foot @ sens.pre_u[j][: self.n_q]
        self._key, self._value = key, (con, jac)
        return self._value


def slsqp_gait(
    model: WalkerModel,
    params: dict[str, float],
    period: float,
    step_length: float,
    samples: int,
    x0: np.ndarray,
    tol: float = 1e-8,
    maxiter: int = 200,
) -> dict:
    """Solve :class:`ShootingGait` by SLSQP from ``x0`` and zero torques.

    Parameters
    ----------
    model : WalkerModel
        A one-phase walker.
    params : dict
        Parameter overrides.
    period, step_length : float
        The gait's targets (s, m).
    samples : int
        ``K``, the zero-order-hold torque samples.
    x0 : ndarray, shape (n_x,)
        The start state guess.
    tol : float
        SLSQP's ``ftol``.
    maxiter : int
        SLSQP's iteration limit.

    Returns
    -------
    dict
        ``{"result", "cost", "violation", "simulations", "falls"}`` (``result`` is scipy's
        ``OptimizeResult``; ``violation`` the largest constraint residual at its ``x``).
    """
    from scipy.optimize import minimize

    nlp = ShootingGait(model, params, period, step_length, samples)
    z0 = np.concatenate([np.asarray(x0, dtype=float), np.zeros(samples * model.n_u)])
    res = minimize(
        nlp.cost,
        z0,
        jac=nlp.cost_grad,
        method="SLSQP",
        constraints=[{"type": "eq", "fun": nlp.constraints, "jac": nlp.constraints_jac}],
        options={"maxiter": maxiter, "ftol": tol},
    )
    return {
        "result": res,
        "cost": nlp.cost(res.x),
        "violation": float(np.max(np.abs(nlp.constraints(res.x)))),
        "simulations": nlp.simulations,
        "falls": nlp.falls,
    }


def _timed(fn: Callable[[], object], repeats: int) -> tuple[float, object]:
    """``(best time, last value)`` of ``repeats`` calls of ``fn``."""
    out = []
    t = best(lambda: out.append(fn()), repeats)
    return t, out[-1]


def gait_compass(quick: bool) -> dict:
    """The entry ``gait_opt_compass_flat``: ``optimise_gait`` against SLSQP single shooting."""
    import scipy.optimize  # noqa: F401  (imported before the clock starts: quick mode times once)

    from generated import compass_gait as cg
    from ilc.gait import GaitOptions, GaitTargets, optimise_gait
    from ilc.sim import THESIS_X0

    n = 10 if quick else 20
    period, length = COMPASS
    targets = GaitTargets(period=period, step_length=length)
    options = GaitOptions(intervals=n, cost="torque-squared")
    ours_s, ours = _timed(lambda: optimise_gait(cg, FLAT, targets, options), 1 if quick else 3)
    base_s, base = _timed(
        lambda: slsqp_gait(cg, FLAT, period, length, n, THESIS_X0), 1 if quick else 5
    )
    res = base["result"]
    state = "converged" if res.success else f"did not converge ({res.message})"
    description = (
        f"scipy SLSQP single shooting through simulate_step, exact sensitivities, "
        f"K={n} ZOH torques, ftol 1e-8: {state} in {res.nit} it, cost {base['cost']:.4f} "
        f"(ours {ours.cost:.4f})"
    )
    return entry(
        "gait_opt_compass_flat",
        ours_s,
        description,
        base_s,
        intervals=n,
        ours_cost=float(ours.cost),
        ours_converged=bool(ours.converged),
        ours_iterations=int(ours.iterations),
        ours_solve_s=float(ours.solve_time_s),
        ours_replay_error=float(ours.replay_error),
        baseline_cost=float(base["cost"]),
        baseline_success=bool(res.success),
        baseline_message=str(res.message),
        baseline_iterations=int(res.nit),
        baseline_violation=base["violation"],
        baseline_simulations=int(base["simulations"]),
        baseline_falls=int(base["falls"]),
    )


def gait_five_link(quick: bool) -> dict:
    """The entry ``gait_opt_five_link``: the RABBIT gait on flat ground against a budget."""
    from generated import five_link
    from ilc.gait import GaitOptions, GaitTargets, optimise_gait

    n = 10 if quick else 20
    period, length = FIVE_LINK
    targets = GaitTargets(period=period, step_length=length)
    options = GaitOptions(intervals=n, cost="torque-squared")
    ours_s, ours = _timed(
        lambda: optimise_gait(five_link, FLAT, targets, options), 1 if quick else 2
    )
    return entry(
        "gait_opt_five_link",
        ours_s,
        f"{FIVE_LINK_BUDGET_S:g} s target ({n} intervals; cost {ours.cost:.2f}, "
        f"replay error {ours.replay_error:.2g}, {ours.iterations} it)",
        FIVE_LINK_BUDGET_S,
        intervals=n,
        cost=float(ours.cost),
        replay_error=float(ours.replay_error),
        converged=bool(ours.converged),
        iterations=int(ours.iterations),
        solve_s=float(ours.solve_time_s),
    )


def run(quick: bool) -> list[dict]:
    """The entries ``gait_opt_compass_flat`` and ``gait_opt_five_link`` (module docstring)."""
    return [gait_compass(quick), gait_five_link(quick)]
