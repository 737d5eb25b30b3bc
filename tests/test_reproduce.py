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
    assert len(saved) == len(records) >= 50
    for r in saved:
        assert isinstance(r["quantity"], str) and r["quantity"] and isinstance(r["section"], str)
        assert isinstance(r["ok"], bool) and isinstance(r["note"], str)
        assert r["thesis"] is None or isinstance(r["thesis"], (int, float, list))
        assert r["tolerance"] is None or isinstance(r["tolerance"], (int, float))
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


# The numbers the thesis prints for the quantities we reproduce, by section.
PRINTED = {"4.6": [0.75], "4.7.1": [0.9754, 0.9748, 0.9994], "4.7.1 (Table 4-2)": [1.2015e-15, 2.2210e-15, 1.6876e-14],
           "4.7.1.2": [200], "5.5": [1.0, 0.9749, 0.9944, 0.9949, 0.9762, 1.6184e-16, 3.8579e-15, 4.4479e-15],
           "5.5.1": [0.022787842232275, 0.8984], "5.5.3": [0.022851482876001], "6.1.1": [20], "6.1.2": [40],
           "6.3": [0.9951, 0.9952, 1016, 1040]}


def test_every_printed_thesis_number_stands_beside_ours(quick_run):
    _, records, _ = quick_run
    for section, numbers in PRINTED.items():
        cited = []
        for r in records:
            if r["section"] == section and r["thesis"] is not None:
                cited += r["thesis"] if isinstance(r["thesis"], list) else [r["thesis"]]
        for n in numbers:
            assert any(abs(c - n) <= 1e-12 * max(1.0, abs(n)) for c in cited), (section, n)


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


def test_an_experiment_that_raises_midway_is_reported(tmp_path, monkeypatch):
    from ilc.experiments import chapter3

    def half_done(fig_dir, quick=False):
        (fig_dir / "fig_3_3_partial.png").write_bytes(b"")
        raise ArithmeticError("step size underflow")

    monkeypatch.setattr(chapter3, "run", half_done)
    records = reproduce.run(tmp_path / "out", quick=True, experiments=("chapter3", "chapter5"), stream=io.StringIO())
    failed = [r for r in records if not r["ok"]]
    assert len(failed) == 1 and "ArithmeticError: step size underflow" in failed[0]["note"]
    assert sum(r["experiment"] == "chapter5" and r["ok"] for r in records) >= 5
    assert "FAILED" in (tmp_path / "out" / "report.html").read_text()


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
