"""Captions of chapter 3's figures (passive walking): what each shows and what to look for."""

_STICK = "Stance leg solid blue, swing leg dotted red, later snapshots of a step darker."

CAPTIONS = {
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
    "anim_3_passive_slope": (
        "Animation: the passive compass gait on its -3 degree limit cycle, the last four steps "
        "of the walk of fig. 3.6 (stance leg blue, swing leg red dashed). The legs swap roles "
        "at every heel strike."
    ),
}
