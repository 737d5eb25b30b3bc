"""Captions of chapter 6's figures (the compass gait learns to walk).

What each figure shows and what to look for, keyed by file stem.
"""

_WALKER_RATES = (
    "Rates computed from torque errors below 1e-9 of the largest (the floor where learning "
    "stalls) are not drawn; the y axis is clipped at 1.5 times the dashed line, so the spikes "
    "where an error component crosses zero run off it."
)

CAPTIONS = {
    "fig_6_1_torques_flat": (
        "Cyclic D-ILC with impulses on flat ground: the ankle and hip impulses learned each "
        "step over 500 steps. Look for them settling to constants (about 20 steps in the "
        "thesis)."
    ),
    "fig_6_2_phase_flat": (
        "Phase portrait of one leg over the last 10 steps of the flat-ground impulse run: the "
        "curves lie on one closed orbit, a periodic gait."
    ),
    "fig_6_3_torques_slope": (
        "Cyclic D-ILC impulses down the -3 degree slope: ankle and hip impulse per step, "
        "settling to constants (about 40 steps in the thesis)."
    ),
    "fig_6_4_phase_slope": (
        "Phase portrait of one leg over the last 10 steps of the slope impulse run: one closed "
        "orbit."
    ),
    "fig_6_5_torques_slope_kd_0.1": (
        "Cyclic D-ILC impulses down the slope with the learning gain Kd scaled by 0.1: the "
        "impulses converge to the same gait more slowly."
    ),
    "fig_6_6_ankle_torque": (
        "PD-ILC headline run: the ankle torque at the samples of the first step (zero) and the "
        "last step, against the reference u* (dashed, on top). The last step's torque lies "
        "under the reference."
    ),
    "fig_6_7_hip_torque": (
        "As fig. 6.6 for the hip torque: first step, last step and the reference u* (dashed, "
        "on top), which the learned torque matches."
    ),
    "fig_6_8_angle_q1": (
        "Stance-leg angle q1 at the samples of the last step, re-simulated on flat ground with "
        "the learned torques, against the reference gait (dashed, on top): they coincide."
    ),
    "fig_6_9_angle_q2": (
        "Inter-leg (hip) angle q2 at the samples of the last step against the reference gait "
        "(dashed, on top): they coincide."
    ),
    "fig_6_10_ankle_input_error": (
        "|du1(i, k)|, the ankle torque error at every sample, per step (log scale). It changes "
        "little during the slope continuation, then falls by ten decades once the ground is "
        "flat."
    ),
    "fig_6_11_ankle_rates": (
        "Per-step convergence rates of the ankle torque error at every other sample, with the "
        f"learning operator's spectral radius dashed. {_WALKER_RATES}"
    ),
    "fig_6_12_hip_input_error": (
        "|du2(i, k)|, the hip torque error at every sample, per step: as fig. 6.10 for the hip."
    ),
    "fig_6_13_hip_rates": (
        "Per-step convergence rates of the hip torque error at every other sample, with the "
        f"learning operator's spectral radius dashed. {_WALKER_RATES}"
    ),
    "fig_6_14_rms_loglog": (
        "RMS state and input errors per step of the headline run (log-log). Both stay high "
        "while the slope flattens (the first 1000 steps; 300 in a quick run), then drop by "
        "many decades to a floor once the ground is flat."
    ),
    "fig_6_14b_rms_model_free": (
        "The headline run on a robot whose masses are 15 % off the model, same gains and "
        "reference: the RMS errors still fall, so the learning needs no exact model."
    ),
    "fig_6_15_phase_0": (
        "Stance-leg (ankle) joint over the last step with the learned torques: q1 against dq1 "
        "from the start of the step (circle) to heel strike (square)."
    ),
    "fig_6_16_phase_1": (
        "Hip joint over the last step with the learned torques: q2 against dq2 from the start "
        "(circle) to heel strike (square)."
    ),
    "fig_6_17_rms_thesis_gains": (
        "RMS state and input errors per step with the section 6.3 gains, same start and "
        "continuation (log-log). The errors do not converge and the walker falls: the "
        "linearised loop with these gains has spectral radius above 1 about this reference."
    ),
    "fig_6_predicted_vs_observed": (
        "Learning from 0.99 u*, near the reference: the observed RMS state error per step "
        "against rms(0) rho^k, rho the learning operator's spectral radius (dashed). The slopes "
        "match."
    ),
    "anim_6_learned_flat": (
        "Animation: the learned gait walking four steps on flat ground with the final learned "
        "feedforward torques alone (no feedback), from its fixed point. Stance leg blue, swing "
        "leg red dashed."
    ),
}
