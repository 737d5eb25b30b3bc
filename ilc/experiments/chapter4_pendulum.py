"""Thesis chapter 4, section 4.7.1: the pendulum gain cases and their learning runs.

:data:`PENDULUM_CASES` lists the three D-ILC gains; :func:`learn_pendulum_case` builds the
input-error operator ``T`` of one and learns the pendulum reference with it, and
:func:`rms_components` splits its final RMS errors (Table 4-2).
"""

from __future__ import annotations

from typing import Dict, NamedTuple, Optional

import numpy as np

from ilc.experiments.records import record
from ilc.learn import analysis
from ilc.learn.laws import D
from ilc.learn.operators import input_error_operator
from ilc.learn.plants import pendulum
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import LearningHistory, learn

PENDULUM_CASES = (  # section 4.7.1: gain, printed eigenvalue of T
    ("case 1", [0.0, 0.5], 0.9754),
    ("case 2", [0.5, 0.5], 0.9748),
    ("case 3", [0.5, 0.0], 0.9994),
)
PENDULUM_M = 40  # samples per swing, section 4.7


def rms_components(hist) -> Dict[str, float]:
    """Final-trial RMS angle, angular velocity and input errors of ``hist``."""
    dx, du = hist.state_error[-1], hist.input_error[-1]
    return {
        "angle": float(np.sqrt(np.mean(dx[:, 0] ** 2))),
        "angular velocity": float(np.sqrt(np.mean(dx[:, 1] ** 2))),
        "control input": float(np.sqrt(np.mean(du**2))),
    }


class PendulumCase(NamedTuple):
    """One learned gain case of section 4.7.1."""

    name: str
    tag: str
    t: np.ndarray
    lam: float
    hist: LearningHistory
    eigenvalue_record: Dict
    converged_at: Optional[int]  # first swing (1-based) with RMS input error < 1e-12


def learn_pendulum_case(index: int, quick: bool) -> PendulumCase:
    """Build ``T`` of ``PENDULUM_CASES[index]`` and learn the pendulum reference with it."""
    name, kd, printed = PENDULUM_CASES[index]
    plant = pendulum("thesis")
    ref = pd_tracking_reference(plant, PENDULUM_M)
    law = D(kd)
    t = input_error_operator(plant, law, PENDULUM_M)
    rep = analysis.analyse(t, block=1)
    lam = float(rep.eigenvalues[0].real)
    rec = record(
        f"pendulum {name} (Kd = 0.5 x {[2 * v for v in kd]}): eigenvalue of T",
        "4.7.1",
        printed,
        round(lam, 6),
        5e-5,
        check=abs(lam - printed) < 5e-5,
        what=f"|eigenvalue - {printed}| < 5e-5 (the thesis prints 4 digits)",
        note="read from the diagonal of the lower-triangular T",
    )
    trials = {"case 1": 2500, "case 2": 2500, "case 3": 4000 if quick else 20000}[name]
    hist = learn(plant, law, ref, trials, keep_every=max(1, trials // 2000))
    reached = np.nonzero(hist.rms_input_error < 1e-12)[0]
    converged_at = int(reached[0]) + 1 if reached.size else None
    return PendulumCase(name, name.replace(" ", ""), t, lam, hist, rec, converged_at)
