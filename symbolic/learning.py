"""What a model learns on by default: :class:`Learning` (walkers) and :class:`Plant`.

A walker declares :class:`Learning` in its :class:`~symbolic.mechanism.Walking`
(``learning=``); any model may offer a linear ILC plant (:class:`Plant`, the
:class:`~symbolic.mechanism.Mechanism`'s ``plant=``: ``--plant NAME`` of ``ilc analyse``,
``learn`` and ``sweep gains``). ``make regenerate`` writes both to the manifest
(``"learning"``, ``"plant"``), where the runtime reads them
(:class:`generated.protocol.LearnDefaults`, :class:`generated.protocol.LinearPlant`). The
runtime never tests a model's name: every default that differs between models is declared
here.
"""

from __future__ import annotations

from dataclasses import dataclass

REFERENCE_KINDS = ("pd", "optimised")
FEEDBACK_KINDS = ("none", "lqr")
#: The references a linear plant's trials track (see :class:`Plant`).
PLANT_REFERENCES = ("pd-tracking", "step")
#: The gait targets a walker's ``known_gait`` may give (those of ``ilc optimise-gait``).
GAIT_TARGETS = ("period", "step_length", "speed")


@dataclass(frozen=True)
class Learning:
    """What a walker learns by default: ``ilc walk-learn`` and the walking sweeps read it.

    The runtime never tests a model's name: every default that differs between walkers is
    declared here and written to the manifest (``"learning"``).

    Parameters
    ----------
    reference : {"optimised", "pd"}
        The default reference: the gait optimiser's gait for ``period`` and ``step_length``,
        or chapter 6's PD-tracked passive gait (only with ``pd_reference``).
    period, step_length : float or None
        The optimised reference's targets (s, m); ``None``: the user must give them.
    law : str
        The default update law (a name of ``ilc laws``).
    feedback : {"lqr", "none"}
        The default feedback about the reference.
    continuation_slope_deg : float
        The slope (degrees) a slope continuation starts from; ``0``: flat ground throughout.
    input_labels : tuple of str
        Short input names for records (per-input radii); empty: the input names.
    pd_reference : bool
        Chapter 6's PD-tracked passive gait (section 6.2, ``--reference pd``) is defined for
        it; with ``law="pdm"`` and no feedback the run is chapter 6's, designed as there.
    thesis_gains : bool
        Section 6.3's eq. 6.4 gains (``--gains thesis``, ``--kd-scale``) apply to it.
    impulse_learning : bool
        Section 6.1's d-impulse learning (eq. 6.1-6.3) applies to it.
    known_gait : tuple of (str, float)
        Gait targets (``period`` s, ``step_length`` m, or ``speed`` m/s) the gait optimiser
        is known to meet for it: the help's examples show them. Not a default (``period``
        and ``step_length`` are); empty: none shown.
    """

    reference: str = "optimised"
    period: float | None = None
    step_length: float | None = None
    law: str = "norm-optimal"
    feedback: str = "lqr"
    continuation_slope_deg: float = 0.0
    input_labels: tuple[str, ...] = ()
    pd_reference: bool = False
    thesis_gains: bool = False
    impulse_learning: bool = False
    known_gait: tuple[tuple[str, float], ...] = ()

    def check(self, model: str, n_u: int) -> None:
        """Raise ``ValueError`` for an inconsistent declaration."""
        if self.reference not in REFERENCE_KINDS or self.feedback not in FEEDBACK_KINDS:
            raise ValueError(
                f"model {model}: learning reference must be one of {REFERENCE_KINDS} and "
                f"feedback one of {FEEDBACK_KINDS}"
            )
        if self.reference == "pd" and not self.pd_reference:
            raise ValueError(f"model {model}: reference 'pd' needs pd_reference=True")
        if self.input_labels and len(self.input_labels) != n_u:
            raise ValueError(f"model {model}: input_labels needs one label per input")
        if not -45.0 < self.continuation_slope_deg < 45.0:
            raise ValueError(f"model {model}: continuation_slope_deg must lie in (-45, 45)")
        targets = [k for k, _ in self.known_gait]
        if not set(targets) <= set(GAIT_TARGETS) or len(set(targets)) != len(targets):
            raise ValueError(f"model {model}: known_gait targets must be distinct {GAIT_TARGETS}")

    def manifest(self) -> dict:
        """The JSON entry of the manifest (``"learning"``)."""
        return {
            "reference": self.reference,
            "period": self.period,
            "step_length": self.step_length,
            "law": self.law,
            "feedback": self.feedback,
            "continuation_slope_deg": float(self.continuation_slope_deg),
            "input_labels": list(self.input_labels),
            "pd_reference": self.pd_reference,
            "thesis_gains": self.thesis_gains,
            "impulse_learning": self.impulse_learning,
            "known_gait": {k: float(v) for k, v in self.known_gait},
        }


@dataclass(frozen=True)
class InputConvention:
    """One input matrix a linear plant may use (``--input-convention NAME``).

    Parameters
    ----------
    name : str
        As typed on the command line, e.g. ``"thesis"``.
    text : str
        The matrix as the help shows it, e.g. ``"[0, 1]"``.
    input_matrix : tuple of tuple of float, optional
        The continuous-time ``B``, shape ``(n_x, p)``, that replaces the linearisation's;
        ``None`` keeps the model's own (physical) input matrix.
    """

    name: str
    text: str
    input_matrix: tuple[tuple[float, ...], ...] | None = None

    def manifest(self) -> dict:
        """The JSON entry of one convention."""
        matrix = None if self.input_matrix is None else [list(r) for r in self.input_matrix]
        return {"name": self.name, "text": self.text, "input_matrix": matrix}


@dataclass(frozen=True)
class Plant:
    """The linear ILC plant a model offers: its linearisation, sampled by zero-order hold.

    ``ilc analyse``, ``learn`` and ``sweep gains`` offer it as ``--plant NAME``, with all
    states measured (``C = I``).

    Parameters
    ----------
    name : str
        The plant's name on the command line (``--plant NAME``).
    summary : str
        What it is, for the help (e.g. the thesis section).
    sample_time : float
        The sampling period (s).
    conventions : tuple of InputConvention
        The input matrices it may use; the first is the default.
    samples, cyclic_samples : int
        The default samples per trial ``M``, with reset and cyclic (``--cyclic``).
    reference : {"pd-tracking", "step"}
        What the trials track: a PD-tracked swing of the angle (two states, one input), or
        the response to a unit input step from rest.
    gain_example : str
        A gain row (one entry per output) for the help, e.g. ``"0,0.5"``.
    """

    name: str
    summary: str
    sample_time: float
    conventions: tuple[InputConvention, ...]
    samples: int = 40
    cyclic_samples: int = 20
    reference: str = "pd-tracking"
    gain_example: str = ""

    def check(self, model: str, n_x: int, n_u: int) -> None:
        """Raise ``ValueError`` for an inconsistent declaration."""
        if not self.name or not 0.0 < self.sample_time < float("inf"):
            raise ValueError(f"model {model}: a plant needs a name and a positive sample time")
        if self.reference not in PLANT_REFERENCES or min(self.samples, self.cyclic_samples) < 2:
            raise ValueError(
                f"model {model}: plant reference must be one of {PLANT_REFERENCES} and its "
                "samples at least 2"
            )
        names = [c.name for c in self.conventions]
        if not names or len(set(names)) != len(names):
            raise ValueError(f"model {model}: a plant needs distinct input conventions")
        for c in self.conventions:
            rows = c.input_matrix
            if rows is not None and (len(rows) != n_x or {len(r) for r in rows} != {n_u}):
                raise ValueError(f"model {model}: convention {c.name}'s matrix must be n_x x n_u")

    def manifest(self) -> dict:
        """The JSON entry of the manifest (``"plant"``)."""
        return {
            "name": self.name,
            "summary": self.summary,
            "sample_time": float(self.sample_time),
            "conventions": [c.manifest() for c in self.conventions],
            "samples": int(self.samples),
            "cyclic_samples": int(self.cyclic_samples),
            "reference": self.reference,
            "gain_example": self.gain_example,
        }
