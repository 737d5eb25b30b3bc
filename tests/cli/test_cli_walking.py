"""`ilc walk` and `ilc fixed-point`: JSON, falls and errors."""

import json

import pytest

from ilc.cli.main import main


def run_cli(capsys, argv):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_walk_json(capsys, tmp_path):
    code, out, _ = run_cli(
        capsys, ["walk", "--slope-deg", "-3", "--steps", "4", "--json", "--plot-dir", str(tmp_path)]
    )
    assert code == 0
    data = json.loads(out)
    assert len(data["steps"]) == 4 and data["fell"] is False and data["fall_reason"] is None
    assert set(data["steps"][0]) >= {"post_impact", "t_impact", "step_length"}
    assert len(data["steps"][0]["post_impact"]) == 4
    assert (tmp_path / "walk_stick.png").stat().st_size > 1000
    assert (tmp_path / "walk_phase.png").stat().st_size > 1000


def test_cli_walk_rtol_integrates_with_error_control(capsys):
    argv = ["walk", "--slope-deg", "-3", "--steps", "20", "--json"]
    code, out, _ = run_cli(capsys, [*argv, "--rtol", "1e-11"])
    adaptive = json.loads(out)
    code_rk4, out, _ = run_cli(capsys, argv)
    rk4 = json.loads(out)
    assert code == code_rk4 == 0 and not adaptive["fell"]
    assert adaptive["integrator"] == {"method": "dop853", "rtol": 1e-11, "atol": 1e-11}
    assert rk4["integrator"] == {"method": "rk4", "h": 1e-3}
    for a, b in zip(adaptive["steps"], rk4["steps"], strict=True):  # the same gait, to 1e-9
        assert (
            max(abs(u - v) for u, v in zip(a["post_impact"], b["post_impact"], strict=True)) < 1e-9
        )


def test_cli_walk_reports_a_fall(capsys):
    code, out, _ = run_cli(
        capsys, ["walk", "--slope-deg", "0", "--steps", "3", "--x0", "0.2,-0.4,3,0", "--json"]
    )
    data = json.loads(out)
    assert code == 1 and data["fell"] is True and data["fall_reason"] == "hip_too_low"  # README


def test_cli_fixed_point_json(capsys):
    code, out, _ = run_cli(capsys, ["fixed-point", "--slope-deg", "-3", "--json"])
    data = json.loads(out)
    assert code == 0 and data["stable"] is True and len(data["state"]) == 4
    assert 0.6 < data["period"] < 0.9 and all(len(m) == 2 for m in data["multipliers"])
    assert data["residual"] <= 1e-10


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["walk", "--slope-deg", "-3", "--steps", "3", "--x0", "0.2,-0.4,-0.8"],
            "must have 4 entries",
        ),
        (["walk", "--slope-deg", "-3", "--steps", "3", "--x0", "0.2,-0.4,inf,2"], "must be finite"),
        (["walk", "--slope-deg", "-3", "--steps", "0"], "must be a positive integer"),
        (["walk", "--slope-deg", "-3", "--steps", "2.5"], "must be a positive integer"),
        (["walk", "--slope-deg", "-3", "--steps", "many"], "must be a positive integer"),
        (["walk", "--slope-deg", "50", "--steps", "3"], "slope_deg must lie strictly between"),
        (["fixed-point", "--slope-deg", "0"], "no periodic gait"),
        (["fixed-point", "--slope-deg", "-3", "--g", "-1"], "parameter g"),
        (["walk", "--slope-deg", "-3", "--steps", "3", "--rtol", "0"], "[1e-14, 1e-2]"),
        (
            ["walk", "--slope-deg", "-3", "--steps", "3", "--rtol", "1e-9", "--plot-dir", "x"],
            "drop --rtol for figures",
        ),
    ],
)
def test_cli_bad_input_is_a_clear_error(capsys, argv, message):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
