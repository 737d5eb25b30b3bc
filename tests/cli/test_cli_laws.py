"""Every law of ilc.learn.laws through `ilc analyse --json` and `ilc learn --json`."""

import json

import pytest

from ilc.cli.main import main

LAWS = [
    ("p", ["--kp", "0,0.5"], "P"),
    ("d", ["--kd", "0,0.5"], "D"),
    ("pd", ["--kp", "0,0.1", "--kd", "0,0.5"], "PD"),
    ("pdm", ["--kp", "0,0.1", "--kd", "0,0.5"], "PD (modified, eq. 6.4)"),
    ("pi", ["--kp", "0,0.1", "--ki", "0,0.01"], "PI"),
    ("pid", ["--kp", "0,0.1", "--ki", "0,0.01", "--kd", "0,0.5"], "PID"),
    ("p-forgetting", ["--kp", "0,0.5", "--gamma", "0.1"], "P with forgetting"),
    ("anticipatory", ["--kp", "0,0.5", "--shift", "1"], "anticipatory"),
    ("q-filter", ["--kp", "0,0.1", "--kd", "0,0.5"], "Q-filtered PD"),
    (
        "q-filter",
        ["--inner-law", "d", "--kd", "0,0.5", "--q-kernel", "0.1,0.8,0.1"],
        "Q-filtered D",
    ),
    ("norm-optimal", [], "norm-optimal"),
    ("norm-optimal", ["--q-weight", "2", "--r-weight", "0.01"], "norm-optimal"),
]
IDS = [f"{name}-{i}" for i, (name, _, _) in enumerate(LAWS)]


@pytest.mark.parametrize("law, options, name", LAWS, ids=IDS)
def test_analyse_json(capsys, law, options, name):
    argv = ["analyse", "--plant", "pendulum", "--law", law, *options, "--samples", "12"]
    assert main([*argv, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["law"] == name and d["operator_shape"] == [12, 12] and d["spectral_radius"] >= 0


@pytest.mark.parametrize("law, options, name", LAWS, ids=IDS)
def test_learn_json(capsys, law, options, name):
    argv = ["learn", "--plant", "pendulum", "--law", law, *options, "--trials", "3", "--json"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["law"] == name and d["trials_completed"] == 3 and not d["diverged"]


def test_norm_optimal_learns_fast(capsys):
    argv = ["learn", "--plant", "pendulum", "--law", "norm-optimal", "--trials", "5", "--json"]
    assert main(argv) == 0
    rms = json.loads(capsys.readouterr().out)["rms_input_error"]
    assert rms[-1] < 0.05 * rms[0]


@pytest.mark.parametrize(
    "options, message",
    [
        (["--law", "pi", "--kp", "0,1"], "law pi needs the gain ki"),
        (["--law", "pid", "--kp", "0,1", "--ki", "0,1"], "needs the gain kd"),
        (["--law", "p", "--kp", "0,1", "--gamma", "0.5"], "law p has no option gamma"),
        (["--law", "anticipatory", "--kp", "0,1"], "needs the option shift"),
        (["--law", "anticipatory", "--kp", "0,1", "--shift", "-1"], "non-negative integer"),
        (["--law", "q-filter", "--kd", "0,1"], "needs the gain kp"),
        (["--law", "q-filter", "--inner-law", "nope", "--kd", "0,1"], "unknown inner law"),
        (["--law", "d", "--kd", "0,1", "--inner-law", "d"], "no option inner"),
        (["--law", "d", "--kd", "0,1", "--q-weight", "1"], "no option q_weight"),
        (["--law", "norm-optimal", "--kp", "0,1"], "has no gain kp"),
        (["--law", "norm-optimal", "--r-weight", "0"], "must be positive"),
        (["--law", "pi", "--kp", "0,1", "--ki", "1"], "ki needs 2 value(s)"),
        (["--law", "nonsense"], "unknown law 'nonsense'; choose one of p, d, pd, pdm, pi"),
    ],
)
def test_law_options_are_checked_in_one_line(capsys, options, message):
    try:
        status = main(["analyse", "--plant", "pendulum", *options])
    except SystemExit as exc:
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2 and message in err and len(err.strip().splitlines()) == 1, err
