"""Memory refusals name the flag on the command line (the keyword in the API), sizes read from
files pass the budget before they are read, huge API requests raise InputError naming the
argument, and parameters with no gait or non-finite dynamics end in one line naming them."""

from __future__ import annotations

import pytest

from ilc.cli.main import main
from ilc.errors import InputError


def _one_line_error(capsys, argv, status=2):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    assert code == status, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    return err


@pytest.mark.parametrize(
    "argv",
    [
        ["walk-learn", "--method", "pd", "--steps", "1000000", "--max-memory", "1M"],
        ["walk", "--steps", "1000000", "--max-memory", "1M"],
        [
            "learn",
            "--plant",
            "siso",
            "--law",
            "d",
            "--kd",
            "0.5",
            "--trials",
            "10000000",
            "--max-memory",
            "1M",
        ],
    ],
)
def test_memory_refusals_name_the_flag(capsys, argv, monkeypatch):
    from ilc.walker.run import pd

    monkeypatch.setattr(pd, "prepare", lambda *a, **k: pytest.fail("computed before refusing"))
    err = _one_line_error(capsys, argv)
    assert "raise it with --max-memory" in err and "max_memory" not in err


def test_the_api_names_its_keyword():
    from ilc.cli import passive_walks

    with pytest.raises(InputError, match=r"raise it with max_memory"):
        passive_walks.walk_job(-3.0, 10**6, max_memory=1024**2)


def test_a_large_reference_file_is_refused_by_size_before_it_is_read(capsys, tmp_path, monkeypatch):
    from ilc.gait import result

    big = tmp_path / "gait.json"
    big.write_text(" " * (2 * 1024**2))  # 2 MiB: its parse needs about 10 MiB
    monkeypatch.setattr(
        result.GaitResult, "load", classmethod(lambda *a, **k: pytest.fail("file was read"))
    )
    argv = ["walk-learn", "--method", "pd", "--steps", "5", "--reference", str(big)]
    err = _one_line_error(capsys, [*argv, "--max-memory", "5M"])
    assert str(big) in err and "2.0 MiB" in err and "--max-memory" in err


def test_api_huge_requests_raise_input_error_naming_the_argument():
    from ilc.cli import linear_ilc, passive_walks
    from ilc.learn.runs import learn

    problem = linear_ilc.ilc_problem("siso", "d", kd=[0.5])
    with pytest.raises(InputError, match=r"10{15} trials"):
        learn(problem.plant, problem.law, problem.reference, 10**15)
    with pytest.raises(InputError, match=r"walk of 10{15} steps"):
        passive_walks.walk_job(-3.0, 10**15)


@pytest.mark.parametrize(
    "argv, named",
    [
        (["walk-learn", "--method", "pd", "--steps", "5", "--param", "g=1"], "g=1"),
        (["walk-learn", "--method", "pd", "--steps", "5", "--param", "b=100"], "b=100"),
        (["walk-learn", "--method", "pd", "--steps", "5", "--param", "g=0.001"], "g=0.001"),
        (["walk-learn", "--method", "pd", "--steps", "5", "--param", "m=1e-300"], "m=1e-300"),
        (["walk-learn", "--method", "pd", "--steps", "5", "--param", "m_h=1e300"], "m_h=1e+300"),
        (["fixed-point", "--param", "m=1e-15"], "m=1e-15"),
        (["fixed-point", "--param", "m_h=1e20"], "m_h=1e+20"),
        (["fixed-point", "--param", "m=1e-300"], "m=1e-300"),
        (["fixed-point", "--param", "m_h=1e300"], "m_h=1e+300"),
        (["walk", "--steps", "3", "--param", "m=1e-300"], "m=1e-300"),
    ],
)
def test_extreme_parameters_end_in_one_line_naming_them(capsys, argv, named):
    err = _one_line_error(capsys, argv)
    assert named in err, err
