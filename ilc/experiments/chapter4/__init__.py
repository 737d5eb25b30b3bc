"""Thesis chapter 4: D-ILC with identical initial conditions (sections 4.6 and 4.7).

The studies, each ``(fig_dir, quick)`` -> records: :mod:`.siso` (the SISO example of section
4.6, figs 4.2-4.8) and :mod:`.pendulum` (the pendulum's three gain cases of section 4.7.1,
Table 4-2, figs 4.10-4.22); the figures are drawn in :mod:`.figures`, the captions are in
:mod:`.captions`.
"""

from __future__ import annotations

from ilc.experiments.chapter4.captions import CAPTIONS
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="chapter4",
    title="Chapter 4: D-ILC with identical initial conditions",
    prose=(
        "The input-error operator T of D-ILC is lower triangular with one repeated eigenvalue: "
        "a Jordan chain. Every component ends up converging at that eigenvalue's rate, the "
        "first from the start and the later ones only after a transient whose length grows "
        "with the sample index; the rate of the whole error vector lies between the eigenvalue "
        "and the largest singular value. On the pendulum the three gain choices give the "
        "printed eigenvalues and the errors reach machine precision."
    ),
    order=40,
    tag="4",
    captions=CAPTIONS,
    studies=(
        "siso.siso_study",
        "pendulum.pendulum_case1_study",
        "pendulum.pendulum_case2_study",
        "pendulum.pendulum_case3_study",
        "pendulum.pendulum_comparison_study",
    ),
)
