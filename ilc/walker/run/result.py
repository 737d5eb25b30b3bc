"""The typed result of one walk-learn job (:func:`ilc.walker.run.jobs.run_spec`) and its
JSON record."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

# The JSON record's keys, in order, per method; the optional ones follow when they are set.
_IMPULSE_KEYS = (
    "method",
    "fell",
    "diverged",
    "steps_completed",
    "fall_reason",
    "final_torque",
    "rms_state_error",
    "slope_deg",
    "kd_scale",
    "converged",
    "converged_what",
    "fixed_point_multipliers",
)
_PD_KEYS = (
    "method",
    "gains",
    "fell",
    "diverged",
    "steps_completed",
    "fall_reason",
    "message",
    "final_rms_input_error",
    "rms_state_error",
    "rms_input_error",
    "state_error_reduction",
    "learning_operator_spectral_radius",
    "learning_operator_eigenvalues",
    "input_block_spectral_radii",
    "strategy",
    "mass_error",
    "kd_scale",
    "reference",
    "reference_gait",
    "kp",
    "kd",
    "converged",
    "converged_what",
    "fixed_point_multipliers",
    "model",
    "law",
    "law_design",
    "learning_spectral_radius",
    "predicted_rates",
    "feedback",
    "feedback_share",
    "initial_feedback_share",
    "cost_of_transport",
    "positive_work",
    "impact_energy_lost",
    "energy_lost_by_impact",
    "step_lengths",
    "terrain",
    "falls",
    "reference_cost_of_transport",
    "final_cost_of_transport",
    "gait_cost_of_transport",
    "integrator",
)
_OPTIONAL_KEYS = (
    "fixed_point",
    "fixed_point_stable",
    "period",
    "fixed_point_distance",
    "fixed_point_error",
)
# JSON key -> field, where they differ
_ATTRIBUTE = {"reference": "reference_source", "reference_gait": "reference_summary"}


@dataclass
class WalkLearnResult:
    """The outcome of one walk-learn job (:func:`ilc.walker.run.jobs.run_spec`); :meth:`to_json` is
    its JSON record.

    Fields that one method does not produce stay ``None`` (``S``: completed steps).

    Attributes
    ----------
    method : {"d-impulse", "pd"}
    fell : bool
        The walker fell (the run ended there).
    diverged : bool
        The learning diverged (pd: the RMS state error passed the bound; the run ended there).
    steps_completed : int
        ``S``.
    fall_reason : str or None
        Why it fell.
    rms_state_error : list of float, length S
        Per step; d-impulse: of the post-impact state, pd: over the trial's samples.
    kd_scale : float
        The factor applied to ``Kd``.
    converged : bool
        See :mod:`ilc.walker.run.jobs`.
    converged_what : {"state error", "torques"} or None
        What ``converged`` is about: pd, the state error vanished; d-impulse, the torques
        settled (to a periodic gait that may differ from ``x*``).
    fixed_point_multipliers : list of [re, im], or None
        The learned gait's Floquet multipliers, when it was analysed.
    final_torque : list of float, length n_u, or None
        d-impulse: the last impulse (N m s).
    slope_deg : float or None
        d-impulse: the ground slope (degrees). pd: ``None`` (``strategy`` gives the slope).
    gains : {"thesis", "designed"} or None
        pd: which gains.
    message : str or None
        pd: why the run ended early.
    final_rms_input_error : float or None
        pd: RMS of ``u* - u`` in the last step.
    rms_input_error : list of float, length S, or None
        pd: per step.
    state_error_reduction : float or None
        pd: first over last RMS state error.
    learning_operator_spectral_radius : float or None
        pd: of the linearised learning loop.
    learning_operator_eigenvalues : list of [re, im], or None
        pd: its 10 largest eigenvalues, largest modulus first.
    input_block_spectral_radii : dict or None
        pd: ``{"ankle": float, "hip": float}``.
    strategy : str or None
        pd: the slope schedule, in words.
    mass_error : float or None
        pd: the simulated robot's relative mass error.
    reference_summary : dict or None
        pd: the reference gait, JSON-ready (the record's ``"reference_gait"`` key).
    reference_source : str or None
        pd: ``"pd"``, ``"optimised"`` or the gait file (the record's ``"reference"`` key).
    model : str or None
        pd: the walker.
    law : str or None
        pd: the update law (``pdm`` is eq. 6.4).
    law_design : dict or None
        pd: the designed gains, or the norm-optimal weights and plant.
    learning_spectral_radius : float or None
        pd: the predicted per-step rate (the learning operator's spectral radius over the
        torque samples that act; for chapter 6's law, the same as
        ``learning_operator_spectral_radius``), worst over the feedback schedule.
    predicted_rates : dict or None
        pd: the rates with the first and the last step's feedback, and the worst.
    feedback : dict or None
        pd: ``{"kind": "none" | "pd" | "lqr", "fade": [hold, fade] or None, "gains"}``.
    feedback_share, initial_feedback_share : float or None
        pd: RMS feedback torque over RMS total torque in the final (first) 10 steps.
    cost_of_transport, positive_work, impact_energy_lost, step_lengths : list or None
        pd, per step: positive actuator work over ``m g`` times the step length; the work (J);
        the kinetic energy the step's impacts took (J); the step length (m).
    energy_lost_by_impact : dict of str to list, or None
        pd: per impact (``knee_strike``, ``heel_strike`` ...), per step, the kinetic energy it
        took (J).
    terrain : dict or None
        pd: ``{"roughness": H, "seed": S}`` on rough ground.
    falls : int or None
        pd: 1 if the run ended in a fall, else 0.
    reference_cost_of_transport, final_cost_of_transport, gait_cost_of_transport
        pd: the reference step's cost of transport under ``u*``, the mean over the final 10
        steps, and the optimiser's own value for an optimised reference.
    integrator : dict or None
        pd: how the trials were integrated: ``{"method": "rk4", "h": ...}`` (the default) or
        ``{"method": "dopri5", "rtol": ..., "atol": ...}`` (``--rtol``).
    kp, kd : list of list of float, shape (n_u, n_x), or None
        pd: the gains used.
    fixed_point, fixed_point_stable, fixed_point_distance, period, fixed_point_error
        The learned gait's fixed point (``period``: d-impulse only), or why none was found
        (``fixed_point_error``, pd); each is in the record only when set.
    run : ImpulseRun or PDRun or None
        The whole history (``keep_run=True`` only); not in the record.
    reference : WalkerReference or None
        pd: the reference gait (``keep_run=True`` only); not in the record.
    learned_input : StepInput or None
        pd: the learned gait's step input, the final feedforward and the feedback the run
        ended with (``keep_run=True`` only); not in the record.
    """

    method: str
    fell: bool
    steps_completed: int
    fall_reason: str | None
    rms_state_error: list[float]
    kd_scale: float
    converged: bool = False
    converged_what: str | None = None
    diverged: bool = False
    fixed_point_multipliers: list[list[float]] | None = None
    final_torque: list[float] | None = None
    slope_deg: float | None = None
    gains: str | None = None
    message: str | None = None
    final_rms_input_error: float | None = None
    rms_input_error: list[float] | None = None
    state_error_reduction: float | None = None
    learning_operator_spectral_radius: float | None = None
    learning_operator_eigenvalues: list[list[float]] | None = None
    input_block_spectral_radii: dict[str, float] | None = None
    strategy: str | None = None
    mass_error: float | None = None
    reference_summary: dict[str, Any] | None = None
    kp: list[list[float]] | None = None
    kd: list[list[float]] | None = None
    fixed_point: list[float] | None = None
    fixed_point_stable: bool | None = None
    period: float | None = None
    fixed_point_distance: float | None = None
    fixed_point_error: str | None = None
    model: str | None = None
    law: str | None = None
    reference_source: str | None = None
    law_design: dict[str, Any] | None = None
    learning_spectral_radius: float | None = None
    predicted_rates: dict[str, float] | None = None
    feedback: dict[str, Any] | None = None
    feedback_share: float | None = None
    initial_feedback_share: float | None = None
    cost_of_transport: list[float] | None = None
    positive_work: list[float] | None = None
    impact_energy_lost: list[float] | None = None
    energy_lost_by_impact: dict[str, list[float]] | None = None
    step_lengths: list[float] | None = None
    terrain: dict[str, float] | None = None
    falls: int | None = None
    reference_cost_of_transport: float | None = None
    final_cost_of_transport: float | None = None
    gait_cost_of_transport: float | None = None
    integrator: dict[str, Any] | None = None
    run: Any = None
    reference: Any = None
    learned_input: Any = None

    def to_json(self) -> dict[str, Any]:
        """The ``ilc walk-learn --json`` record: the method's keys, in a fixed order, then the
        fixed-point keys that are set (a new dict; ``run`` and ``reference`` are left out)."""
        keys = _IMPULSE_KEYS if self.method == "d-impulse" else _PD_KEYS
        out = {key: getattr(self, _ATTRIBUTE.get(key, key)) for key in keys}
        out.update(
            (key, getattr(self, key)) for key in _OPTIONAL_KEYS if getattr(self, key) is not None
        )
        return out
