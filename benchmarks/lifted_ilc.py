"""Benchmark of lifted ILC on a linear plant: D-ILC learning on the pendulum, and the cyclic
``T_D`` operator's analysis, each against the straightforward Python/NumPy loop.

``learn_pendulum_<trials>`` times :func:`ilc.learn.runs.learn` (the lifted form) against a
Python loop over trials and samples; ``analyse_T_D_M<samples>`` times building and analysing
the cyclic operator of eq. 5.5 against an entry-wise build with matrix powers and NumPy's
``eig``/``norm``.
"""

from __future__ import annotations

import numpy as np

from benchmarks.timing import best, entry

GROUP = "ilc"
ORDER = 60
STEMS = {"learn_pendulum": 60, "analyse_T_D": 61}


def per_sample_learning(plant, kd: np.ndarray, ref, trials: int) -> np.ndarray:
    """The straightforward baseline: a Python loop over trials and samples (D-ILC, eq. 4.4).

    Parameters
    ----------
    plant : ilc.learn.plants.LTIPlant
        A single-input plant.
    kd : ndarray, shape (n_y,)
        The D gain.
    ref : Reference
        The reference (``ref.x`` of shape ``(M + 1, n)``).
    trials : int
        How many trials to learn.

    Returns
    -------
    ndarray, shape (M,)
        The input after ``trials`` updates.
    """
    a, b, c = plant.A, plant.B[:, 0], plant.C
    m = ref.samples
    u = np.zeros(m)
    for _ in range(trials):
        x = ref.x[0].copy()
        e = [c @ (ref.x[0] - x)]
        for i in range(m):
            x = a @ x + b * u[i]
            e.append(c @ (ref.x[i + 1] - x))
        for i in range(m):
            u[i] = u[i] + kd @ (e[i + 1] - e[i])
    return u


def naive_cyclic_operator(plant, kd: np.ndarray, m: int) -> np.ndarray:
    """Eq. 5.5 assembled entry block by entry block with matrix powers (the straightforward way).

    Parameters
    ----------
    plant : ilc.learn.plants.LTIPlant
        A single-input plant with ``n`` states.
    kd : ndarray, shape (1, n_y)
        The D gain.
    m : int
        The samples of a trial.

    Returns
    -------
    ndarray, shape (n + m, n + m)
        The cyclic operator ``T_D``.
    """
    a, b, c = plant.A, plant.B, plant.C
    n = plant.n
    t = np.zeros((n + m, n + m))
    t[:n, :n] = np.linalg.matrix_power(a, m)
    for j in range(m):
        t[:n, n + j : n + j + 1] = np.linalg.matrix_power(a, m - 1 - j) @ b
    ia = np.eye(n) - a
    for i in range(m):
        t[n + i, :n] = kd @ c @ np.linalg.matrix_power(a, i) @ ia
        for j in range(i):
            t[n + i, n + j] = (kd @ c @ np.linalg.matrix_power(a, i - 1 - j) @ ia @ b)[0, 0]
        t[n + i, n + i] = 1 - (kd @ c @ b)[0, 0]
    return t


def _learning(quick: bool) -> dict:
    """The ``learn_pendulum_<trials>`` entry: lifted D-ILC against the per-sample loop."""
    from ilc.learn.laws import D
    from ilc.learn.plants import pendulum
    from ilc.learn.references import pd_tracking_reference
    from ilc.learn.runs import learn

    plant = pendulum()
    kd = np.array([[0.0, 0.5]])
    ref = pd_tracking_reference(plant, 40)
    trials = 500 if quick else 2500
    ours = best(lambda: learn(plant, D(kd), ref, trials), 3)
    base = best(lambda: per_sample_learning(plant, kd[0], ref, trials), 1)
    return entry(
        f"learn_pendulum_{trials}",
        ours,
        "Python loop over trials and samples, numpy 2x2 algebra",
        base,
    )


def _analysis(quick: bool) -> dict:
    """The ``analyse_T_D_M<samples>`` entry: the cyclic operator built and analysed."""
    from ilc.learn.analysis import analyse
    from ilc.learn.laws import D
    from ilc.learn.operators import input_error_operator
    from ilc.learn.plants import LTIPlant, pendulum

    plant = pendulum()
    m = 300 if quick else 1000
    kd2 = np.array([[0.5, 0.5]])

    def ours_td():
        fresh = LTIPlant(plant.A, plant.B, plant.C, plant.ts)  # no cached lifting
        return analyse(input_error_operator(fresh, D(kd2), m, cyclic=True), first_input=2)

    def base_td():
        t = naive_cyclic_operator(plant, kd2, m)
        eig, vec = np.linalg.eig(t)
        return eig, vec, np.linalg.norm(t, 2)

    ours_s = best(ours_td, 1)
    base_s = best(base_td, 1)
    return entry(
        f"analyse_T_D_M{m}",
        ours_s,
        "entry-wise build with matrix powers + numpy eig/norm "
        "(ours adds the SVD null vector and condition number)",
        base_s,
    )


def run(quick: bool) -> list[dict]:
    """Lifted D-ILC on the pendulum, and the cyclic ``T_D`` analysis, against plain loops.

    Returns
    -------
    list of dict
        The entries ``learn_pendulum_<trials>`` and ``analyse_T_D_M<samples>``.
    """
    return [_learning(quick), _analysis(quick)]
