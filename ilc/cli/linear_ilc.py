"""The linear ILC studies of ``ilc analyse`` and ``ilc learn``: the problem (plant, law,
samples, reference) and the two jobs on it.

Each job validates its arguments, computes, and returns a typed result whose ``to_json()``
is the command's JSON contract; the command line only formats it. Messages name the job's
parameters (``kd``, ``max_memory``), so the jobs serve Python callers as well.

Why they stay in ``ilc.cli`` and not in :mod:`ilc.learn`: a job is a command's Python face,
not a computation. What it computes is already in the lower layers (plants, laws,
operators, analysis and learning runs in :mod:`ilc.learn`; the plants offered by name and
their default samples are the registry :func:`ilc.learn.plants.registry`); a job adds what
only the command line decides: the memory check named after ``--max-memory``, and the JSON a
command prints.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ilc.core.resources import check_budget
from ilc.core.spectra import vector_json
from ilc.errors import InputError

if TYPE_CHECKING:
    from ilc.learn.analysis import SpectralReport
    from ilc.learn.laws import UpdateLaw
    from ilc.learn.plants import LTIPlant
    from ilc.learn.runs import LearningHistory, Reference


@dataclass
class ILCProblem:
    """A plant, a law, the samples per trial and the reference of an ILC study.

    Attributes
    ----------
    plant : LTIPlant
        ``n`` states, ``p`` inputs, ``q`` outputs.
    law : UpdateLaw
    samples : int
        ``M``, the samples per trial.
    reference : Reference
        ``x*`` of shape (M + 1, n) and ``u*`` of shape (M, p).
    cyclic : bool
        Errors carry over between trials (eq. 5.34) instead of a reset.
    gain_flags : str
        The gain flags as given (``"--kp 0.5 --kd 2"``), for the messages.
    """

    plant: LTIPlant
    law: UpdateLaw
    samples: int
    reference: Reference
    cyclic: bool
    gain_flags: str = ""


def keep_every(trials: int) -> int:
    """Store the full arrays of about 500 trials (the RMS errors of all)."""
    return max(1, trials // 500)


def ilc_problem(
    plant: str,
    law: str,
    kp=None,
    kd=None,
    samples: int | None = None,
    cyclic: bool = False,
    input_convention: str = "thesis",
    trials: int | None = None,
    max_memory: int | None = None,
    limit_name: str = "max_memory",
    law_options: dict | None = None,
) -> ILCProblem:
    """Build the plant (a name of :func:`ilc.learn.plants.registry`), law and reference;
    refuse what won't fit.

    The plant's entry gives the default samples (with reset or cyclic) and the reference.

    ``law_options`` are the law's further options (``ki``, ``gamma``, ``shift``, ``q_kernel``,
    ``inner``, ``q_weight``, ``r_weight``; see :func:`ilc.learn.laws.make_law`). The memory
    estimate (the error operator, or with ``trials`` the learning run) is checked before anything
    large is built.
    """
    from ilc.learn import law_registry, laws, plants
    from ilc.learn.operators import operator_memory_bytes
    from ilc.learn.references import plant_reference
    from ilc.learn.runs import learn_memory_bytes

    entry = plants.plant_entry(plant)
    lti = plants.make_plant(plant, input_convention)
    if samples is None:
        samples = entry.default_samples(cyclic)
    plants.check_samples(samples)
    need = operator_memory_bytes(lti.n, lti.p, lti.q, samples, cyclic)
    what = f"an operator for {samples} samples"
    if trials is not None:  # a learning run builds no error operator, only the lifted law
        need = learn_memory_bytes(lti.n, lti.p, lti.q, samples, trials, keep_every(trials))
        what = f"learning {trials} trials of {samples} samples"
    check_budget(need, what, max_memory, limit_name=limit_name)
    law_options = {k: v for k, v in (law_options or {}).items() if v is not None}
    gains = {"kp": kp, "kd": kd, **law_options}
    for name in (o.name for o in law_registry.GAIN_OPTIONS):
        value = gains.get(name)
        if value is not None and len(value) != lti.q:
            raise InputError(
                f"{name} needs {lti.q} value(s) for plant {plant} (one per output), "
                f"got {len(value)}"
            )
    rule = laws.make_law(law, kp=kp, kd=kd, **law_options)
    reference = plant_reference(entry.reference, lti, samples)
    flags = " ".join(
        f"{o.flag} {','.join(f'{v:g}' for v in gains[o.name])}"
        for o in law_registry.GAIN_OPTIONS
        if gains.get(o.name) is not None
    )
    return ILCProblem(lti, rule, samples, reference, cyclic, flags)


@dataclass
class AnalysisJobResult:
    """The spectrum of a law's error operator and what follows from it."""

    problem: ILCProblem
    operator_shape: list[int]
    report: SpectralReport
    transient_growth: dict
    theorem_5_1_distance: float | None = None
    high_precision_max_deviation: float | None = None

    def to_json(self) -> dict:
        """The ``ilc analyse --json`` object (eigenvalues as ``[re, im]`` pairs)."""
        from ilc.learn import analysis

        rep, pr = self.report, self.problem
        out = {
            "plant": pr.plant.name,
            "law": pr.law.name,
            "samples": pr.samples,
            "cyclic": pr.cyclic,
            "operator_shape": self.operator_shape,
            "spectral_radius": rep.spectral_radius,
            "eigenvalues": analysis.top(rep.eigenvalues, 10),
            "sigma_max": rep.sigma_max,
            "dominant_eigenvector": vector_json(rep.dominant_eigenvector),
            "second_ratio": rep.second_ratio,
            "trials_to_1e-10": rep.trials_to(1e-10),
            "trials_to_align_1e-10": rep.trials_to_align(1e-10),
            "eigenvalues_from_diagonal_blocks": rep.structured,
            "eigenvector_condition": rep.eigenvector_condition,
            "transient_growth": self.transient_growth,
        }
        if self.theorem_5_1_distance is not None:
            out["theorem_5_1_distance"] = self.theorem_5_1_distance
        if self.high_precision_max_deviation is not None:
            out["high_precision_max_deviation"] = self.high_precision_max_deviation
        return out


def analyse_job(
    problem: ILCProblem,
    max_power: int = 3000,
    log: Callable[[str], None] = None,
    progress: Callable[[int, int], None] | None = None,
) -> AnalysisJobResult:
    """Eigen-analysis of the problem's input-error operator (reset or cyclic).

    ``log`` reports the stages of a large analysis; ``progress(done, total)`` the powers of
    the transient growth.
    """
    log = log or (lambda text: None)
    cyclic = "cyclic" if problem.cyclic else "reset"
    log(f"building the {cyclic} operator for M = {problem.samples}")
    with _gains_named(problem):
        return _analysed(problem, max_power, log, progress)


@contextlib.contextmanager
def _gains_named(problem: ILCProblem) -> Iterator[None]:
    """An operator that is not finite is refused naming the gain flags that made it."""
    from ilc.learn.analysis import OperatorNotFinite

    try:
        yield
    except OperatorNotFinite as exc:
        if not problem.gain_flags:
            raise
        raise InputError(f"{exc} ({problem.gain_flags})") from None


def _analysed(problem, max_power, log, progress) -> AnalysisJobResult:
    """:func:`analyse_job`'s work."""
    from ilc.learn import analysis
    from ilc.learn.operators import input_error_operator, theorem_5_1_eigenvector

    plant, samples, cyclic = problem.plant, problem.samples, problem.cyclic
    t = input_error_operator(plant, problem.law, samples, cyclic=cyclic)
    slow = " (the longest stage: minutes at this size)" if t.shape[0] >= 2000 else ""
    log(f"eigen-decomposition of a {t.shape[0]} x {t.shape[1]} operator{slow}")
    rep = analysis.analyse(t, block=plant.p, first_input=plant.n if cyclic else 0)
    method = analysis.transient_growth_method(t.shape[0], max_power)
    log(f"transient growth over {max_power} powers ({method})")
    growth, growth_k = analysis.transient_growth(t, max_power=max_power, progress=progress)
    result = AnalysisJobResult(
        problem, list(t.shape), rep, {"max_norm": growth, "at_power": growth_k, "method": method}
    )
    if cyclic and plant.p == 1:
        v51, v = theorem_5_1_eigenvector(plant, samples), np.real(rep.dominant_eigenvector)
        result.theorem_5_1_distance = float(min(np.linalg.norm(v51 - v), np.linalg.norm(v51 + v)))
    if not rep.structured and t.shape[0] <= 40:  # structured eigenvalues are exact already
        hp = analysis.high_precision_eigenvalues(t)
        result.high_precision_max_deviation = float(
            np.max(np.abs(np.abs(hp[:10]) - np.abs(rep.eigenvalues[:10])))
        )
    return result


@dataclass
class LearnJobResult:
    """A learning run: RMS errors per trial and whether it diverged."""

    problem: ILCProblem
    history: LearningHistory

    @property
    def diverged(self) -> bool:
        """Whether learning stopped at a divergence."""
        return self.history.diverged

    def to_json(self) -> dict:
        """The ``ilc learn --json`` object (RMS errors of every trial, shape (K,))."""
        return {
            k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in self.summary().items()
        }

    def summary(self) -> dict:
        """:meth:`to_json` with the RMS errors as arrays (shape (K,)), which
        :func:`ilc.core.jsonio.write` writes in chunks, not as lists of Python floats."""
        h, pr = self.history, self.problem
        return {
            "plant": pr.plant.name,
            "law": pr.law.name,
            "samples": pr.samples,
            "cyclic": pr.cyclic,
            "trials_completed": h.trials,
            "rms_input_error": np.asarray(h.rms_input_error),
            "rms_state_error": np.asarray(h.rms_state_error),
            "rms_initial_state_error": np.asarray(h.rms_initial_state_error),
            "diverged": h.diverged,
            "message": h.message or None,
        }


def learn_job(
    problem: ILCProblem,
    trials: int,
    max_memory: int | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> LearnJobResult:
    """Simulate ``trials`` trials of the problem's law (reset or cyclic, eq. 5.34)."""
    from ilc.learn.runs import learn

    hist = learn(
        problem.plant,
        problem.law,
        problem.reference,
        trials,
        cyclic=problem.cyclic,
        keep_every=keep_every(trials),
        max_memory=max_memory,
        progress=progress,
    )
    return LearnJobResult(problem, hist)
