"""Captions of the gaits section's figures (optimised reference gaits).

What each figure shows and what to look for, keyed by file stem.
"""

CAPTIONS = {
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
}
