"""Captions of the walkers section's figures (walkers with knees).

What each figure shows and what to look for, keyed by file stem.
"""

CAPTIONS = {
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
}
