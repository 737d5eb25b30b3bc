"""The memory a sweep's rows take, measured against the estimate the budget check uses."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

from conftest import ROOT

from ilc.sweep.capacity import ROW_BYTES

MEASURE = textwrap.dedent(
    """
    import json, os, sys
    from ilc.sweep.store import JOURNAL_KEY, FORMAT, SweepStore, canonical
    path, n = sys.argv[1], int(sys.argv[2])
    settings = canonical({"kind": "uncertainty", "points": n})
    row = json.loads(sys.argv[3])
    with open(path + ".journal.jsonl", "w") as fh:
        fh.write(json.dumps({JOURNAL_KEY: FORMAT, "settings": settings}) + "\\n")
        for i in range(n):
            fh.write(json.dumps({**row, "point": i, "m": 5.0 + i * 1e-6}) + "\\n")
    def rss():  # this image's peak: ru_maxrss would carry the forking worker's peak over exec
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    base = rss()
    store = SweepStore.open(path, settings, flush_every=1e9)  # a resume: the journal read
    store.flush()  # and the Parquet rewrite
    os.close(store._fd)
    store = SweepStore.open(path, settings)  # a resume from the file and the journal
    print((rss() - base) / n)
    """
)

ROW = {
    "m_h": 10.0, "a": 0.5, "roughness": 0.0, "gait_exists": True, "gait_stable": True,
    "gait_spectral_radius": 0.58, "gait_period": 0.73, "learning_converged": False,
    "learning_succeeded": True, "learning_reduction": 12.5, "learning_fell": False,
    "fall_step": -1, "final_rms_state_error": 1e-3, "status": "ok", "error": "",
    "wall_time_s": 0.1,
}  # fmt: skip


def test_the_row_estimate_holds_what_a_resume_measures(tmp_path):
    # A row of an uncertainty study with learning (the widest of the studies).
    out = subprocess.run(
        [sys.executable, "-c", MEASURE, str(tmp_path / "s.parquet"), "40000", json.dumps(ROW)],
        capture_output=True, text=True, check=True, timeout=120, cwd=ROOT,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
    )  # fmt: skip
    measured = float(out.stdout)
    assert ROW_BYTES / 2 <= measured <= ROW_BYTES, measured
