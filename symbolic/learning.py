"""What a walker learns by default: :class:`Learning`, part of its declaration.

A model module declares it in its :class:`~symbolic.mechanism.Walking` (``learning=``);
``make regenerate`` writes it to the manifest (``"learning"``), where the runtime reads it
(:class:`generated.protocol.LearnDefaults`). The runtime never tests a model's name: every
default that differs between walkers is declared here.
"""

from __future__ import annotations

from dataclasses import dataclass

REFERENCE_KINDS = ("pd", "optimised")
FEEDBACK_KINDS = ("none", "lqr")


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
        }
