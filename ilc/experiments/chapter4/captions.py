"""Captions of chapter 4's figures (D-ILC, identical initial conditions).

What each figure shows and what to look for, keyed by file stem.
"""

RATES_NOTE = (
    "Rates computed from errors below 1e-13 of the largest (rounding noise) are not drawn; the "
    "y axis is clipped (at most 1.5 times the dashed line), so the spikes where a component "
    "crosses zero run off it."
)

CAPTIONS = {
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
        f"above the eigenvalue, approaching it slowly. {RATES_NOTE}"
    ),
    "fig_4_18_rms_pendulum_case2": (
        "RMS input and state errors per swing, case 2 (Kd = [1, 1] x 0.5, eig(T) = 0.9748): "
        "like case 1, reaching the rounding level about 200 swings earlier."
    ),
    "fig_4_19_input_error_pendulum_case2": (
        "|du(i, k)| at four samples over the swings, case 2: decay to the rounding level."
    ),
    "fig_4_20_rates_pendulum_case2": (
        f"Per-sample convergence rates of case 2 with eig(T) = 0.9748 dashed. {RATES_NOTE}"
    ),
    "fig_4_21_rms_pendulum_case3": (
        "RMS input and state errors per swing, case 3 (Kd = [1, 0] x 0.5): eig(T) = 0.9994, so "
        "the errors decay far more slowly (20,000 swings; 4,000 in a quick run)."
    ),
    "fig_4_22_rates_pendulum_case3": (
        f"Per-sample convergence rates of case 3 with eig(T) = 0.9994 dashed. {RATES_NOTE}"
    ),
}
