"""ILC update laws, all in one lifted form shared by simulation and analysis.

A trial has inputs ``u(1..M)`` and errors ``e(1..M+1)`` (``e = y* - y``). Every law is

    u(k+1) = R u(k) + G e(k) + a u(1st trial),

with ``R`` (``Mp x Mp``), ``G`` (``Mp x (M+1)q``) and the anchor weight ``a`` (nonzero only for
the forgetting factor). :meth:`UpdateLaw.lifted` builds ``(R, G, a)`` for a plant and ``M``;
the learning loop applies exactly these matrices, and the error operators of
:mod:`ilc.learn.operators` are built from them, so analysis and simulation share one code path.

Laws (thesis equation in brackets): P ``Kp e(i)``; D ``Kd (e(i+1) - e(i))`` (4.4); PD (5.21);
the modified PD ``Kp e(i+1) + Kd (e(i+1) - e(i))`` (6.4); PI and PID with the running sum
``Ki sum_{j<=i} e(j)`` as the sampled integral (2.15-2.16; fold the sample time into ``Ki``);
P with forgetting factor ``gamma`` (2.13); anticipatory ``L e(i + Delta)`` (2.17); a zero-phase
Q-filter around any law; and norm-optimal ILC with weights ``Q``, ``R``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ilc.core.validation import nonnegative_int
from ilc.errors import InputError
from ilc.learn.plants import LTIPlant, check_samples


@dataclass(frozen=True)
class LiftedLaw:
    """A law's lifted matrices for one plant and ``M``: ``u(k+1) = R u(k) + G e(k) + a u(1)``.

    Attributes
    ----------
    retain : ndarray, shape (M p, M p)
        ``R``, acting on the stacked inputs ``u(1..M)``.
    gain : ndarray, shape (M p, (M + 1) q)
        ``G``, acting on the stacked errors ``e(1..M+1)``.
    anchor : float
        ``a``, the weight of the first trial's input (the forgetting factor; else 0).
    """

    retain: np.ndarray
    gain: np.ndarray
    anchor: float = 0.0

    def update(
        self, u: np.ndarray, e: np.ndarray, u_first: Optional[np.ndarray] = None
    ) -> np.ndarray:
        """Next trial's stacked input from this trial's stacked input and errors."""
        out = self.retain @ u + self.gain @ e
        if self.anchor:
            out = out + self.anchor * u_first
        return out


def gain_matrix(value, p: int, q: int, name: str) -> np.ndarray:
    """A learning gain as a ``p x q`` matrix.

    A scalar or a length-``q`` list is accepted for ``p = 1``.
    """
    k = np.asarray(value, dtype=float)
    if k.ndim == 0:
        k = np.full((p, q), float(k)) if (p, q) == (1, 1) else k * np.ones((p, q))
    elif k.ndim == 1 and p == 1:
        k = k[None, :]
    if k.shape != (p, q):
        raise InputError(f"gain {name} must be {p}x{q} (inputs x outputs), got shape {k.shape}")
    if not np.all(np.isfinite(k)):
        raise InputError(f"gain {name} has non-finite entries")
    return k


def _stencil(m: int, p: int, q: int, terms: Sequence[Tuple[int, np.ndarray]]) -> np.ndarray:
    """``G`` with ``u(i) += K e(i + offset)`` for each ``(offset, K)``.

    Out-of-trial errors are dropped.
    """
    g = np.zeros((m * p, (m + 1) * q))
    for offset, k in terms:
        for i in range(m):
            j = i + offset
            if 0 <= j <= m:
                g[i * p : (i + 1) * p, j * q : (j + 1) * q] += k
    return g


class UpdateLaw:
    """Base class. Subclasses define :meth:`terms` (stencil laws) or override :meth:`lifted`."""

    name = "law"

    def terms(self, p: int, q: int) -> List[Tuple[int, np.ndarray]]:
        raise NotImplementedError

    def lifted(self, plant: LTIPlant, m: int) -> LiftedLaw:
        m = check_samples(m)
        return LiftedLaw(
            np.eye(m * plant.p), _stencil(m, plant.p, plant.q, self.terms(plant.p, plant.q))
        )

    def __repr__(self):
        return f"<{self.name} update law>"


class P(UpdateLaw):
    """Eq. 2.12: ``u(i) += Kp e(i)``."""

    name = "P"

    def __init__(self, kp):
        self.kp = kp

    def terms(self, p, q):
        return [(0, gain_matrix(self.kp, p, q, "Kp"))]


class D(UpdateLaw):
    """Forward-difference D-ILC, eq. 4.4."""

    name = "D"

    def __init__(self, kd):
        self.kd = kd

    def terms(self, p, q):
        kd = gain_matrix(self.kd, p, q, "Kd")
        return [(1, kd), (0, -kd)]


class PD(UpdateLaw):
    """Eq. 5.21: ``Kp e(i) + Kd (e(i+1) - e(i))``."""

    name = "PD"
    p_offset = 0  # the proportional term acts on e(i + p_offset)

    def __init__(self, kp, kd):
        self.kp, self.kd = kp, kd

    def terms(self, p, q):
        kd = gain_matrix(self.kd, p, q, "Kd")
        return [(self.p_offset, gain_matrix(self.kp, p, q, "Kp")), (1, kd), (0, -kd)]


class PDModified(PD):
    """Eq. 6.4: ``Kp e(i+1) + Kd (e(i+1) - e(i))``.

    The proportional term looks one sample ahead.
    """

    name = "PD (modified, eq. 6.4)"
    p_offset = 1


class PI(UpdateLaw):
    """Eq. 2.15 with the sampled integral ``Ki sum_{j <= i} e(j)``."""

    name = "PI"

    def __init__(self, kp, ki):
        self.kp, self.ki = kp, ki

    def lifted(self, plant, m):
        m = check_samples(m)
        p, q = plant.p, plant.q
        kp, ki = gain_matrix(self.kp, p, q, "Kp"), gain_matrix(self.ki, p, q, "Ki")
        g = _stencil(m, p, q, [(0, kp)]) + _running_sum(m, p, q, ki)
        return LiftedLaw(np.eye(m * p), g)


def _running_sum(m, p, q, ki) -> np.ndarray:
    g = np.zeros((m * p, (m + 1) * q))
    for i in range(m):
        for j in range(i + 1):
            g[i * p : (i + 1) * p, j * q : (j + 1) * q] = ki
    return g


class PID(UpdateLaw):
    """Eq. 2.16: ``Kp e(i) + Ki sum_{j<=i} e(j) + Kd (e(i+1) - e(i))``."""

    name = "PID"

    def __init__(self, kp, ki, kd):
        self.kp, self.ki, self.kd = kp, ki, kd

    def lifted(self, plant, m):
        m = check_samples(m)
        p, q = plant.p, plant.q
        kp, ki, kd = (
            gain_matrix(v, p, q, n) for v, n in ((self.kp, "Kp"), (self.ki, "Ki"), (self.kd, "Kd"))
        )
        g = _stencil(m, p, q, [(0, kp), (1, kd), (0, -kd)]) + _running_sum(m, p, q, ki)
        return LiftedLaw(np.eye(m * p), g)


class PForgetting(UpdateLaw):
    """Eq. 2.13: ``u(k+1) = (1 - gamma) u(k) + gamma u(1st trial) + Kp e(k)``.

    With ``0 <= gamma < 1``.
    """

    name = "P with forgetting"

    def __init__(self, kp, gamma):
        if not 0.0 <= float(gamma) < 1.0:
            raise InputError(f"forgetting factor gamma must be in [0, 1), got {gamma}")
        self.kp, self.gamma = kp, float(gamma)

    def lifted(self, plant, m):
        m = check_samples(m)
        g = _stencil(m, plant.p, plant.q, [(0, gain_matrix(self.kp, plant.p, plant.q, "Kp"))])
        return LiftedLaw((1.0 - self.gamma) * np.eye(m * plant.p), g, self.gamma)


class Anticipatory(UpdateLaw):
    """Eq. 2.17: ``u(i) += L e(i + Delta)`` with an integer shift ``Delta >= 0``."""

    name = "anticipatory"

    def __init__(self, gain, shift: int):
        self.gain = gain
        self.shift = nonnegative_int(shift, "anticipation shift Delta")

    def terms(self, p, q):
        return [(self.shift, gain_matrix(self.gain, p, q, "L"))]


def zero_phase_filter_matrix(m: int, kernel: Sequence[float]) -> np.ndarray:
    """Lifted symmetric FIR filter (non-causal, zero phase); rows renormalised at the trial ends."""
    kernel = np.asarray(kernel, dtype=float)
    if kernel.ndim != 1 or kernel.size % 2 == 0 or not np.allclose(kernel, kernel[::-1]):
        raise InputError("a zero-phase Q-filter needs a symmetric kernel of odd length")
    half = kernel.size // 2
    q = np.zeros((m, m))
    for i in range(m):
        for j, w in enumerate(kernel):
            col = i + j - half
            if 0 <= col < m:
                q[i, col] = w
    return q / q.sum(axis=1, keepdims=True)


class QFiltered(UpdateLaw):
    """``u(k+1) = Q (u(k) + L e(k))`` around any stencil law, with a zero-phase lifted ``Q``."""

    def __init__(self, inner: UpdateLaw, kernel: Sequence[float] = (0.25, 0.5, 0.25)):
        self.inner, self.kernel = inner, tuple(kernel)
        self.name = f"Q-filtered {inner.name}"

    def lifted(self, plant, m):
        base = self.inner.lifted(plant, m)
        qf = np.kron(zero_phase_filter_matrix(check_samples(m), self.kernel), np.eye(plant.p))
        return LiftedLaw(qf @ base.retain, qf @ base.gain, base.anchor)


class NormOptimal(UpdateLaw):
    """Norm-optimal ILC: ``u(k+1)`` minimises ``||e(k+1)||_Q^2 + ||u(k+1) - u(k)||_R^2``.

    With the reset model ``e(k+1) = e(k) - H (u(k+1) - u(k))`` on ``e(2..M+1)`` (``H`` of eq.
    2.8) this gives ``G = (H^T Q H + R)^-1 H^T Q``. ``Q``, ``R`` are per-sample weights (scalars
    or ``q x q`` / ``p x p`` matrices).
    """

    name = "norm-optimal"

    def __init__(self, q_weight=1.0, r_weight=1e-3):
        self.q_weight, self.r_weight = q_weight, r_weight

    def lifted(self, plant, m):
        m = check_samples(m)
        p, q = plant.p, plant.q
        qw = np.kron(
            np.eye(m),
            np.atleast_2d(self.q_weight) * (np.eye(q) if np.ndim(self.q_weight) == 0 else 1),
        )
        rw = np.kron(
            np.eye(m),
            np.atleast_2d(self.r_weight) * (np.eye(p) if np.ndim(self.r_weight) == 0 else 1),
        )
        if qw.shape != (m * q, m * q) or rw.shape != (m * p, m * p):
            raise InputError(
                f"norm-optimal weights must be scalars or {q}x{q} (Q) and {p}x{p} (R) matrices"
            )
        h = plant.lifted_h(m)
        gain = np.linalg.solve(h.T @ qw @ h + rw, h.T @ qw)
        g = np.zeros((m * p, (m + 1) * q))
        g[:, q:] = gain  # acts on e(2..M+1)
        return LiftedLaw(np.eye(m * p), g)


# Each law's options: (required, optional). ``kp`` is the anticipatory law's gain ``L``.
LAW_OPTIONS = {
    "p": (("kp",), ()),
    "d": (("kd",), ()),
    "pd": (("kp", "kd"), ()),
    "pdm": (("kp", "kd"), ()),
    "pi": (("kp", "ki"), ()),
    "pid": (("kp", "ki", "kd"), ()),
    "p-forgetting": (("kp", "gamma"), ()),
    "anticipatory": (("kp", "shift"), ()),
    "q-filter": ((), ("q_kernel", "inner")),  # plus the options of the inner law
    "norm-optimal": ((), ("q_weight", "r_weight")),
}
LAW_NAMES = tuple(LAW_OPTIONS)
DEFAULT_INNER_LAW = "pd"
DEFAULT_Q_KERNEL = (0.25, 0.5, 0.25)


def _law_uses(name: str, inner: str):
    required, optional = LAW_OPTIONS[name]
    if name == "q-filter":
        inner_required, inner_optional = LAW_OPTIONS[inner]
        required, optional = inner_required, optional + inner_optional
    return required, optional


def _kind(option: str) -> str:
    return "gain" if option in ("kp", "kd", "ki") else "option"


def _words(names) -> str:
    return " and ".join(names) if names else "none"


def make_law(name: str, kp=None, kd=None, **options) -> UpdateLaw:
    """A law by name (:data:`LAW_NAMES`), with its options; anything it does not use is refused.

    ``p``, ``d``, ``pd``, ``pdm`` take ``kp``/``kd``; ``pi`` ``kp, ki``; ``pid`` ``kp, ki, kd``;
    ``p-forgetting`` ``kp, gamma``; ``anticipatory`` ``kp`` (its gain ``L``) and ``shift``;
    ``q-filter`` wraps the law ``inner`` (default ``pd``, with that law's options) in the
    zero-phase filter ``q_kernel`` (default 0.25, 0.5, 0.25); ``norm-optimal`` takes the
    weights ``q_weight`` (default 1) and ``r_weight`` (default 1e-3). Options left ``None`` are
    not given. Raises :class:`~ilc.errors.InputError` (one line) for an unknown law or option,
    a missing option, or one the law does not use.
    """
    name = str(name).lower()
    if name not in LAW_NAMES:
        raise InputError(f"unknown law {name!r}; choose one of {', '.join(LAW_NAMES)}")
    known = ("ki", "gamma", "shift", "q_kernel", "inner", "q_weight", "r_weight")
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise InputError(f"make_law has no option {unknown[0]!r}")
    given = {"kp": kp, "kd": kd, **options}
    given = {key: value for key, value in given.items() if value is not None}
    inner = str(given.get("inner", DEFAULT_INNER_LAW)).lower()
    if name == "q-filter" and (inner not in LAW_NAMES or inner == "q-filter"):
        choices = ", ".join(n for n in LAW_NAMES if n != "q-filter")
        raise InputError(f"unknown inner law {inner!r} for q-filter; choose one of {choices}")
    required, optional = _law_uses(name, inner)
    label = f"{name} around {inner}" if name == "q-filter" else name
    for option in required:
        if option not in given:
            raise InputError(f"law {label} needs the {_kind(option)} {option}")
    for option in given:
        if option not in required + optional:
            raise InputError(
                f"law {label} has no {_kind(option)} {option} "
                f"(it uses {_words(required + optional)})"
            )
    return _build_law(name, inner, given)


def _build_law(name: str, inner: str, given: dict) -> UpdateLaw:
    g = given.get
    if name == "q-filter":
        kernel = tuple(float(w) for w in g("q_kernel", DEFAULT_Q_KERNEL))
        if not all(math.isfinite(w) and w >= 0 for w in kernel) or not sum(kernel) > 0:
            raise InputError(f"q_kernel must be non-negative weights, not all 0, got {kernel}")
        zero_phase_filter_matrix(len(kernel), kernel)  # refuse a bad kernel now, in one line
        inner_options = {k: v for k, v in given.items() if k not in ("q_kernel", "inner")}
        return QFiltered(_build_law(inner, "", inner_options), kernel)
    if name == "norm-optimal":
        qw, rw = float(g("q_weight", 1.0)), float(g("r_weight", 1e-3))
        if not (math.isfinite(qw) and qw > 0 and math.isfinite(rw) and rw > 0):
            raise InputError(f"norm-optimal weights must be positive, got Q {qw:g}, R {rw:g}")
        return NormOptimal(qw, rw)
    return {
        "p": lambda: P(g("kp")),
        "d": lambda: D(g("kd")),
        "pd": lambda: PD(g("kp"), g("kd")),
        "pdm": lambda: PDModified(g("kp"), g("kd")),
        "pi": lambda: PI(g("kp"), g("ki")),
        "pid": lambda: PID(g("kp"), g("ki"), g("kd")),
        "p-forgetting": lambda: PForgetting(g("kp"), g("gamma")),
        "anticipatory": lambda: Anticipatory(g("kp"), g("shift")),
    }[name]()
