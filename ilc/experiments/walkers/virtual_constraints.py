"""RABBIT's controller: PD on virtual constraints, in the spirit of hybrid zero dynamics.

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
from typing import TYPE_CHECKING

import numpy as np

from generated import five_link
from ilc.core.differences import central_differences
from ilc.sim.inputs import SampledFeedback

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

STANCE_KNEE = 0.15  # k0 (rad): stance-knee flexion, also the swing knee's at the step's ends
TORSO_ANGLE = -0.06  # rad: the torso's absolute angle (negative: leaning forward)
LEG_SWEEP = 0.26  # alpha (rad): the virtual stance leg sweeps from +alpha to -alpha
BUMP_HEIGHT = 0.5  # A (rad): the swing knee's extra flexion at the bump's peak
BUMP_POWER = 2.5  # p: the bump s^p (1 - s), skewed late
KP = (300.0, 300.0, 300.0, 150.0)  # on (q2, q3, q4, q5), N m / rad
KD = (30.0, 30.0, 30.0, 15.0)  # N m s / rad
SAMPLE_TIME = 0.002  # s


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
