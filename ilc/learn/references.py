"""Reference trajectories ``(x*, u*)`` for learning, produced by feedback controllers.

The thesis obtains the pendulum's desired input "from a fine-tuned PD controller" (section
4.7) without giving it. Ours: the discrete plant tracks ``theta_ref(t) = theta0 cos(pi t)``
(the 2 s swing from ``pi/4`` at rest, right to left and back, the pendulum's own period) with
``u(i) = Kp (theta_ref - theta) + Kd (omega_ref - omega) + omega_ref'`` (the last term is the
reference acceleration, a feedforward), evaluated at each sample and held. The closed-loop
samples are exactly consistent with the plant, ``x*(i+1) = A x*(i) + B u*(i)``, so perfect
tracking is achievable and learning can reach machine precision.
"""

from __future__ import annotations

import math

import numpy as np

from ilc.errors import InputError
from ilc.learn.plants import LTIPlant, check_samples
from ilc.learn.runs import Reference

PENDULUM_THETA0 = math.pi / 4
PENDULUM_PD_GAINS = (40.0, 8.0)  # Kp (1/s^2), Kd (1/s), for the thesis input convention


def pd_tracking_reference(
    plant: LTIPlant,
    m: int,
    theta0: float = PENDULUM_THETA0,
    period: float = 2.0,
    gains=PENDULUM_PD_GAINS,
) -> Reference:
    """Closed-loop PD tracking of ``theta0 cos(2 pi t / period)`` on a 2-state plant.

    Parameters
    ----------
    plant : LTIPlant
        A sampled plant with two states (angle, rate) and one input.
    m : int
        Samples per trial ``M`` (at least 2).
    theta0 : float, optional
        The amplitude (rad); the swing starts there at rest.
    period : float, optional
        The period of the reference swing (s).
    gains : (float, float), optional
        The feedback gains ``(Kp, Kd)`` in 1/s^2 and 1/s.

    Returns
    -------
    Reference
        ``x*`` of shape ``(M + 1, 2)`` and ``u*`` of shape ``(M, 1)``, with
        ``x*(i+1) = A x*(i) + B u*(i)`` exactly.

    Raises
    ------
    InputError
        If the plant is not a sampled single-input, two-state plant, or ``m`` is invalid.
    """
    m = check_samples(m)
    if plant.n != 2 or plant.p != 1 or plant.ts is None:
        raise InputError(
            "the PD reference is for a sampled single-input, two-state plant (angle, rate)"
        )
    w = 2 * math.pi / period
    scale = float(plant.B[1, 0] / plant.ts) if plant.B[1, 0] else 1.0  # input -> acceleration
    kp, kd = gains
    x = np.empty((m + 1, 2))
    u = np.empty((m, 1))
    x[0] = [theta0, 0.0]
    for i in range(m):
        t = i * plant.ts
        th, om, acc = (
            theta0 * math.cos(w * t),
            -theta0 * w * math.sin(w * t),
            -theta0 * w * w * math.cos(w * t),
        )
        u[i, 0] = (kp * (th - x[i, 0]) + kd * (om - x[i, 1]) + acc) / scale
        x[i + 1] = plant.A @ x[i] + plant.B[:, 0] * u[i, 0]
    return Reference(x, u)


def plant_reference(kind: str, plant: LTIPlant, m: int) -> Reference:
    """The reference a registered plant's trials track (:class:`ilc.learn.plants.PlantEntry`).

    Parameters
    ----------
    kind : {"pd-tracking", "step"}
        :func:`pd_tracking_reference` (two states, one input), or the response to a unit step
        of every input from rest (section 4.6).
    plant : LTIPlant
        The sampled plant, ``n`` states and ``p`` inputs.
    m : int
        Samples per trial ``M``.

    Returns
    -------
    Reference
        ``x*`` of shape ``(M + 1, n)`` and ``u*`` of shape ``(M, p)``.

    Raises
    ------
    InputError
        For an unknown kind.
    """
    if kind == "pd-tracking":
        return pd_tracking_reference(plant, m)
    if kind == "step":
        u = np.ones((check_samples(m), plant.p))
        return Reference(plant.simulate(np.zeros(plant.n), u), u)
    raise InputError(f"unknown reference {kind!r}; choose pd-tracking or step")
