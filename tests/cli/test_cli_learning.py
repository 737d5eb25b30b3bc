"""`ilc analyse` and `ilc learn`: JSON, figures and errors."""

import json

import numpy as np
import pytest

from ilc.cli.main import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "d",
                "--kd",
                "0.5,0.5,1",
                "--samples",
                "20",
            ],
            "needs 2 value",
        ),
        (
            ["analyse", "--plant", "pendulum", "--law", "d", "--kd", "0.5,0.5", "--samples", "1"],
            "M must be an integer >= 2",
        ),
        (
            ["analyse", "--plant", "pendulum", "--law", "x", "--kd", "0.5,0.5", "--samples", "20"],
            "unknown law",
        ),
        (
            ["learn", "--plant", "siso", "--law", "d", "--kd", "nan", "--trials", "5"],
            "must be finite",
        ),
    ],
)
def test_cli_bad_input(capsys, argv, message):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err


def test_cli_analyse_json(capsys):
    assert (
        main(
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "pd",
                "--kd",
                "0.5,0.5",
                "--kp",
                "0.05,0.05",
                "--samples",
                "20",
                "--cyclic",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["spectral_radius"] == pytest.approx(0.9949, abs=5e-5)
    assert len(data["eigenvalues"]) == 10 and all(len(e) == 2 for e in data["eigenvalues"])
    v = np.array(data["dominant_eigenvector"])
    assert abs(np.linalg.norm(v) - 1) < 1e-12 and v[2] > 0 and data["sigma_max"] > 0


def test_cli_learn_json_and_plots(capsys, tmp_path):
    code = main(
        [
            "learn",
            "--plant",
            "pendulum",
            "--law",
            "d",
            "--kd",
            "0,0.5",
            "--trials",
            "200",
            "--json",
            "--plot-dir",
            str(tmp_path),
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and not data["diverged"] and len(data["rms_input_error"]) == 200
    assert (
        data["rms_input_error"][-1] < data["rms_input_error"][0]
        and len(data["rms_state_error"]) == 200
    )
    assert (tmp_path / "learn_rms.png").exists() and (tmp_path / "learn_tracking.png").exists()


def test_cli_learn_reports_divergence(capsys):
    code = main(
        ["learn", "--plant", "pendulum", "--law", "d", "--kd", "0,60", "--trials", "300", "--json"]
    )
    captured = capsys.readouterr()
    assert code == 1 and json.loads(captured.out)["diverged"] is True and "diverged" in captured.err
