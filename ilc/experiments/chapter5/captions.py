"""Captions of chapter 5's figures (cyclic ILC on the pendulum).

What each figure shows and what to look for, keyed by file stem.
"""

from ilc.experiments.chapter4.captions import RATES_NOTE

CAPTIONS = {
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
        f"on it. {RATES_NOTE}"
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
        f"on it once the second eigenvalue (0.9762) has died out. {RATES_NOTE}"
    ),
    "fig_5_21_stability_map": (
        "Spectral radius of cyclic PD-ILC over the gain scales Kp = a [1, 1], Kd = b [1, 1] "
        "(colour clipped at 2); the white contour is radius 1. Inside it learning converges: "
        "a bounded stable sector, as in thesis fig. 5.21."
    ),
}
