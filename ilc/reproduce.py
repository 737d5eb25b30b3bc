"""``ilc reproduce --out DIR [--quick]``: every thesis experiment of chapters 3-6, one report.

Output: ``DIR/figures/*.png`` (named after the thesis figures), ``DIR/results.json`` (one
record per reproduced quantity), ``DIR/report.md`` and a self-contained ``DIR/report.html``.
Everything is written into a temporary folder beside ``DIR`` and renamed into place at the
end, so a crash never leaves a half-written report. An experiment that raises is recorded as
failed, with its error, and the others still run. Results are deterministic: no timings or
paths go into ``results.json``.
"""

from __future__ import annotations

import importlib
import os
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Dict, List, Optional

from . import report
from .experiments.records import record

EXPERIMENTS = ("chapter3", "chapter4", "chapter5", "chapter6")


def _progress(i: int, n: int, name: str, stream=sys.stderr, done: Optional[float] = None, failed=False):
    filled = int(30 * (i + (1 if done is not None else 0)) / n)
    bar = "#" * filled + "." * (30 - filled)
    status = "running" if done is None else ("FAILED" if failed else f"done in {done:.1f} s")
    stream.write(f"[reproduce] [{bar}] {i + 1}/{n} {name}: {status}\n")
    stream.flush()


def run(out_dir, quick: bool = False, experiments=EXPERIMENTS, stream=sys.stderr) -> List[Dict]:
    out_dir = Path(out_dir).resolve()
    if out_dir.exists() and any(out_dir.iterdir()) and not (out_dir / "results.json").exists():
        raise ValueError(f"{out_dir} exists and is not an earlier report (no results.json): it would be "
                         "replaced; choose an empty or new folder")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=out_dir.parent))
    try:
        fig_dir = tmp / "figures"
        fig_dir.mkdir()
        records: List[Dict] = []
        durations: Dict[str, float] = {}
        for i, name in enumerate(experiments):
            _progress(i, len(experiments), name, stream)
            t0 = time.perf_counter()
            failed = False
            try:
                module = importlib.import_module(f".experiments.{name}", __package__)
                recs = module.run(fig_dir, quick=quick)
            except Exception as exc:  # an experiment's failure is a result, not the end of the report
                failed = True
                tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
                recs = [record(f"experiment {name}", name.replace("chapter", "ch. "), None, None, None, False,
                               f"failed: {tb}")]
            durations[name] = time.perf_counter() - t0
            for r in recs:
                r["experiment"] = name
            records += recs
            _progress(i, len(experiments), name, stream, durations[name], failed)
        (tmp / "results.json").write_text(report.results_json(records))
        (tmp / "report.md").write_text(report.markdown(records, fig_dir, quick, durations))
        (tmp / "report.html").write_text(report.html_page(records, fig_dir, quick, durations))
        _replace_dir(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return records


def _replace_dir(new: Path, target: Path) -> None:
    """Put ``new`` at ``target``; an old ``target`` is moved aside first and removed after."""
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        os.replace(target, old)
    os.replace(new, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
