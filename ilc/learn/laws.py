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

Each law class declares its name, options and design needs, and registers itself
(:mod:`ilc.learn.law_registry`): :func:`make_law` builds any of them by name, and the command
line and the walker's law design read the same declarations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from ilc.core.validation import nonnegative_int
from ilc.errors import InputError
from ilc.learn.law_registry import LAWS as _REGISTERED
from ilc.learn.law_registry import LawOption, law_class, law_uses, register_law
from ilc.learn.law_registry import make_law as make_law  # re-exported: the laws by name
from ilc.learn.lifting import LiftedLaw as LiftedLaw  # re-exported: a law's matrices
from ilc.learn.lifting import gain_matrix, running_sum, stencil
from ilc.learn.lifting import zero_phase_filter_matrix as zero_phase_filter_matrix
from ilc.learn.plants import LTIPlant, check_samples


class UpdateLaw:
    """Base class. Subclasses define :meth:`terms` (stencil laws) or override :meth:`lifted`.

    A subclass that sets ``cli_name`` is registered under it; its other class attributes
    (``formula``, ``required``, ``optional``, ``options``, ``cli_usage``, ``wraps``,
    ``default_inner``, ``walker_design``, ``design_gains``, ``needs_plant_response``) and
    :meth:`from_options` are described in :mod:`ilc.learn.law_registry`.
    """

    name = "law"
    cli_name: ClassVar[str | None] = None
    formula: ClassVar[str] = ""
    required: ClassVar[tuple[str, ...]] = ()
    optional: ClassVar[tuple[str, ...]] = ()
    options: ClassVar[tuple[LawOption, ...]] = ()
    cli_usage: ClassVar[str | None] = None
    wraps: ClassVar[bool] = False
    default_inner: ClassVar[str | None] = None
    walker_design: ClassVar[str | None] = None
    design_gains: ClassVar[tuple[str, ...]] = ()
    #: The update is built from the plant's lifted response ``H`` (not only its dimensions).
    needs_plant_response: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "cli_name" in cls.__dict__ and cls.cli_name:
            register_law(cls)

    @classmethod
    def from_options(cls, given: dict) -> UpdateLaw:
        """The law from options checked by :func:`make_law`: ``required`` in order, then
        ``optional`` by keyword."""
        optional = {key: given[key] for key in cls.optional if key in given}
        return cls(*(given[key] for key in cls.required), **optional)

    def terms(self, p: int, q: int) -> list[tuple[int, np.ndarray]]:
        """The stencil ``[(offset, K), ...]``: ``u(i) += K e(i + offset)``, ``K`` (p, q)."""
        raise NotImplementedError

    def lifted(self, plant: LTIPlant, m: int) -> LiftedLaw:
        """The law's lifted matrices for ``plant`` and ``m`` samples per trial."""
        m = check_samples(m)
        return LiftedLaw(
            np.eye(m * plant.p), stencil(m, plant.p, plant.q, self.terms(plant.p, plant.q))
        )

    def __repr__(self):
        return f"<{self.name} update law>"


class P(UpdateLaw):
    """Eq. 2.12: ``u(i) += Kp e(i)``."""

    name = "P"
    cli_name = "p"
    formula = "Kp e(i) (eq. 2.12)"
    required = ("kp",)

    def __init__(self, kp):
        self.kp = kp

    def terms(self, p, q):
        """The stencil: ``[(offset, K)]`` with ``K`` of shape (p, q)."""
        return [(0, gain_matrix(self.kp, p, q, "Kp"))]


class D(UpdateLaw):
    """Forward-difference D-ILC, eq. 4.4."""

    name = "D"
    cli_name = "d"
    formula = "Kd (e(i+1) - e(i)) (eq. 4.4)"
    required = ("kd",)
    walker_design = "gains"
    design_gains = ("kd",)

    def __init__(self, kd):
        self.kd = kd

    def terms(self, p, q):
        """The stencil: ``[(offset, K)]`` with ``K`` of shape (p, q)."""
        kd = gain_matrix(self.kd, p, q, "Kd")
        return [(1, kd), (0, -kd)]


class PD(UpdateLaw):
    """Eq. 5.21: ``Kp e(i) + Kd (e(i+1) - e(i))``."""

    name = "PD"
    cli_name = "pd"
    formula = "Kp e(i) + Kd (e(i+1) - e(i)) (eq. 5.21)"
    required = ("kp", "kd")
    walker_design = "gains"
    design_gains = ("kd", "kp")
    p_offset = 0  # the proportional term acts on e(i + p_offset)

    def __init__(self, kp, kd):
        self.kp, self.kd = kp, kd

    def terms(self, p, q):
        """The stencil: ``[(offset, K)]`` with ``K`` of shape (p, q)."""
        kd = gain_matrix(self.kd, p, q, "Kd")
        return [(self.p_offset, gain_matrix(self.kp, p, q, "Kp")), (1, kd), (0, -kd)]


class PDModified(PD):
    """Eq. 6.4: ``Kp e(i+1) + Kd (e(i+1) - e(i))``.

    The proportional term looks one sample ahead.
    """

    name = "PD (modified, eq. 6.4)"
    cli_name = "pdm"
    formula = "Kp e(i+1) + Kd (e(i+1) - e(i)) (eq. 6.4)"
    design_gains = ("kp", "kd")
    p_offset = 1


class PI(UpdateLaw):
    """Eq. 2.15 with the sampled integral ``Ki sum_{j <= i} e(j)``."""

    name = "PI"
    cli_name = "pi"
    formula = "Kp e(i) + Ki sum e(j) (eq. 2.15)"
    required = ("kp", "ki")
    walker_design = "gains"
    design_gains = ("kp", "ki")

    def __init__(self, kp, ki):
        self.kp, self.ki = kp, ki

    def lifted(self, plant, m):
        """The lifted matrices for ``plant`` and ``m`` samples per trial."""
        m = check_samples(m)
        p, q = plant.p, plant.q
        kp, ki = gain_matrix(self.kp, p, q, "Kp"), gain_matrix(self.ki, p, q, "Ki")
        g = stencil(m, p, q, [(0, kp)]) + running_sum(m, p, q, ki)
        return LiftedLaw(np.eye(m * p), g)


class PID(UpdateLaw):
    """Eq. 2.16: ``Kp e(i) + Ki sum_{j<=i} e(j) + Kd (e(i+1) - e(i))``."""

    name = "PID"
    cli_name = "pid"
    formula = "PI plus Kd (e(i+1) - e(i)) (eq. 2.16)"
    required = ("kp", "ki", "kd")

    def __init__(self, kp, ki, kd):
        self.kp, self.ki, self.kd = kp, ki, kd

    def lifted(self, plant, m):
        """The lifted matrices for ``plant`` and ``m`` samples per trial."""
        m = check_samples(m)
        p, q = plant.p, plant.q
        kp, ki, kd = (
            gain_matrix(v, p, q, n) for v, n in ((self.kp, "Kp"), (self.ki, "Ki"), (self.kd, "Kd"))
        )
        g = stencil(m, p, q, [(0, kp), (1, kd), (0, -kd)]) + running_sum(m, p, q, ki)
        return LiftedLaw(np.eye(m * p), g)


class PForgetting(UpdateLaw):
    """Eq. 2.13: ``u(k+1) = (1 - gamma) u(k) + gamma u(1st trial) + Kp e(k)``.

    With ``0 <= gamma < 1``.
    """

    name = "P with forgetting"
    cli_name = "p-forgetting"
    formula = "(1 - gamma) u + gamma u(1) + Kp e (eq. 2.13)"
    required = ("kp", "gamma")
    options = (
        LawOption("gamma", "--gamma", "number", "forgetting factor in [0, 1) (default: none)"),
    )

    def __init__(self, kp, gamma):
        if not 0.0 <= float(gamma) < 1.0:
            raise InputError(f"forgetting factor gamma must be in [0, 1), got {gamma}")
        self.kp, self.gamma = kp, float(gamma)

    def lifted(self, plant, m):
        """The lifted matrices for ``plant`` and ``m`` samples per trial."""
        m = check_samples(m)
        g = stencil(m, plant.p, plant.q, [(0, gain_matrix(self.kp, plant.p, plant.q, "Kp"))])
        return LiftedLaw((1.0 - self.gamma) * np.eye(m * plant.p), g, self.gamma)


class Anticipatory(UpdateLaw):
    """Eq. 2.17: ``u(i) += L e(i + Delta)`` with an integer shift ``Delta >= 0``."""

    name = "anticipatory"
    cli_name = "anticipatory"
    formula = "L e(i + shift) (eq. 2.17), L given as --kp"
    required = ("kp", "shift")
    options = (
        LawOption("shift", "--shift", "count", "the shift Delta in samples, >= 0 (default: none)"),
    )

    def __init__(self, gain, shift: int):
        self.gain = gain
        self.shift = nonnegative_int(shift, "anticipation shift Delta")

    def terms(self, p, q):
        """The stencil: ``[(offset, K)]`` with ``K`` of shape (p, q)."""
        return [(self.shift, gain_matrix(self.gain, p, q, "L"))]


class QFiltered(UpdateLaw):
    """``u(k+1) = Q (u(k) + L e(k))`` around any stencil law, with a zero-phase lifted ``Q``."""

    cli_name = "q-filter"
    formula = "zero-phase Q (u + L e) around --inner-law"
    optional = ("q_kernel", "inner")  # plus the options of the inner law
    options = (
        LawOption("inner", "--inner-law", "law", "the law inside the filter (default pd)", "LAW"),
        LawOption(
            "q_kernel",
            "--q-kernel",
            "numbers",
            "symmetric odd-length filter weights (default 0.25,0.5,0.25)",
            "W,...",
        ),
    )
    cli_usage = "[--q-kernel] + the inner law's"
    wraps = True
    default_inner = "pd"
    walker_design = "filter"

    def __init__(self, inner: UpdateLaw, kernel: Sequence[float] = (0.25, 0.5, 0.25)):
        self.inner, self.kernel = inner, tuple(kernel)
        self.name = f"Q-filtered {inner.name}"

    def lifted(self, plant, m):
        """The lifted matrices for ``plant`` and ``m`` samples per trial."""
        base = self.inner.lifted(plant, m)
        qf = np.kron(zero_phase_filter_matrix(check_samples(m), self.kernel), np.eye(plant.p))
        return LiftedLaw(qf @ base.retain, qf @ base.gain, base.anchor)

    @classmethod
    def from_options(cls, given: dict) -> QFiltered:
        """The filter ``q_kernel`` (checked here, in one line) around the law ``inner``, built
        from the remaining options."""
        kernel = tuple(float(w) for w in given.get("q_kernel", DEFAULT_Q_KERNEL))
        if not all(math.isfinite(w) and w >= 0 for w in kernel) or not sum(kernel) > 0:
            raise InputError(f"q_kernel must be non-negative weights, not all 0, got {kernel}")
        zero_phase_filter_matrix(len(kernel), kernel)  # refuse a bad kernel now, in one line
        inner = law_class(given.get("inner", cls.default_inner))
        inner_options = {k: v for k, v in given.items() if k not in ("q_kernel", "inner")}
        return cls(inner.from_options(inner_options), kernel)


class NormOptimal(UpdateLaw):
    """Norm-optimal ILC: ``u(k+1)`` minimises ``||e(k+1)||_Q^2 + ||u(k+1) - u(k)||_R^2``.

    With the reset model ``e(k+1) = e(k) - H (u(k+1) - u(k))`` on ``e(2..M+1)`` (``H`` of eq.
    2.8) this gives ``G = (H^T Q H + R)^-1 H^T Q``. ``Q``, ``R`` are per-sample weights (scalars
    or ``q x q`` / ``p x p`` matrices).
    """

    name = "norm-optimal"
    cli_name = "norm-optimal"
    formula = "min ||e||_Q^2 + ||du||_R^2 (lifted plant)"
    optional = ("q_weight", "r_weight")
    options = (
        LawOption("q_weight", "--q-weight", "number", "error weight Q > 0 (default 1)"),
        LawOption("r_weight", "--r-weight", "number", "input-change weight R > 0 (default 1e-3)"),
    )
    walker_design = "lifted-plant"
    needs_plant_response = True

    def __init__(self, q_weight=1.0, r_weight=1e-3):
        self.q_weight, self.r_weight = q_weight, r_weight

    @classmethod
    def from_options(cls, given: dict) -> NormOptimal:
        """The law with the scalar weights ``q_weight``, ``r_weight`` (positive; checked)."""
        qw, rw = float(given.get("q_weight", 1.0)), float(given.get("r_weight", 1e-3))
        if not (math.isfinite(qw) and qw > 0 and math.isfinite(rw) and rw > 0):
            raise InputError(f"norm-optimal weights must be positive, got Q {qw:g}, R {rw:g}")
        return cls(qw, rw)

    def lifted(self, plant, m):
        """The lifted matrices for ``plant`` and ``m`` samples per trial."""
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


# The shipped laws by name (``law_registry.law_names()`` lists laws registered since too),
# and each one's (required, optional) options; ``kp`` is the anticipatory law's gain ``L``.
LAW_NAMES = tuple(_REGISTERED)
LAW_OPTIONS = {name: (cls.required, cls.optional) for name, cls in _REGISTERED.items()}
DEFAULT_INNER_LAW = QFiltered.default_inner
DEFAULT_Q_KERNEL = (0.25, 0.5, 0.25)
_law_uses = law_uses  # the old name (``ilc.sweep.linear`` uses it)
