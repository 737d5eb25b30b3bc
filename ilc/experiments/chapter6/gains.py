"""Thesis chapter 6, sections 6.2-6.3: the reference gait, the gains, the linearised loop.

:func:`prepare` makes the :class:`Setup` the PD-ILC studies share (reference gait, the section
6.3 and the designed gains, run lengths); :func:`reference_study`, :func:`thesis_gains_study`
and :func:`designed_gains_study` report what the linearised learning loop says about them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generated import compass_gait
from ilc.core.spectra import spectral_radius
from ilc.experiments.records import Record, record
from ilc.walker.learning_operator import design_gains, input_block_radii, learning_operator
from ilc.walker.reference import WalkerReference
from ilc.walker.run.jobs import reference_and_gains


@dataclass
class Setup:
    """What the PD-ILC studies share.

    Attributes
    ----------
    reference : WalkerReference
        The reference gait (``M`` samples).
    kp_thesis, kd_thesis : ndarray, shape (2, 4)
        The section 6.3 gains.
    kp, kd : ndarray, shape (2, 4)
        The designed gains.
    worst, nominal : float
        The designed gains' spectral radius: worst over +-15 % masses, and nominal.
    steps, continuation : int
        Learning steps of the long runs, and steps of their slope continuation.
    """

    reference: WalkerReference
    kp_thesis: np.ndarray
    kd_thesis: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    worst: float
    nominal: float
    steps: int
    continuation: int


def prepare(quick: bool = False) -> Setup:
    """The reference gait, the section 6.3 and the designed gains, and the run lengths."""
    reference, kp_th, kd_th = reference_and_gains(compass_gait, "thesis")
    kp, kd, worst, nominal = design_gains(compass_gait, reference)
    return Setup(
        reference,
        kp_th,
        kd_th,
        kp,
        kd,
        worst,
        nominal,
        1200 if quick else 4000,
        300 if quick else 1000,
    )


def reference_study(setup: Setup) -> list[Record]:
    """The reference gait's closed-loop multiplier."""
    rho_ref = float(np.max(np.abs(setup.reference.multipliers)))
    return [
        record(
            "PD reference gait: closed-loop multiplier (Newton fixed point)",
            "6.3",
            None,
            round(rho_ref, 4),
            check=rho_ref < 1.0,
            what="every closed-loop multiplier of the reference gait inside the unit circle",
            note="the thesis: a reference 'obtained via a carefully tuned PD controller' (not "
            "given); ours: PD (5, 1) + gravity-difference feedforward at 0.1 s, tracking the "
            "passive -3 deg gait; exactly periodic and stable",
        )
    ]


def thesis_gains_study(setup: Setup) -> list[Record]:
    """The section 6.3 gains on the linearised learning loop: whole and per-input radii."""
    cg = compass_gait
    op_th = learning_operator(cg, setup.reference, setup.kp_thesis, setup.kd_thesis)
    rho_th = spectral_radius(op_th)
    ankle_th, hip_th = input_block_radii(op_th, cg.n_x, cg.n_u)
    out = [
        record(
            "section 6.3 gains: spectral radius of the whole linearised learning loop",
            "6.3",
            None,
            round(rho_th, 5),
            check=rho_th > 1.0,
            what="spectral radius > 1: the linearised loop does not contract",
            note="about our reference the full loop (state and both torques) sits just "
            "outside the unit circle, so these gains cannot learn it, as the run with them "
            "shows",
        )
    ]
    for joint, printed, value in (("ankle", 0.9951, ankle_th), ("hip", 0.9952, hip_th)):
        out.append(
            record(
                f"section 6.3 gains: spectral radius of the {joint} input-error block",
                "6.3",
                printed,
                round(value, 5),
                check=value < 1.0,
                what=f"the {joint} block's spectral radius < 1, as the thesis' is",
                note="same gains, another reference: the thesis' value is about its own "
                "reference gait, which it does not publish; ours is about the reference of "
                "docs/conventions.md. Below 1 like the thesis', though the whole loop is not",
            )
        )
    return out


def designed_gains_study(setup: Setup) -> list[Record]:
    """The designed gains: their radii and the steps for 5 time constants per input."""
    cg = compass_gait
    out = [
        record(
            "designed gains: spectral radius (nominal / worst of +-15 % masses)",
            "6.3",
            None,
            [round(setup.nominal, 4), round(setup.worst, 4)],
            check=setup.worst < 1.0,
            what="the worst spectral radius over the nominal and +-15 % masses < 1",
            note="gains designed here (Nelder-Mead on the linearised loop) for our reference: "
            "a contraction also for a robot whose masses are 15 % off",
        )
    ]
    op = learning_operator(cg, setup.reference, setup.kp, setup.kd)
    for joint, printed, value in zip(
        ("ankle", "hip"), (1016, 1040), input_block_radii(op, cg.n_x, cg.n_u), strict=True
    ):
        five_tau = 5.0 / -math.log(value)
        out.append(
            record(
                f"designed gains: steps for 5 time constants of the {joint} input error",
                "6.3",
                printed,
                round(five_tau, 1),
                check=five_tau < printed,
                what=f"fewer steps than the thesis' {printed} with its gains",
                note=f"not the same gains: the thesis' {printed} is 5 time constants at its "
                f"eigenvalue {dict(ankle=0.9951, hip=0.9952)[joint]} (its section 6.3 gains, its "
                f"reference); ours is for the designed gains about our reference (block radius "
                f"{value:.4f}), which learn faster",
            )
        )
    return out
