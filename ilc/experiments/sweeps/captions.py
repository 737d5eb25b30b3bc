"""Captions of the sweeps section's figures: what each shows and what to look for."""

CAPTIONS = {
    "fig_sweeps_1_walk_gains": (
        "Walking gain map of the compass gait: chapter 6's learning (600 steps, slope "
        "continuation) at every scaling of the designed Kp and Kd; colour: log10 of the final "
        "RMS state error; red crosses: falls; white rings: points where the linearised "
        "learning loop's prediction (spectral radius below 1) and the outcome disagree (a "
        "fall or a divergence where convergence was predicted, or the reverse). Look for the "
        "converged region around the designed gains (1, 1) and for where it ends: the rings "
        "show the linear analysis' blind spots."
    ),
    "fig_sweeps_2_uncertainty": (
        "Section 3.7 as a Monte Carlo study: hip mass, leg mass and the leg's split a/b each "
        "within +-20 % of the model, one robot per point, plotted by its hip and leg masses. "
        "Green: the robot keeps a passive gait and walks all 1000 steps while learning with "
        "the nominal reference and gains; orange: it keeps its gait but falls while learning; "
        "red crosses: no passive gait. Look for how far from the nominal robot (10 kg, 5 kg) "
        "learning still walks, and for the direction of the falls."
    ),
}
