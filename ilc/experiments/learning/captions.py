"""Captions of the learning section's figures (learning to walk).

What each figure shows and what to look for, keyed by file stem.
"""

CAPTIONS = {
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
}
