"""`ilc walk --plot-dir`: the stick diagram, the leg's and every joint's phase portraits."""

import pytest

from ilc.cli.main import main


@pytest.mark.parametrize(
    "argv",
    [
        ["--slope-deg", "-3"],
        ["--model", "kneed_walker", "--param", "slope=-0.0504"],
    ],
)
def test_walk_writes_the_joint_portraits(capsys, tmp_path, argv):
    code = main(["walk", *argv, "--steps", "2", "--plot-dir", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    for name in ("walk_stick.png", "walk_phase.png", "walk_joints.png"):
        assert (tmp_path / name).stat().st_size > 1000
        assert f"wrote {tmp_path / name}" in out
