"""Learning runs: trials of a plant under an update law, with reset or cyclic initial states.

* Reset: every trial starts from the reference's first state ``x*(1)``.
* Cyclic (eq. 5.34): trial ``k+1`` starts where trial ``k`` ended. By default the *error* is
  carried over, ``x(1, k+1) - x*(1) = x(M+1, k) - x*(M+1)``, which is eq. 5.34 read literally
  and needs no periodic reference; ``transfer="state"`` carries the state itself, and a
  callable ``transfer(x_end, k)`` maps it (an impact map, for walkers).

LTI trials run as lifted matrix-vector products; any plant with ``simulate(x1, u)`` works
(:class:`ModelPlant` runs a generated model with one compiled call per trial).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.resources import check_budget
from ilc.core.validation import positive_finite, positive_int, substeps
from ilc.errors import InputError
from ilc.learn.laws import UpdateLaw
from ilc.learn.plants import LTIPlant, check_samples

if TYPE_CHECKING:
    from generated.protocol import WalkerModel


@dataclass(frozen=True)
class Reference:
    """Desired states ``x*(1..M+1)`` (shape ``(M+1, n)``) and inputs ``u*(1..M)`` (``(M, p)``)."""

    x: np.ndarray
    u: np.ndarray

    def __post_init__(self):
        x, u = np.atleast_2d(np.asarray(self.x, float)), np.asarray(self.u, float)
        u = u.reshape(len(u), -1)
        if x.shape[0] != u.shape[0] + 1:
            raise InputError(
                f"reference needs M+1 states for M inputs, got {x.shape[0]} and {u.shape[0]}"
            )
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
            raise InputError("reference has non-finite entries")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "u", u)

    @property
    def samples(self) -> int:
        """``M``, the samples (inputs) per trial."""
        return self.u.shape[0]


@dataclass
class LearningHistory:
    """Per-trial RMS errors for every trial; full ``u``, ``x``, ``e`` for the kept trials.

    ``kept`` lists the (0-based) trials whose arrays are stored (all by default; see
    ``keep_every`` of :func:`learn`). The last completed trial is always kept.
    """

    u: np.ndarray  # (K_kept, M, p)
    x: np.ndarray  # (K_kept, M+1, n)
    e: np.ndarray  # (K_kept, M+1, q)
    kept: np.ndarray
    rms_input_error: np.ndarray  # (K,)
    rms_state_error: np.ndarray  # (K,)
    rms_initial_state_error: np.ndarray  # (K,)
    reference: Reference
    diverged: bool = False
    message: str = ""

    @property
    def trials(self) -> int:
        """The trials completed (``K``)."""
        return self.rms_input_error.shape[0]

    @property
    def input_error(self) -> np.ndarray:
        """``Delta u = u* - u`` for the kept trials, shape ``(K_kept, M, p)``."""
        return self.reference.u[None] - self.u

    @property
    def state_error(self) -> np.ndarray:
        """``Delta x = x* - x`` for the kept trials, shape ``(K_kept, M + 1, n)``."""
        return self.reference.x[None] - self.x

    def augmented_error(self, cyclic: bool) -> np.ndarray:
        """``[Delta x(1, k); Delta u(k)]`` (cyclic) or ``Delta u(k)`` (reset).

        One row per kept trial.
        """
        du = self.input_error.reshape(len(self.kept), -1)
        return np.hstack([self.state_error[:, 0], du]) if cyclic else du


@dataclass
class ModelPlant:
    """A generated model as a learning plant: inputs held for ``ts`` (``substeps`` RK4 steps)."""

    model: WalkerModel
    ts: float
    substeps: int = 10
    params: dict = field(default_factory=dict)
    C: np.ndarray | None = None

    def __post_init__(self):
        self.ts = positive_finite(self.ts, "ModelPlant.ts")
        self.substeps = substeps(self.substeps, "ModelPlant.substeps")
        self.C = (
            np.eye(self.model.n_x) if self.C is None else np.atleast_2d(np.asarray(self.C, float))
        )

    @property
    def n(self) -> int:
        """The number of states."""
        return self.model.n_x

    @property
    def p(self) -> int:
        """The number of inputs."""
        return self.model.n_u

    @property
    def q(self) -> int:
        """The number of outputs (rows of ``C``)."""
        return self.C.shape[0]

    def simulate(self, x1, u) -> np.ndarray:
        """States at the sample times, shape (M + 1, n), from ``x1`` (n,) under ``u`` (M, p).

        Each input is held for ``ts`` (``substeps`` RK4 steps), in one compiled rollout.
        """
        u = np.asarray(u, dtype=float).reshape(-1, self.p)
        traj = self.model.rollout(
            x1,
            np.repeat(u, self.substeps, axis=0),
            self.ts / self.substeps,
            len(u) * self.substeps,
            **self.params,
        )
        return traj[:: self.substeps]


Transfer = str | Callable[[np.ndarray, int], np.ndarray]
#: How many times the lifted plant's and law's matrices count in :func:`learn_memory_bytes`.
LIFTED_FACTOR = 1.5


def learn_memory_bytes(n: int, p: int, q: int, m: int, trials: int, keep_every: int = 1) -> float:
    """Peak bytes of :func:`learn`: the lifted plant and law, plus the stored history.

    Dense lifted matrices grow as ``M^2``; the RMS history as ``trials`` (three float64 a
    trial); the kept trials' arrays as ``trials / keep_every`` times one trial's ``u``, ``x``
    and ``e``. The matrices count :data:`LIFTED_FACTOR` times, for the temporaries of
    building them (the peak resident set measured 0.6 to 1.5 times this estimate over the
    shipped laws; ``tests/cli/test_memory_estimates.py``).
    """
    lifted = (m + 1) * n * (n + m * p) + ((m + 1) * q) * ((m + 1) * n)
    law = (m * p) ** 2 + m * p * (m + 1) * q
    kept = (trials // keep_every + 2) * (m * p + (m + 1) * (n + q))
    return 8.0 * (LIFTED_FACTOR * (lifted + law) + 3 * trials + kept)


def learn(
    plant: LTIPlant | ModelPlant,
    law: UpdateLaw,
    reference: Reference,
    trials: int,
    cyclic: bool = False,
    u_first: np.ndarray | None = None,
    transfer: Transfer = "error",
    divergence_bound: float = 1e6,
    lifted_plant: LTIPlant | None = None,
    progress: Callable[[int, float], None] | None = None,
    keep_every: int = 1,
    max_memory: int | None = None,
) -> LearningHistory:
    """Run ``trials`` trials and return the full history (also when learning diverges).

    Divergence (a non-finite value, or an RMS state or input error above
    ``divergence_bound``) stops the run with ``diverged=True`` and a message; the history up
    to and including that trial is kept. ``lifted_plant`` supplies the linear model a law
    needs for non-LTI plants (norm-optimal ILC). ``keep_every`` stores the full arrays of
    every n-th trial only (long runs); RMS histories always cover every trial. A run whose
    :func:`learn_memory_bytes` exceeds ``max_memory`` (default: half the available memory) is
    refused before anything is allocated.

    Parameters
    ----------
    plant : LTIPlant or ModelPlant
        Any plant with ``n``, ``p``, ``q``, ``C`` and ``simulate(x1, u)``; an
        :class:`LTIPlant` runs lifted.
    law : UpdateLaw
        The update law.
    reference : Reference
        ``x*`` of shape ``(M + 1, n)`` and ``u*`` of shape ``(M, p)``.
    trials : int
        The number of trials ``K``.
    cyclic : bool, optional
        Reset (every trial starts at ``x*(1)``, the default) or cyclic (eq. 5.34).
    u_first : array_like, shape (M, p) or (M p,), optional
        The first trial's input (default zero).
    transfer : {"error", "state"} or callable, optional
        Cyclic only: how a trial's final state becomes the next trial's initial state (see the
        module docstring); a callable is ``transfer(x_end, k) -> x1`` with ``x_end`` of shape
        ``(n,)``.
    divergence_bound : float, optional
        An RMS error above this stops the run as diverged.
    lifted_plant : LTIPlant, optional
        The linear model a law needs for a non-LTI plant.
    progress : callable, optional
        ``progress(k, rms_state_error)`` after each trial ``k`` (0-based).
    keep_every : int, optional
        Store the full arrays of every ``keep_every``-th trial (and the last).
    max_memory : int, optional
        The memory budget in bytes.

    Returns
    -------
    LearningHistory
        ``u`` of shape ``(K_kept, M, p)``, ``x`` ``(K_kept, M + 1, n)``, ``e``
        ``(K_kept, M + 1, q)``, and RMS errors of shape ``(K,)`` (fewer rows if it diverged).

    Raises
    ------
    InputError
        If an argument is invalid or the reference does not fit the plant.
    MemoryBudgetError
        If the run would exceed ``max_memory``.
    """
    trials = positive_int(trials, "the number of trials")
    keep_every = positive_int(keep_every, "keep_every")
    m = _check_run(plant, reference, trials, keep_every, transfer, max_memory)
    lifted_law = law.lifted(lifted_plant or plant, m)
    u = _first_input(u_first, m, plant.p)
    u_first = u.copy()
    lift = plant.lifted(m) if isinstance(plant, LTIPlant) else None
    x_star = reference.x.reshape(-1)
    c_bar = lift.cbar if lift is not None else np.kron(np.eye(m + 1), plant.C)
    kept = _KeptTrials()
    rms = np.empty((trials, 3))
    u_star = reference.u.reshape(-1)
    x1 = reference.x[0].copy()
    diverged, message, done = False, "", trials
    with np.errstate(over="ignore", invalid="ignore"):  # divergence is detected below
        for k in range(trials):
            x = (
                lift.phi @ x1 + lift.gamma @ u
                if lift is not None
                else plant.simulate(x1, u).ravel()
            )
            dx = x_star - x
            e = c_bar @ dx
            rms_u, rms_x, rms[k, 2] = _rms_errors(dx, u_star - u, plant.n)
            rms[k, :2] = rms_u, rms_x
            message = _divergence(k, rms_u, rms_x, divergence_bound)
            if k % keep_every == 0 or k == trials - 1 or message:
                kept.add(k, u, x, e)
            if message:
                diverged, done = True, k + 1
                break
            if progress is not None:
                progress(k, rms_x)
            u = lifted_law.update(u, e, u_first)
            x1 = _next_start(reference, x[-plant.n :], k, cyclic, transfer)
    return kept.history(plant, m, rms[:done], reference, diverged, message)


class _KeptTrials:
    """The trials whose full arrays a :class:`LearningHistory` keeps."""

    def __init__(self):
        self.trials, self.u, self.x, self.e = [], [], [], []

    def add(self, k: int, u: np.ndarray, x: np.ndarray, e: np.ndarray) -> None:
        """Keep trial ``k``: its stacked input, states and errors."""
        self.trials.append(k)
        self.u.append(u.copy())
        self.x.append(x)
        self.e.append(e)

    def history(self, plant, m: int, rms: np.ndarray, reference, diverged, message):
        """The :class:`LearningHistory` of these trials and the RMS errors ``rms`` (K, 3)."""
        n_kept = len(self.trials)
        return LearningHistory(
            np.array(self.u).reshape(n_kept, m, plant.p),
            np.array(self.x).reshape(n_kept, m + 1, plant.n),
            np.array(self.e).reshape(n_kept, m + 1, plant.q),
            np.array(self.trials),
            rms[:, 0],
            rms[:, 1],
            rms[:, 2],
            reference,
            diverged,
            message,
        )


def _rms_errors(dx: np.ndarray, du: np.ndarray, n: int) -> tuple[float, float, float]:
    """RMS input, state and initial-state errors of a trial: ``du`` (M p,), ``dx`` ((M+1) n,)."""
    return (
        math.sqrt(float(du @ du) / du.size),
        math.sqrt(float(dx @ dx) / dx.size),
        math.sqrt(float(dx[:n] @ dx[:n]) / n),
    )


def _divergence(k: int, rms_u: float, rms_x: float, bound: float) -> str:
    """Why trial ``k`` diverged (a non-finite RMS error, or one above ``bound``), or ``""``."""
    if math.isfinite(rms_x) and math.isfinite(rms_u) and max(rms_x, rms_u) <= bound:
        return ""
    return (
        f"learning diverged at trial {k + 1}: RMS state error {rms_x:.3g}, "
        f"RMS input error {rms_u:.3g} (bound {bound:g})"
    )


def _check_run(plant, reference: Reference, trials: int, keep_every: int, transfer, max_memory):
    """``M`` of a run :func:`learn` can make: within the memory budget, with a reference that
    fits the plant and a known ``transfer``."""
    m = check_samples(reference.samples)
    check_budget(
        learn_memory_bytes(plant.n, plant.p, plant.q, m, int(trials), int(keep_every)),
        f"learning {trials} trials of {m} samples",
        max_memory,
        hint="store fewer trials with keep_every" if keep_every == 1 else "",
    )
    if reference.x.shape[1] != plant.n or reference.u.shape[1] != plant.p:
        raise InputError(
            f"reference has {reference.x.shape[1]} states and {reference.u.shape[1]} inputs; "
            f"the plant has {plant.n} and {plant.p}"
        )
    if transfer not in ("error", "state") and not callable(transfer):
        raise InputError(f"transfer must be 'error', 'state' or a callable, got {transfer!r}")
    return m


def _first_input(u_first, m: int, p: int) -> np.ndarray:
    """The first trial's stacked input, shape (M p,): zero, or ``u_first`` (M, p) flattened."""
    u = np.zeros(m * p) if u_first is None else np.asarray(u_first, dtype=float).reshape(-1).copy()
    if u.shape != (m * p,):
        raise InputError(f"first-trial input must have {m} x {p} entries")
    return u


def _next_start(
    reference: Reference, x_end: np.ndarray, k: int, cyclic: bool, transfer: Transfer
) -> np.ndarray:
    """Trial ``k + 1``'s initial state, shape (n,), from trial ``k``'s final state ``x_end``."""
    if not cyclic:
        return reference.x[0].copy()
    if transfer == "error":
        return reference.x[0] + (x_end - reference.x[-1])
    if transfer == "state":
        return x_end.copy()
    return np.asarray(transfer(x_end, k), dtype=float)
