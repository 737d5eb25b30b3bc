"""The main job: `ilc reproduce`, its results, report and self-contained HTML."""

import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import ROOT
from ilc import report, reproduce

THESIS_TEXT = sorted((ROOT.parent / "shared" / "seed").glob("*.txt"))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "out"
    log = io.StringIO()
    records = reproduce.run(out, quick=True, stream=log)
    return out, records, log.getvalue()


def test_quick_reproduction_is_all_ok(quick_run):
    out, records, log = quick_run
    assert all(r["ok"] for r in records), [r for r in records if not r["ok"]]
    assert {r["experiment"] for r in records} == set(reproduce.EXPERIMENTS)
    saved = json.loads((out / "results.json").read_text())
    assert saved == json.loads(report.results_json(records))
    keys = {"quantity", "section", "thesis", "reproduced", "tolerance", "ok", "note"}
    assert all(keys <= set(r) for r in saved)
    assert "4/4 chapter6: done" in log  # progress across experiments
    for name in ("fig_3_3_stick_flat", "fig_4_2_sv_eig_siso", "fig_5_21_stability_map", "fig_6_14_rms_loglog"):
        assert (out / "figures" / f"{name}.png").exists(), name
    md = (out / "report.md").read_text()
    assert "QUICK run" in md and md.count("## Chapter") == 4 and "](figures/fig_3_3_stick_flat.png)" in md
    assert "QUICK run" in (out / "report.html").read_text()


def _printed_forms(value):
    """Ways the OCR text writes a number: plain, or a scientific mantissa like '1.2015 e-015'."""
    v = float(value)
    forms = {repr(v), f"{v:.4e}".split("e")[0]}
    if v.is_integer():
        forms.add(str(int(v)))
    return forms


@pytest.mark.skipif(not THESIS_TEXT, reason="the thesis text (shared/seed) is not beside the repository")
def test_every_thesis_value_is_printed_in_the_thesis(quick_run):
    text = THESIS_TEXT[0].read_text()
    _, records, _ = quick_run
    cited = [r for r in records if r["thesis"] is not None]
    assert len(cited) >= 15
    for r in cited:
        for value in (r["thesis"] if isinstance(r["thesis"], list) else [r["thesis"]]):
            assert any(form in text for form in _printed_forms(value)), (r["quantity"], value)


def test_two_runs_give_the_same_results(quick_run, tmp_path):
    out, _, _ = quick_run
    reproduce.run(tmp_path / "again", quick=True, stream=io.StringIO())
    assert (tmp_path / "again" / "results.json").read_bytes() == (out / "results.json").read_bytes()


def test_a_failing_experiment_is_reported_and_the_rest_written(tmp_path):
    records = reproduce.run(tmp_path / "out", quick=True, experiments=("chapter3", "no_such_chapter"),
                            stream=io.StringIO())
    failed = [r for r in records if not r["ok"]]
    assert len(failed) == 1 and "failed" in failed[0]["note"] and failed[0]["experiment"] == "no_such_chapter"
    assert any(r["experiment"] == "chapter3" and r["ok"] for r in records)
    assert (tmp_path / "out" / "report.html").exists()


def test_a_crash_never_leaves_a_half_written_report(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text("[]\n")

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "html_page", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        reproduce.run(out, quick=True, experiments=("chapter3",), stream=io.StringIO())
    assert (out / "results.json").read_text() == "[]\n"  # the old report is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # and no temporary folder is left


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_html_report_renders_in_headless_chromium(quick_run, tmp_path):
    out, _, _ = quick_run
    flags = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--virtual-time-budget=10000"]
    url = (out / "report.html").resolve().as_uri()
    dom = subprocess.run(flags + [f"--user-data-dir={tmp_path / 'a'}", "--dump-dom", url], capture_output=True,
                         text=True, timeout=180).stdout
    body = re.search(r"<body[^>]*data-images-loaded=\"(\d+)\"[^>]*data-images-total=\"(\d+)\"", dom)
    figures = len(list((out / "figures").glob("*.png")))
    assert body and int(body.group(1)) == int(body.group(2)) == figures > 20
    assert dom.count("<table") == 4 and dom.count("<tr>") > 50
    shot = tmp_path / "report.png"
    subprocess.run(flags + [f"--user-data-dir={tmp_path / 'b'}", "--window-size=1200,3000", f"--screenshot={shot}",
                            url], capture_output=True, timeout=180)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000


def test_reproduce_refuses_to_replace_a_folder_that_is_not_a_report(tmp_path):
    precious = tmp_path / "thesis_notes"
    precious.mkdir()
    (precious / "draft.txt").write_text("keep me")
    with pytest.raises(ValueError, match="not an earlier report"):
        reproduce.run(precious, quick=True, experiments=("chapter3",), stream=io.StringIO())
    assert (precious / "draft.txt").read_text() == "keep me"
