"""The `ilc` command line, and the rule that run-time imports never pull in SymPy."""

import json
import subprocess
import sys

from conftest import ROOT, run_python

import generated
from ilc.cli.main import main


def test_runtime_does_not_import_sympy():
    code = (
        "import sys; import generated, ilc, ilc.cli.main, benchmarks.baselines;"
        "from generated import compass_gait;"
        "compass_gait.dynamics([0.2, -0.4, -0.8, 2.1], [0, 0]); import benchmarks.suite;"
        "bad = [m for m in sys.modules"
        " if m == 'sympy' or m.startswith('sympy.') or m == 'symbolic'];"
        "print(bad); assert not bad"
    )
    proc = run_python(code)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_models_json(capsys):
    assert main(["models", "--json"]) == 0
    models = {m["name"]: m for m in json.loads(capsys.readouterr().out)["models"]}
    assert set(models) == set(generated.manifest()["models"])
    assert {"compass_gait", "pendulum"} <= set(models)
    params = {p["name"]: p for p in models["compass_gait"]["parameters"]}
    assert params["m"]["default"] == 5.0 and params["m"]["range"] == "> 0"
    assert models["compass_gait"]["state"] == ["q1", "q2", "dq1", "dq2"]
    assert not models["pendulum"]["walker"]
    for m in models.values():  # every function a model has, whichever models are shipped
        gen = generated.get(m["name"])
        assert set(gen.function_names) <= set(m["functions"])
        assert "rollout" in m["functions"] and "rollout_sens" in m["functions"]
        if gen.is_walker:
            loop = "walk_phase" if len(m["phases"]) > 1 else "walk_segment"
            assert loop in m["functions"] and callable(getattr(gen, loop))
            events = [e["name"] for ph in m["phases"] for e in ph["events"]]
            assert events.count("heel_strike") == 1


def test_models_table(capsys):
    assert main(["models"]) == 0
    out = capsys.readouterr().out
    assert "compass_gait" in out and "m_h" in out and "Table 3-1" in out


def test_python_dash_m_ilc():
    proc = subprocess.run(
        [sys.executable, "-m", "ilc", "models"], cwd=ROOT, capture_output=True, text=True
    )
    assert proc.returncode == 0 and "pendulum" in proc.stdout


def test_console_script_exists():
    from pathlib import Path

    script = Path(sys.executable).with_name("ilc")
    proc = subprocess.run([str(script), "--help"], capture_output=True, text=True)
    assert proc.returncode == 0 and "models" in proc.stdout and "bench" in proc.stdout


def test_bench_json_schema(capsys):
    """Schema only (speed is measured by `make bench`, never asserted in tests)."""
    assert main(["bench", "--quick", "--only", "dynamics_batch", "--json"]) == 0
    entries = json.loads(capsys.readouterr().out)["benchmarks"]
    assert [e["name"] for e in entries] == ["dynamics_batch"]
    e = entries[0]
    assert set(e) >= {"name", "ours_s", "baseline", "baseline_s", "ratio"}
    assert e["ratio"] == e["baseline_s"] / e["ours_s"] and e["states_per_s"] > 0


def test_unknown_subcommand_is_a_usage_error():
    proc = subprocess.run(
        [sys.executable, "-m", "ilc", "fly"], cwd=ROOT, capture_output=True, text=True
    )
    assert proc.returncode == 2 and "invalid choice" in proc.stderr


def test_json_output_is_strict_even_for_infinite_values(capsys):
    assert (
        main(
            ["analyse", "--plant", "siso", "--law", "p", "--kp", "0.5", "--samples", "5", "--json"]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "Infinity" not in text and "NaN" not in text
    data = json.loads(text)
    assert data["trials_to_align_1e-10"] is None  # one repeated eigenvalue: no alignment time


def test_complex_dominant_eigenvector_is_reported_as_unit_pairs(capsys):
    import numpy as np

    assert (
        main(
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "pd",
                "--kp",
                "0.5,0.5",
                "--kd",
                "0.5,0.5",
                "--samples",
                "20",
                "--cyclic",
                "--json",
            ]
        )
        == 0
    )
    v = np.array(json.loads(capsys.readouterr().out)["dominant_eigenvector"])
    assert v.shape == (22, 2) and abs(np.linalg.norm(v) - 1) < 1e-12
    assert v[2, 0] > 0 and abs(v[2, 1]) < 1e-12  # first input entry real and positive


def test_bench_rejects_unknown_names(capsys):
    assert main(["bench", "--only", "nonsense"]) == 2
    assert "unknown benchmark" in capsys.readouterr().err
