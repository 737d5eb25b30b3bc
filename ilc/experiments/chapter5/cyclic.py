"""Thesis chapter 5, section 5.5: the three cyclic (no-reset) cases on the damped pendulum.

D-ILC keeps an eigenvalue exactly 1 with the eigenvector of Theorem 5.1, so a constant offset
remains (case 1); PD-ILC moves every eigenvalue inside the unit circle (cases 2 and 3). Each
study takes ``(fig_dir, quick)``, writes its figures and returns its records.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ilc import plots
from ilc.experiments.chapter5.figures import cyclic_d_figures, evolution_figures, rms_figure
from ilc.experiments.records import Record, record
from ilc.learn import analysis
from ilc.learn.laws import PD, D
from ilc.learn.operators import input_error_operator, theorem_5_1_eigenvector
from ilc.learn.plants import pendulum
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import LearningHistory, learn

M = 20  # section 5.5: 20 samples per swing (docs/conventions.md, thesis note 7)
EQ_5_35 = [0.022787842232275, 0.0, 0.223548732298617]  # first three entries; the rest repeat
EQ_5_37 = [
    0.022851482876001,
    -0.000115687661548,
    0.224087250705004,
    0.224030418650714,
    0.223973601009918,
    0.223916797778979,
    0.223860008954231,
    0.223803234532024,
    0.223746474508705,
    0.223689728880617,
    0.223632997644116,
    0.223576280795552,
    0.223519578331271,
    0.223462890247629,
    0.223406216540975,
    0.223349557207666,
    0.223292912244056,
    0.223236281646501,
    0.223179665411357,
    0.223123063534982,
    0.223066476013736,
    0.223009902843975,
]
CASES = (  # name, law, printed (max |eig|, second |eig| or None), thesis final RMS (x(1), input)
    ("case 1: cyclic D-ILC", D([0.5, 0.5]), (1.0, 0.9749), None),
    ("case 2: cyclic PD-ILC", PD([0.5, 0.5], [0.5, 0.5]), (0.9944, None), (1.6184e-16, 3.8579e-15)),
    (
        "case 3: cyclic PD-ILC, Kp << Kd",
        PD([0.05, 0.05], [0.5, 0.5]),
        (0.9949, 0.9762),
        (1.6184e-16, 4.4479e-15),
    ),
)
SWINGS = (1500, 9000, 9000)  # swings learned per case (a quarter in a quick run)


class _CyclicCase(NamedTuple):
    """One learned case of section 5.5: its operator analysis and learning history."""

    idx: int  # 1-based case number
    name: str
    rep: analysis.SpectralReport
    hist: LearningHistory
    records: list[Record]  # the eigenvalue records


def _learn_case(fig_dir: Path, idx: int, quick: bool) -> _CyclicCase:
    """Analyse the cyclic operator of case ``idx``, draw its eigenvalues and learn with it."""
    name, law, printed, _ = CASES[idx - 1]
    plant = pendulum("thesis")
    ref = pd_tracking_reference(plant, M)
    t = input_error_operator(plant, law, M, cyclic=True)
    rep = analysis.analyse(t, block=1, first_input=plant.n)
    rho = rep.spectral_radius
    out = [
        record(
            f"{name}: max |eig(T)|",
            "5.5",
            printed[0],
            round(rho, 6),
            5e-5,
            check=abs(rho - printed[0]) < 5e-5,
            what=f"|max |eig| - {printed[0]}| < 5e-5 (the thesis prints 4 digits)",
        )
    ]
    if printed[1] is not None:
        lam2 = rep.second_ratio * rho
        out.append(
            record(
                f"{name}: second |eig(T)|",
                "5.5",
                printed[1],
                round(lam2, 6),
                5e-5,
                check=abs(lam2 - printed[1]) < 5e-5,
                what=f"|second |eig| - {printed[1]}| < 5e-5 (the thesis prints 4 digits)",
            )
        )
    plots.eigenvalue_map(
        rep.eigenvalues,
        fig_dir / f"fig_5_eigenvalues_case{idx}.png",
        f"Eigenvalues of the cyclic operator, {name}",
    )
    trials = SWINGS[idx - 1] // (4 if quick else 1)
    hist = learn(plant, law, ref, trials, cyclic=True, keep_every=max(1, trials // 1500))
    return _CyclicCase(idx, name, rep, hist, out)


def _final_rms_records(case: _CyclicCase, quick: bool) -> list[Record]:
    """Final RMS initial-state and input errors of a converging case, against the thesis."""
    final = (float(case.hist.rms_initial_state_error[-1]), float(case.hist.rms_input_error[-1]))
    tol = 1e-3 if quick else 1e-12  # quick: a quarter of the swings
    return [
        record(
            f"{case.name}: final RMS {what} error after {case.hist.trials} swings",
            "5.5",
            th,
            float(f"{ours:.4e}"),
            tol,
            check=ours < tol,
            what=f"final RMS {what} error < {tol:g}"
            + (" (quick run: a quarter of the swings)" if quick else ": machine precision"),
            note="machine-precision level in a full run; the digits depend on the reference",
        )
        for what, th, ours in zip(
            ("initial state", "input"), CASES[case.idx - 1][3], final, strict=True
        )
    ]


def _evolution_figures(fig_dir: Path, case: _CyclicCase, ev_fig: str, rate_fig: str) -> None:
    """Input error components and their per-sample convergence rates of a PD-ILC case."""
    rho = case.rep.spectral_radius
    evolution_figures(fig_dir, case.hist, case.idx, case.name, rho, ev_fig, rate_fig)


def _rms_figure(fig_dir: Path, case: _CyclicCase) -> None:
    """RMS initial-state and input errors over the swings (figs 5.1, 5.9, 5.14)."""
    rms_figure(fig_dir, case.hist, case.idx, case.name)


def cyclic_d_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Case 1, cyclic D-ILC, sections 5.1 and 5.5.1 (eq. 5.35, figs 5.1-5.7).

    The eigenvalue 1 of the cyclic operator with the eigenvector of eq. 5.35 and Theorem 5.1:
    the velocity error converges while the angle (and the input) keep a constant offset.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Learn a quarter of the 1500 swings (and accept a larger residual).

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_case(fig_dir, 1, quick)
    hist, out = case.hist, list(case.records)
    v = case.rep.dominant_eigenvector
    gap = float(np.max(np.abs(v[:3] - EQ_5_35)))
    out.append(
        record(
            "case 1: dominant eigenvector entries 1-3 (eq. 5.35)",
            "5.5.1",
            EQ_5_35,
            [round(float(x), 15) for x in v[:3]],
            1e-12,
            check=gap < 1e-12,
            what="every entry within 1e-12 of eq. 5.35",
            note="the 2nd entry (the angular velocity) is zero, as Theorem 5.1 requires",
        )
    )
    d51 = float(np.linalg.norm(v - theorem_5_1_eigenvector(pendulum("thesis"), M)))
    out.append(
        record(
            "case 1: dominant eigenvector vs the Theorem 5.1 construction (eq. 5.15)",
            "5.1",
            None,
            d51,
            check=d51 < 1e-10,
            what="||v - v(Thm 5.1)|| < 1e-10",
            note="the eigenvector of eigenvalue 1 is the one Theorem 5.1 constructs",
        )
    )
    tail = hist.rms_input_error[-200:]
    drift = float(np.ptp(tail) / tail.mean())
    out.append(
        record(
            "case 1: RMS input error settles at a constant offset",
            "5.5.1",
            0.8984,
            round(float(tail[-1]), 4),
            check=drift < (1e-2 if quick else 1e-6) and tail[-1] > 1e-3,
            what="constant and not zero: spread over the last 200 swings < "
            f"{1e-2 if quick else 1e-6:g} of the level, level > 1e-3",
            note="the thesis' 0.8984 is about its own reference (its 'fine-tuned PD "
            "controller' is not given); the offset's size depends on the reference's initial "
            "error, its existence on the eigenvalue 1 (docs/conventions.md)",
        )
    )
    vel = np.abs(hist.state_error[-1][:, 1]).max()
    tol = 1e-2 if quick else 1e-6
    out.append(
        record(
            "case 1: velocity error converges while the angle keeps an offset",
            "5.5.1",
            None,
            float(f"{vel:.3e}"),
            check=vel < tol,
            what=f"final max |velocity error| < {tol:g}",
            note="the thesis: 'the velocity has converged', while the angle and the input keep "
            "an offset (figs 5.2, 5.3)",
        )
    )
    cyclic_d_figures(fig_dir, hist)
    _rms_figure(fig_dir, case)
    return out


def cyclic_pd_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Case 2, cyclic PD-ILC with Kp = Kd, section 5.5.2 (figs 5.9-5.13).

    The spectral radius below 1 and the final RMS errors at machine precision.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Learn a quarter of the 9000 swings (and accept a larger residual).

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_case(fig_dir, 2, quick)
    out = case.records + _final_rms_records(case, quick)
    _evolution_figures(fig_dir, case, "5_12", "5_13")
    _rms_figure(fig_dir, case)
    return out


def cyclic_pd_small_kp_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Case 3, cyclic PD-ILC with Kp << Kd, section 5.5.3 (eq. 5.37, figs 5.14-5.18).

    The two largest eigenvalues, the final RMS errors and the dominant eigenvector of eq. 5.37.

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Learn a quarter of the 9000 swings (and accept a larger residual).

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    case = _learn_case(fig_dir, 3, quick)
    out = case.records + _final_rms_records(case, quick)
    _evolution_figures(fig_dir, case, "5_17", "5_18")
    v = case.rep.dominant_eigenvector
    gap = float(np.max(np.abs(v - EQ_5_37)))
    out.append(
        record(
            "case 3: dominant eigenvector (eq. 5.37)",
            "5.5.3",
            EQ_5_37,
            [round(float(x), 15) for x in v],
            1e-9,
            check=gap < 1e-9,
            what="every entry within 1e-9 of eq. 5.37",
            note=f"max abs difference {gap:.1e}",
        )
    )
    _rms_figure(fig_dir, case)
    return out
