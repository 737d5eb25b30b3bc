"""Thesis chapter 4, section 4.7.1: the pendulum gain cases and their learning runs.

:data:`PENDULUM_CASES` lists the three D-ILC gains; :func:`learn_pendulum_case` builds the
input-error operator ``T`` of one and learns the pendulum reference with it, and
:func:`rms_components` splits its final RMS errors (Table 4-2).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ilc.experiments.chapter4.figures import (
    pendulum_case1_figures,
    pendulum_case2_figures,
    pendulum_case3_figures,
)
from ilc.experiments.records import Record, record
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


def rms_components(hist) -> dict[str, float]:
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
    eigenvalue_record: dict
    converged_at: int | None  # first swing (1-based) with RMS input error < 1e-12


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


TABLE_4_2 = {"angle": 1.2015e-15, "angular velocity": 2.2210e-15, "control input": 1.6876e-14}


def pendulum_case1_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Pendulum D-ILC, case 1 (Kd = [0, 1] x 0.5), section 4.7.1 (Table 4-2, figs 4.10-4.17).

    The eigenvalue of ``T``, the transient growth of ``||T^k||`` and the final RMS errors of
    Table 4-2.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Unused: the case runs 2500 swings either way.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = learn_pendulum_case(0, quick)
    hist = case.hist
    out = [case.eigenvalue_record]
    growth, at = analysis.transient_growth(case.t, 3000)
    out.append(
        record(
            "pendulum case 1: transient growth max_k ||T^k|| (Longman)",
            "4.7.1",
            None,
            float(f"{growth:.4g}"),
            check=growth > 1.0,
            what="max_k ||T^k|| > 1: the errors grow before they decay",
            note=f"at k = {at}: a spectral radius of 0.975 still lets errors grow "
            f"{growth:.3g}-fold",
        )
    )
    final = rms_components(hist)
    tol = 1e-12
    for key, value in TABLE_4_2.items():
        out.append(
            record(
                f"pendulum case 1: final RMS {key} error after {hist.trials} swings",
                "4.7.1 (Table 4-2)",
                value,
                float(f"{final[key]:.4e}"),
                tol,
                check=final[key] < tol,
                what=f"final RMS {key} error < {tol:g}: machine precision, as in the thesis",
                note="machine-precision level; the exact digits depend on the reference",
            )
        )
    pendulum_case1_figures(fig_dir, case)
    return out


def pendulum_case2_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Pendulum D-ILC, case 2 (Kd = [1, 1] x 0.5), section 4.7.1.2 (figs 4.18-4.20).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Unused: the case runs 2500 swings either way.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = learn_pendulum_case(1, quick)
    pendulum_case2_figures(fig_dir, case)
    return [case.eigenvalue_record]


def pendulum_case3_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Pendulum D-ILC, case 3 (Kd = [1, 0] x 0.5), section 4.7.1.3 (figs 4.21, 4.22).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Learn 4000 swings instead of 20000. Fig. 4.22 needs every swing kept; both runs keep
        every 2nd (quick) or 10th swing, so neither draws it.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = learn_pendulum_case(2, quick)
    pendulum_case3_figures(fig_dir, case)
    return [case.eigenvalue_record]


def pendulum_comparison_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Case 2 against case 1: which reaches RMS input error 1e-12 first, section 4.7.1.2.

    The thesis reports case 2 converging about 200 swings earlier. No figures.

    Parameters
    ----------
    fig_dir : Path
        Unused: the study writes no figures.
    quick : bool
        Passed to the learning runs (which do not depend on it for cases 1 and 2).

    Returns
    -------
    list of Record
        One record, or none if either case never reaches 1e-12.
    """
    case1, case2 = learn_pendulum_case(0, quick), learn_pendulum_case(1, quick)
    if not (case1.converged_at and case2.converged_at):
        return []
    earlier = case1.converged_at - case2.converged_at
    return [
        record(
            "pendulum: case 2 reaches RMS input error 1e-12 earlier than case 1 (swings)",
            "4.7.1.2",
            200,
            earlier,
            check=earlier > 0,
            what="case 2 reaches RMS input error 1e-12 before case 1",
            note="the thesis: 'convergence has been achieved 200 swings earlier than Case 1'. "
            "How much earlier depends on the initial errors, i.e. on the reference, which the "
            "thesis does not give (its 'fine-tuned PD controller'; ours: docs/conventions.md), "
            "and on the level called converged (ours: 1e-12); the ordering agrees",
        )
    ]
