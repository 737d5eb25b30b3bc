"""Sensitivities of a step, chained one input sample at a time through its phases and events.

Within a sample, ``dx/d(x_sample_start, u)`` runs through every phase and every intermediate
event with the saltation matrix

    S = DR (I + f- tau_x) - f+ tau_x,    tau_x = -dg / (dg . f-),

(``DR`` the reset's Jacobian, ``f-``/``f+`` the vector fields before and after, ``g`` the
guard), so perturbations stay referred to the nominal times at which the input samples
switch. The heel strike ends the section, with its event-time term, for walkers of one phase
(:mod:`ilc.sim.one_phase`) and of several (:mod:`ilc.sim.multiphase`) alike.
"""

from __future__ import annotations

import numpy as np

from ilc.errors import InputError
from ilc.sim.steps import StepSensitivity


class SampleChain:
    """``dx/dx_start`` and ``dx/du_j`` over a step, pushed one input sample at a time, plus the
    local ``(Phi, Gamma) = dx/d(x_sample_start, u)`` of the sample in progress.

    Parameters
    ----------
    nx, nu : int
        The numbers of states and inputs.
    """

    def __init__(self, nx: int, nu: int):
        self.phi = np.eye(nx)
        self.gam = {}
        self.nx, self.nu = nx, nu
        self.boundaries = []  # (phi, {j: gam_j}) at the end of every completed sample
        self.local = []  # (A_k, B_k): each sample's own map from its start state and input
        self.start_sample()

    def start_sample(self) -> None:
        """Start a sample's local map at the identity."""
        self.loc_phi, self.loc_gam = np.eye(self.nx), np.zeros((self.nx, self.nu))

    def flow(self, phi_seg: np.ndarray, gam_seg: np.ndarray) -> None:
        """Push the local map through a segment's flow ``dx_end/d(x_seg_start, u)``
        (shapes ``(n_x, n_x)`` and ``(n_x, n_u)``)."""
        self.loc_phi = phi_seg @ self.loc_phi
        self.loc_gam = phi_seg @ self.loc_gam + gam_seg

    def event(
        self, d_reset: np.ndarray, f_minus: np.ndarray, f_plus: np.ndarray, dg: np.ndarray
    ) -> None:
        """Apply the saltation matrix of an intermediate event (see the module docstring):
        ``d_reset`` the reset's Jacobian ``(n_x, n_x)``, ``f_minus`` and ``f_plus`` the vector
        fields before and after ``(n_x,)``, ``dg`` the guard's gradient ``(n_x,)``."""
        rate = float(dg @ f_minus)
        if abs(rate) < 1e-12:
            raise InputError("an event is tangential to its guard: sensitivities undefined")
        tau_x, tau_u = -(dg @ self.loc_phi) / rate, -(dg @ self.loc_gam) / rate
        self.loc_phi = d_reset @ (self.loc_phi + np.outer(f_minus, tau_x)) - np.outer(f_plus, tau_x)
        self.loc_gam = d_reset @ (self.loc_gam + np.outer(f_minus, tau_u)) - np.outer(f_plus, tau_u)

    def end_sample(self, sample_id: int, du_dx: np.ndarray | None) -> None:
        """Close the sample in progress: chain its local map into the step's, its feedback
        ``du_dx`` (shape ``(n_u, n_x)``, or ``None``) folded in, as input ``sample_id``."""
        phi, gam = self.loc_phi, self.loc_gam
        if du_dx is not None:  # u = law(x_sample_start)
            phi = phi + gam @ np.asarray(du_dx, dtype=float)
        self.phi = phi @ self.phi
        for j in self.gam:
            self.gam[j] = phi @ self.gam[j]
        self.gam[sample_id] = self.gam.get(sample_id, 0) + gam
        self.boundaries.append((self.phi, dict(self.gam)))  # chained products: never mutated
        self.local.append((phi, gam))
        self.start_sample()

    def heel_strike(
        self, d_impact: np.ndarray, f_minus: np.ndarray, dg: np.ndarray
    ) -> StepSensitivity:
        """The step's sensitivities at the heel strike (impact Jacobian ``d_impact`` of shape
        ``(n_x, n_x)``, vector field ``f_minus`` and guard gradient ``dg`` of shape ``(n_x,)``).

        Raises
        ------
        InputError
            When the heel strike is tangential to the ground.
        """
        rate = float(dg @ f_minus)
        if abs(rate) < 1e-12:
            raise InputError(
                "heel strike is tangential to the ground (guard rate ~ 0): sensitivities undefined"
            )
        keys = sorted(self.gam)
        time_x0 = -(dg @ self.phi) / rate
        pre_x0 = self.phi + np.outer(f_minus, time_x0)
        time_u = [-(dg @ self.gam[j]) / rate for j in keys]
        pre_u = [self.gam[j] + np.outer(f_minus, tu) for j, tu in zip(keys, time_u, strict=True)]
        # The last sample's own map runs to the post-impact state (with its event-time term).
        a_last, b_last = self.local[-1]
        tau_a, tau_b = -(dg @ a_last) / rate, -(dg @ b_last) / rate
        self.local[-1] = (
            d_impact @ (a_last + np.outer(f_minus, tau_a)),
            d_impact @ (b_last + np.outer(f_minus, tau_b)),
        )
        # The last boundary is the heel strike's own (partial) sample, not a sample instant.
        samples = [
            (phi, [g.get(j, np.zeros((self.nx, self.nu))) for j in keys])
            for phi, g in self.boundaries[:-1]
        ]
        return StepSensitivity(
            d_impact @ pre_x0,
            [d_impact @ p for p in pre_u],
            pre_x0,
            pre_u,
            time_x0,
            time_u,
            [phi for phi, _ in samples],
            [g for _, g in samples],
            [a for a, _ in self.local],
            [b for _, b in self.local],
        )
