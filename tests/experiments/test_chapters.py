"""The chapter experiments: records and figures.

The runs are the session's shared ``ilc experiment NAME --quick --json --plot-dir DIR`` runs
(``tests/shared_runs.py``), one per section, which the caption and determinism tests also read.
"""

import pytest


@pytest.mark.parametrize("chapter", ["chapter4", "chapter5", "walkers", "gaits", "learning"])
def test_chapter_experiments_quick(chapter_run, chapter):
    run = chapter_run(chapter)
    assert run.code == 0 and run.data["experiment"] == chapter and not run.failures(), (
        run.failures()
    )
    assert len(run.written("fig_*.png")) >= {"walkers": 6, "gaits": 3, "learning": 4}.get(
        chapter, 6
    )


def test_chapter3_experiment_writes_the_thesis_figures(chapter_run):
    run = chapter_run("chapter3")
    figures = run.figures
    assert run.code == 0 and not run.failures()
    for name in (
        "fig_3_3_stick_flat",
        "fig_3_4_phase_flat",
        "fig_3_6_stick_slope",
        "fig_3_7_limit_cycle_slope",
        "fig_3_8_linear_vs_nonlinear",
        "fig_3_9_phase_hip_mass",
        "fig_3_10_phase_leg_mass",
    ):
        assert (figures / f"{name}.png").stat().st_size > 5000, name


def test_chapter6_experiment_quick(chapter_run):
    run = chapter_run("chapter6")
    figures = run.figures
    assert run.code == 0 and not run.failures(), run.failures()
    by = {r["quantity"]: r["reproduced"] for r in run.data["results"]}
    basin = next(v for k, v in by.items() if k.startswith("basin"))
    assert basin >= 0.5
    assert next(
        v for k, v in by.items() if k.startswith("section 6.3 gains, same start")
    ).startswith("fell at step")
    assert (
        next(v for k, v in by.items() if k.startswith("headline: RMS state error reduction")) >= 1e4
    )
    assert (
        next(
            v
            for k, v in by.items()
            if k.startswith("section 6.3 gains: spectral radius of the whole")
        )
        > 1
    )
    for name in (
        "fig_6_1_torques_flat",
        "fig_6_3_torques_slope",
        "fig_6_5_torques_slope_kd_0.1",
        "fig_6_14_rms_loglog",
        "fig_6_15_phase_0",
        "fig_6_17_rms_thesis_gains",
    ):
        assert (figures / f"{name}.png").exists(), name
