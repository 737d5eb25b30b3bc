"""The caption of every figure the experiments write: what it shows and what to look for.

Keys are figure and animation file stems (``fig_3_6_stick_slope``,
``anim_3_passive_slope``); the report prints the caption under the figure (``<figcaption>``
in HTML, a line of text in Markdown). A test checks that every figure a run writes has one.
"""

from __future__ import annotations

from typing import Dict

from ilc.experiments.captions_sweeps import SWEEP_CAPTIONS

_RATES = (
    "Rates computed from errors below 1e-13 of the largest (rounding noise) are not drawn; the "
    "y axis is clipped (at most 1.5 times the dashed line), so the spikes where a component "
    "crosses zero run off it."
)
_WALKER_RATES = (
    "Rates computed from torque errors below 1e-9 of the largest (the floor where learning "
    "stalls) are not drawn; the y axis is clipped at 1.5 times the dashed line, so the spikes "
    "where an error component crosses zero run off it."
)
_STICK = "Stance leg solid blue, swing leg dotted red, later snapshots of a step darker."

CAPTIONS: Dict[str, str] = {
    # chapter 3: passive walking
    "fig_3_3_stick_flat": (
        "Ten passive steps on flat ground from the thesis' initial state: the first three "
        f"large, all ten as a strip below. {_STICK} Look for the steps getting shorter: every "
        "heel strike takes energy away and there is no slope to give it back."
    ),
    "fig_3_4_phase_flat": (
        "Angle and angular velocity of one leg over the ten flat-ground steps (it is the stance "
        "leg in odd steps and the swing leg in even ones); the vertical segments are the "
        "velocity jumps at heel strike. The loops shrink step by step instead of closing."
    ),
    "fig_3_6_stick_slope": (
        "The passive gait walking down the -3 degree slope (30 steps, 12 in a quick run): the "
        f"last three steps large, every step as a strip below. {_STICK} Look for the steps "
        "becoming identical: the walk settles onto a limit cycle."
    ),
    "fig_3_7_limit_cycle_slope": (
        "Phase portrait of one leg down the -3 degree slope: after a few steps the curve "
        "retraces the same closed orbit (with its jumps at heel strike), the stable limit cycle "
        "of section 3.4.2."
    ),
    "fig_3_7b_multipliers_slope": (
        "Floquet multipliers (eigenvalues of the linearised step-to-step map) of the passive "
        "-3 degree gait's fixed point. All lie inside the unit circle, so the limit cycle is "
        "stable."
    ),
    "fig_3_8_linear_vs_nonlinear": (
        "The four states q1, q2 (rad) and dq1, dq2 (rad/s) over the first flat-ground step, "
        "nonlinear model (solid) against the linearised one (dashed) from the same start. Look "
        "for how close the curves stay: the thesis calls the linear model 'close'."
    ),
    "fig_3_9_phase_hip_mass": (
        "Phase portraits of one leg on flat ground with the hip mass at 80, 100 and 120 % of "
        "its default. All three walks complete; the hip mass changes the orbit's size only a "
        "little."
    ),
    "fig_3_10_phase_leg_mass": (
        "Phase portraits of one leg on flat ground with the leg mass at 80, 100 and 120 % of "
        "its default. All three walks complete; compare the orbit sizes with fig. 3.9."
    ),
    # chapter 4: D-ILC, identical initial conditions
    "fig_4_2_sv_eig_siso": (
        "Singular values of the SISO D-ILC input-error operator T (M = 20) against the moduli "
        "of its eigenvalues, all 0.75. The largest singular value bounds the per-trial decrease "
        "of ||du|| (Cor. 4.2); the eigenvalue sets the eventual rate."
    ),
    "fig_4_3_input_errors_siso": (
        "|du(i, k)| at every other sample over all trials (eq. 4.44 iterated exactly, so the "
        "errors fall far below rounding level). Later samples start decaying later and then run "
        "parallel: the Jordan-block structure of T."
    ),
    "fig_4_4_short_range_siso": (
        "The first 2M = 40 trials of fig. 4.3: the transient, in which the later samples of the "
        "input error hardly decrease yet."
    ),
    "fig_4_5_medium_range_siso": (
        "Trials 40-400 of fig. 4.3: every component decays geometrically, the lines becoming "
        "parallel at slope log10(0.75) per trial."
    ),
    "fig_4_6_long_range_siso": (
        "The last 400 trials of fig. 4.3: straight parallel lines, the long-term decay at the "
        "eigenvalue 0.75."
    ),
    "fig_4_7_rates_siso": (
        "Per-sample convergence rates |du(i, k+1)| / |du(i, k)| of the SISO example, with the "
        "eigenvalue 0.75 dashed. They approach 0.75 from above only algebraically, later "
        "samples more slowly (Thm. 4.1)."
    ),
    "fig_4_8_rate_bounds_siso": (
        "The rate of the whole input error ||du(k+1)|| / ||du(k)|| between its bounds: it never "
        "exceeds sigma_max(T) (Cor. 4.2) and tends to |eig(T)| = 0.75 slowly."
    ),
    "fig_4_10_11_tracking_pendulum": (
        "Pendulum D-ILC, case 1: the input u and the states theta, omega over the 40 samples "
        "of a swing, desired (crosses), first swing (dotted) and last swing (solid). The last "
        "swing lies on the crosses."
    ),
    "fig_4_12_rms_pendulum_case1": (
        "RMS input and state errors per swing, case 1 (Kd = [0, 1] x 0.5, eig(T) = 0.9754), "
        "log scale. They fall to the rounding level (about 1e-15) and stay there (Table 4-2)."
    ),
    "fig_4_13_input_error_pendulum": (
        "|du(i, k)| at six samples over the swings, case 1. Look for the transient growth "
        "before the decay (||T^k|| grows first although the spectral radius is 0.975) and the "
        "floor at rounding level."
    ),
    "fig_4_17_rates_pendulum": (
        "Per-sample convergence rates of case 1 with eig(T) = 0.9754 dashed: they settle just "
        f"above the eigenvalue, approaching it slowly. {_RATES}"
    ),
    "fig_4_18_rms_pendulum_case2": (
        "RMS input and state errors per swing, case 2 (Kd = [1, 1] x 0.5, eig(T) = 0.9748): "
        "like case 1, reaching the rounding level about 200 swings earlier."
    ),
    "fig_4_19_input_error_pendulum_case2": (
        "|du(i, k)| at four samples over the swings, case 2: decay to the rounding level."
    ),
    "fig_4_20_rates_pendulum_case2": (
        f"Per-sample convergence rates of case 2 with eig(T) = 0.9748 dashed. {_RATES}"
    ),
    "fig_4_21_rms_pendulum_case3": (
        "RMS input and state errors per swing, case 3 (Kd = [1, 0] x 0.5): eig(T) = 0.9994, so "
        "the errors decay far more slowly (20,000 swings; 4,000 in a quick run)."
    ),
    "fig_4_22_rates_pendulum_case3": (
        f"Per-sample convergence rates of case 3 with eig(T) = 0.9994 dashed. {_RATES}"
    ),
    # chapter 5: cyclic ILC on the pendulum
    "fig_5_eigenvalues_case1": (
        "Eigenvalues of the cyclic (no-reset) D-ILC operator, case 1, with the unit circle: "
        "one eigenvalue sits exactly at 1, so one error direction is never learned (Thm. 5.1)."
    ),
    "fig_5_eigenvalues_case2": (
        "Eigenvalues of the cyclic PD-ILC operator, case 2 (Kp = Kd = 0.5): all inside the unit "
        "circle, the largest a complex pair of modulus 0.9944."
    ),
    "fig_5_eigenvalues_case3": (
        "Eigenvalues of the cyclic PD-ILC operator, case 3 (Kp = 0.05, Kd = 0.5): all inside "
        "the unit circle, the largest real, 0.9949, then 0.9762."
    ),
    "fig_5_1_rms_cyclic_case1": (
        "RMS initial-state and input errors per swing, cyclic D-ILC (case 1). The input error "
        "settles at a constant offset instead of vanishing: the eigenvalue 1 of fig. 5 "
        "eigenvalues case 1."
    ),
    "fig_5_2_3_tracking_cyclic_d": (
        "Cyclic D-ILC: input u and states theta, omega over a swing, desired (crosses), first "
        "and last swing. The velocity omega is tracked, while the angle theta and the input "
        "keep an offset."
    ),
    "fig_5_4_input_error_cyclic_d": (
        "Input error du(i, k) (signed) at four samples, cyclic D-ILC: each converges to a "
        "nonzero constant, the eigenvector of the eigenvalue 1 (eq. 5.35)."
    ),
    "fig_5_7_velocity_error_cyclic_d": (
        "|d omega(i, k)|, the angular-velocity error at four samples, cyclic D-ILC: it decays "
        "although the input error does not (fig. 5.4)."
    ),
    "fig_5_9_rms_cyclic_case2": (
        "RMS initial-state and input errors per swing, cyclic PD-ILC with Kp = Kd (case 2): "
        "both fall to the rounding level (spectral radius 0.9944)."
    ),
    "fig_5_12_input_error_cyclic_case2": (
        "|du(i, k)| at four samples, case 2. The dominant eigenvalues are a complex pair, so "
        "the components oscillate (dips where they cross zero) while they decay."
    ),
    "fig_5_13_rates_cyclic_case2": (
        "Per-sample convergence rates of case 2 with max |eig(T)| = 0.9944 dashed: the "
        "oscillating components make the rates swing about the dashed line rather than settle "
        f"on it. {_RATES}"
    ),
    "fig_5_14_rms_cyclic_case3": (
        "RMS initial-state and input errors per swing, cyclic PD-ILC with Kp << Kd (case 3): "
        "convergence to the rounding level at the real dominant eigenvalue 0.9949."
    ),
    "fig_5_17_input_error_cyclic_case3": (
        "|du(i, k)| at four samples, case 3: smooth geometric decay (real dominant eigenvalue) "
        "down to the rounding level."
    ),
    "fig_5_18_rates_cyclic_case3": (
        "Per-sample convergence rates of case 3 with max |eig(T)| = 0.9949 dashed: they settle "
        f"on it once the second eigenvalue (0.9762) has died out. {_RATES}"
    ),
    "fig_5_21_stability_map": (
        "Spectral radius of cyclic PD-ILC over the gain scales Kp = a [1, 1], Kd = b [1, 1] "
        "(colour clipped at 2); the white contour is radius 1. Inside it learning converges: "
        "a bounded stable sector, as in thesis fig. 5.21."
    ),
    # chapter 6: the compass gait learns to walk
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
    # animations
    "anim_3_passive_slope": (
        "Animation: the passive compass gait on its -3 degree limit cycle, the last four steps "
        "of the walk of fig. 3.6 (stance leg blue, swing leg red dashed). The legs swap roles "
        "at every heel strike."
    ),
    "anim_6_learned_flat": (
        "Animation: the learned gait walking four steps on flat ground with the final learned "
        "feedforward torques alone (no feedback), from its fixed point. Stance leg blue, swing "
        "leg red dashed."
    ),
    # beyond the thesis: walkers with knees
    "fig_walkers_1_kneed_stick": (
        "The passive kneed walker down a 0.0504 rad slope, from its gait with the hip and knee "
        "rates kicked by 0.03 rad/s (12 steps, 6 in a quick run). Stance leg solid blue, swing "
        "leg dotted red, knees as open circles. Look for the swing knee bending early in the "
        "step and straightening before the heel strike, and the steps becoming identical."
    ),
    "fig_walkers_2_kneed_joints": (
        "Each joint's angle against its rate over the same walk, one panel per coordinate: q1 "
        "stance leg, q2 swing thigh, q3 swing knee. Triangles mark the knee strike (filled "
        "before, open after), squares the heel strike; dashed segments are the velocity jumps. "
        "Look for q3 leaving zero, returning to it at the knee strike and staying there."
    ),
    "fig_walkers_3_kneed_multipliers": (
        "Floquet multipliers of the passive kneed gait's step map. All lie inside the unit "
        "circle (stable); three are zero, because every post-impact state has both feet on the "
        "ground and the new swing knee straight and at rest."
    ),
    "anim_walkers_kneed": (
        "The last three steps of the kneed walk, animated: the swing knee folds, swings "
        "through, locks, and the straight leg strikes the ground."
    ),
    "fig_walkers_4_rabbit_stick": (
        "The five-link RABBIT walking on flat ground under the virtual-constraint PD "
        "controller, four steps of its periodic gait (0.37 m in 0.92 s). Stance leg solid blue, "
        "swing leg dotted red, torso grey. Look for the stance knee staying slightly bent, the "
        "torso leaning a little forward, the swing knee folding to clear the ground and "
        "straightening just before the heel strike, and every step being the same."
    ),
    "fig_walkers_5_rabbit_joints": (
        "RABBIT: each joint's angle against its rate (q1 stance tibia from the vertical, q2 "
        "stance knee, q3 torso and q4 swing femur from the stance femur, q5 swing knee), "
        "walking 20 steps (6 in a quick run) from the periodic gait with every rate "
        "5 % faster; squares mark the heel strikes, dashed segments the jumps. Look for the "
        "first steps off the orbit and the later ones on one closed curve; q1's rate stays "
        "negative (the phase variable only decreases)."
    ),
    "fig_walkers_6_rabbit_torques": (
        "RABBIT over one step of its periodic gait. Top: the four motor torques, held over "
        "2 ms samples; the largest, under 40 N m, is the swing hip's right after the impact. "
        "Bottom: the ground's force on the stance foot, m (a_com - g) from the centre of mass's "
        "second differences. Look for the normal force staying well above zero (the foot does "
        "not lift off), near the weight mid-step and lower at the step's ends, and the "
        "tangential force small against it (a friction coefficient of 0.21 suffices)."
    ),
    "anim_walkers_rabbit": (
        "RABBIT walking its periodic gait on flat ground, animated (the last steps of the "
        "walk of fig_walkers_4): the swing knee folds and swings through while the torso stays "
        "nearly upright."
    ),
    # beyond the thesis: optimised gaits
    "fig_gaits_1_torques_optimised": (
        "Ankle and hip torques of the least-torque compass gait on flat ground, at the period "
        "and step length of the chapter-6 PD reference (20 collocation intervals, the torque "
        "held on each). Compare with the next figure: the same kind of profile, with less "
        "torque overall (the cost in the table)."
    ),
    "fig_gaits_2_torques_reference": (
        "The chapter-6 PD reference's torque samples (0.1 s) over its step; the dashed line is "
        "its heel strike. This is what walking ILC learns towards today; the optimised gait of "
        "the previous figure meets the same period and step length with less torque."
    ),
    "fig_gaits_3_cost_of_transport": (
        "Cost of transport (positive actuator work over m g times the distance) of the compass "
        "gait on flat ground against speed, each speed warm-started from the one before; "
        "squares (right axis): the step length the optimiser chose. Look for the cost rising "
        "with speed while the steps lengthen."
    ),
    # beyond the thesis: learning to walk
    "fig_learning_1_convergence": (
        "RMS state error per step while RABBIT (LQR feedback kept) and the kneed walker (from "
        "zero feedforward, LQR faded over steps 300-1000) learn their optimised flat gaits by "
        "norm-optimal ILC; dashed: each run's predicted rate from its first step. Look for "
        "the fall of many decades, close to the predicted slope, and for the kneed walker "
        "staying down while its feedback fades."
    ),
    "fig_learning_2_feedback_share": (
        "The feedback's share of the torque per step (RMS feedback over RMS total). RABBIT "
        "keeps its feedback, yet its share falls with the error, because learning supplies "
        "the torque; the kneed walker's share falls, then drops to nothing as it fades."
    ),
    "fig_learning_3_norm_optimal": (
        "The compass gait from 1 % below the reference torques: eq. 6.4 with designed gains "
        "against norm-optimal ILC, robust and tuned on the nominal model; dashed, each law's "
        "predicted rate. Look for each run following its own dashed line: the learning "
        "operator predicts the rate of any law, and the fast nominal design pays for its "
        "speed with robustness (the table)."
    ),
    "fig_learning_4_roughness": (
        "RMS post-impact state error against the ground's roughness for the passive gait "
        "(-3 degree slope), the learned flat gait's torques replayed, and the learned gait "
        "that keeps learning; open circles: walks that fell; dotted: each gait's bisected "
        "limit, dashed: H = 5 mm. Look for the learning gait's error staying low and its limit "
        "lying far to the right of the others'."
    ),
    **SWEEP_CAPTIONS,
}


def caption(stem: str) -> str:
    """The caption of figure ``stem``; ``KeyError`` (naming it) if it has none."""
    try:
        return CAPTIONS[stem]
    except KeyError:
        raise KeyError(f"figure {stem!r} has no caption in ilc/experiments/captions.py") from None
