"""The main job: `ilc reproduce`, its results, report and self-contained HTML."""

import errno
import io
import json
import multiprocessing
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest
from conftest import ROOT

import ilc
from ilc.errors import OutputPathError
from ilc.experiments import registry
from ilc.experiments.records import STATUSES, Record
from ilc.report import report as report
from ilc.report import reproduce

THESIS_FILE = "../shared/seed/000_67e58889e38340eb.txt"  # the thesis, as an OCR text
THESIS_TEXT = [p for p in [ROOT / THESIS_FILE] if p.exists()]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture
def quick_run(quick_reproduction):
    """The session's quick reproduction (``tests/shared_runs.py``): folder, records, log."""
    return quick_reproduction.out, quick_reproduction.records, quick_reproduction.log


def test_quick_reproduction_is_all_ok(quick_run):
    out, records, log = quick_run
    assert all(r.ok for r in records), [r for r in records if not r.ok]
    assert {r.experiment for r in records} == set(registry.names())
    saved = json.loads((out / "results.json").read_text())
    assert len(saved) == len(records) >= 50
    for r in saved:
        assert isinstance(r["quantity"], str) and r["quantity"] and isinstance(r["section"], str)
        assert isinstance(r["ok"], bool) and isinstance(r["note"], str)
        assert r["thesis"] is None or isinstance(r["thesis"], (int, float, list))
        assert r["tolerance"] is None or isinstance(r["tolerance"], (int, float))
        assert r["status"] in STATUSES
        assert r["check"] is None or (
            set(r["check"]) == {"passed", "what"}
            and isinstance(r["check"]["passed"], bool)
            and r["check"]["what"].strip()
        )
        assert r["ok"] == (r["check"] is None or r["check"]["passed"])
    n = len(registry.names())
    assert f"4/{n} chapter6: done" in log and f"{n}/{n} sweeps: done" in log  # progress
    for name in (
        "fig_3_3_stick_flat",
        "fig_4_2_sv_eig_siso",
        "fig_5_21_stability_map",
        "fig_6_14_rms_loglog",
    ):
        assert (out / "figures" / f"{name}.png").exists(), name
    md = (out / "report.md").read_text()
    assert (
        "QUICK run" in md
        and md.count("## Chapter") == 4
        and md.count("## Beyond the thesis") == 4
        and "](figures/fig_3_3_stick_flat.png)" in md
    )
    assert "QUICK run" in (out / "report.html").read_text()


def _printed_forms(value):
    """Ways the OCR text writes a number: plain, or a scientific mantissa like '1.2015 e-015'."""
    v = float(value)
    forms = {repr(v), f"{v:.4e}".split("e")[0]}
    if v.is_integer():
        forms.add(str(int(v)))
    return forms


# The numbers the thesis prints for the quantities we reproduce, by section.
PRINTED = {
    "4.6": [0.75],
    "4.7.1": [0.9754, 0.9748, 0.9994],
    "4.7.1 (Table 4-2)": [1.2015e-15, 2.2210e-15, 1.6876e-14],
    "4.7.1.2": [200],
    "5.5": [1.0, 0.9749, 0.9944, 0.9949, 0.9762, 1.6184e-16, 3.8579e-15, 4.4479e-15],
    "5.5.1": [0.022787842232275, 0.8984],
    "5.5.3": [0.022851482876001],
    "6.1.1": [20],
    "6.1.2": [40],
    "6.3": [0.9951, 0.9952, 1016, 1040],
}


def test_every_printed_thesis_number_stands_beside_ours(quick_run):
    _, records, _ = quick_run
    for section, numbers in PRINTED.items():
        cited = []
        for r in records:
            if r.section == section and r.thesis is not None:
                cited += r.thesis if isinstance(r.thesis, list) else [r.thesis]
        for n in numbers:
            assert any(abs(c - n) <= 1e-12 * max(1.0, abs(n)) for c in cited), (section, n)


def _needs(what_is_missing: str) -> None:
    """Skip locally, fail under CI (``CI=true``): CI must run every test."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"{what_is_missing} (CI must run this test)")
    pytest.skip(what_is_missing)


def test_every_thesis_value_is_printed_in_the_thesis(quick_run):
    if not THESIS_TEXT:
        _needs(f"the thesis text {THESIS_FILE} is not beside the repository")
    text = THESIS_TEXT[0].read_text()
    _, records, _ = quick_run
    cited = [r for r in records if r.thesis is not None]
    assert len(cited) >= 15
    for r in cited:
        for value in r.thesis if isinstance(r.thesis, list) else [r.thesis]:
            assert any(form in text for form in _printed_forms(value)), (r.quantity, value)


def test_two_runs_give_the_same_results(quick_run, chapter_run):
    """Determinism: every section run again, by ``ilc experiment --json`` in another call
    (often another process), gives the report's ``results.json`` byte for byte."""
    out, _, _ = quick_run
    again = [
        Record.from_json(d).in_experiment(name)
        for name in registry.names()
        for d in chapter_run(name).data["results"]
    ]
    assert report.results_json(again) == (out / "results.json").read_text()


def test_a_failing_experiment_is_reported_and_the_rest_written(tmp_path):
    records = reproduce.run(
        tmp_path / "out",
        quick=True,
        experiments=("chapter3", "no_such_chapter"),
        stream=io.StringIO(),
    )
    failed = [r for r in records if not r.ok]
    assert (
        len(failed) == 1
        and "failed" in failed[0].note
        and failed[0].experiment == "no_such_chapter"
        and failed[0].check.passed is False
    )
    md = (tmp_path / "out" / "report.md").read_text()
    assert "checks pass (1 failed)" in md and "Failed checks:" in md
    assert "- experiment no_such_chapter (" in md and "FAILED: the experiment runs" in md
    assert any(r.experiment == "chapter3" and r.ok for r in records)
    assert (tmp_path / "out" / "report.html").exists()


def test_an_experiment_that_raises_midway_is_reported(tmp_path, monkeypatch):
    from ilc.experiments import chapter3

    def half_done(fig_dir, quick=False):
        (fig_dir / "fig_3_3_partial.png").write_bytes(b"")
        raise ArithmeticError("step size underflow")

    monkeypatch.setattr(chapter3, "run", half_done, raising=False)  # its own run, over the studies
    records = reproduce.run(
        tmp_path / "out", quick=True, experiments=("chapter3", "chapter5"), stream=io.StringIO()
    )
    failed = [r for r in records if not r.ok]
    assert len(failed) == 1 and "ArithmeticError: step size underflow" in failed[0].note
    assert sum(r.experiment == "chapter5" and r.ok for r in records) >= 5
    assert "FAILED" in (tmp_path / "out" / "report.html").read_text()


def test_a_crash_never_leaves_a_half_written_report(tmp_path, monkeypatch, fake):
    out = tmp_path / "out"
    _run(out)
    before = _snapshot(out)

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "html_page", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        _run(out)
    assert _snapshot(out) == before  # the old report is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # and no temporary folder is left


def test_html_report_renders_in_headless_chromium(quick_run, tmp_path):
    if CHROMIUM is None:
        _needs("Debian's chromium is not installed (apt-get install chromium)")
    out, _, _ = quick_run
    flags = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--virtual-time-budget=10000",
    ]
    url = (out / "report.html").resolve().as_uri()
    dom = subprocess.run(
        flags + [f"--user-data-dir={tmp_path / 'a'}", "--dump-dom", url],
        capture_output=True,
        text=True,
        timeout=180,
    ).stdout
    body = re.search(r"<body[^>]*data-images-loaded=\"(\d+)\"[^>]*data-images-total=\"(\d+)\"", dom)
    figures = len(list((out / "figures").glob("*.png")) + list((out / "figures").glob("*.gif")))
    assert body and int(body.group(1)) == int(body.group(2)) == figures > 20
    assert dom.count("<table") == len(registry.names()) and dom.count("<tr>") > 50
    shot = tmp_path / "report.png"
    subprocess.run(
        flags
        + [
            f"--user-data-dir={tmp_path / 'b'}",
            "--window-size=1200,3000",
            f"--screenshot={shot}",
            url,
        ],
        capture_output=True,
        timeout=180,
    )
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000


def test_reproduce_refuses_to_replace_a_folder_that_is_not_a_report(tmp_path):
    precious = tmp_path / "thesis_notes"
    precious.mkdir()
    (precious / "draft.txt").write_text("keep me")
    with pytest.raises(ValueError, match="not an earlier report"):
        reproduce.run(precious, quick=True, experiments=("chapter3",), stream=io.StringIO())
    assert (precious / "draft.txt").read_text() == "keep me"


# --- ilc reproduce --out DIR: what may be replaced, leftovers, concurrency --------------------
# A fast stand-in experiment (ilc.experiments.fake_fast) keeps these tests to milliseconds.

FAKE = ("fake_fast",)


@pytest.fixture
def fake(monkeypatch):
    """Register ``ilc.experiments.fake_fast``; its ``calls`` counts how often it ran."""
    from ilc.experiments.records import record

    module = types.ModuleType("ilc.experiments.fake_fast")
    module.calls = 0

    def run(fig_dir, quick=False):
        module.calls += 1
        (fig_dir / "fig_3_1_fake.png").write_bytes(b"\x89PNG\r\n\x1a\nfake")
        return [record("fake quantity", "3.1", 1.0, 1.0, 0.0)]

    module.run = run
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return module


def _run(out):
    return reproduce.run(out, quick=True, experiments=FAKE, stream=io.StringIO())


def _snapshot(folder: Path):
    """Every path under ``folder`` with its bytes (``None`` for folders)."""
    return {
        p.relative_to(folder).as_posix(): (None if p.is_dir() else p.read_bytes())
        for p in sorted(folder.rglob("*"))
    }


def _user_folder(path: Path) -> Path:
    """The folder of the original report: a stray results.json beside a user's files."""
    path.mkdir()
    (path / "results.json").write_text("{}\n")
    (path / "thesis.tex").write_text("mine\n")
    (path / "data").mkdir()
    return path


def _assert_complete_report(out: Path):
    marker = json.loads((out / reproduce.MARKER).read_text())
    assert marker["program"] == "ilc-walking" and marker["kind"] == "reproduce-report"
    assert marker["version"] == ilc.__version__
    assert set(marker["entries"]) == {"figures", "results.json", "report.md", "report.html"}
    listed = {p.relative_to(out).as_posix() for p in out.rglob("*")} - {reproduce.MARKER}
    assert listed == set(marker["files"])
    assert json.loads((out / "results.json").read_text())[0]["experiment"] == "fake_fast"
    assert (out / "report.html").read_text().rstrip().endswith("</html>")


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_cli_reproduce_out_dot_keeps_a_folder_with_a_stray_results_json(
    tmp_path, monkeypatch, capsys, fake
):
    from ilc.cli import main as cli

    folder = _user_folder(tmp_path / "p")
    before = _snapshot(folder)
    monkeypatch.chdir(folder)
    assert cli.main(["reproduce", "--out", ".", "--quick"]) == 2  # refused before computing
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "current folder" in err
    assert _snapshot(folder) == before


def test_a_folder_with_a_stray_results_json_is_not_a_report(tmp_path, fake):
    folder = _user_folder(tmp_path / "p")
    before = _snapshot(tmp_path)
    with pytest.raises(OutputPathError, match="not an earlier report"):
        _run(folder)
    assert _snapshot(tmp_path) == before and fake.calls == 0  # no lock or tmp folder left


def test_home_is_refused_even_with_a_marker(tmp_path, monkeypatch, fake):
    home = tmp_path / "home"
    _run(home)  # a valid report, then it becomes home
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setattr(Path, "home", classmethod(lambda cls: home))
    before = _snapshot(home)
    for out in (home, "~"):
        with pytest.raises(OutputPathError, match="home folder"):
            _run(out)
    assert _snapshot(home) == before and fake.calls == 1


def test_root_and_ancestors_of_the_current_folder_are_refused(tmp_path, monkeypatch, fake):
    (tmp_path / "a" / "b").mkdir(parents=True)
    monkeypatch.chdir(tmp_path / "a" / "b")
    with pytest.raises(OutputPathError, match="root folder"):
        _run("/")
    for out in (tmp_path / "a", ".."):
        with pytest.raises(OutputPathError, match="contains the current folder"):
            _run(out)
    assert fake.calls == 0


@pytest.mark.parametrize("project_file", ["pyproject.toml", ".git"])
def test_a_project_folder_is_refused_even_with_a_marker(tmp_path, fake, project_file):
    out = tmp_path / "proj"
    _run(out)
    (out / project_file).write_text("[project]\n")
    marker = json.loads((out / reproduce.MARKER).read_text())
    marker["files"].append(project_file)  # as if listed: the project rule must still hold
    (out / reproduce.MARKER).write_text(json.dumps(marker))
    before = _snapshot(out)
    with pytest.raises(OutputPathError, match="holds a project"):
        _run(out)
    assert _snapshot(out) == before


def test_the_repository_and_the_installed_package_are_refused(tmp_path, monkeypatch, fake):
    monkeypatch.chdir(tmp_path)  # so that the rule tested is not "the current folder"
    for out in (ROOT, ROOT.parent, Path(ilc.__file__).parent, Path(ilc.__file__).parent / "x"):
        reason = "installed ilc package"
        if tmp_path.resolve().is_relative_to(out.resolve()):  # a clone beside the temp folders
            reason += "|contains the current folder"
        with pytest.raises(OutputPathError, match=reason):
            _run(out)
    assert fake.calls == 0


def test_a_file_as_out_is_refused_before_any_experiment_runs(tmp_path, fake):
    target = tmp_path / "report.html"
    target.write_text("not a folder")
    with pytest.raises(OutputPathError, match="is a file"):
        _run(target)
    with pytest.raises(OutputPathError, match="is a file"):
        _run(target / "sub")
    assert fake.calls == 0 and target.read_text() == "not a folder"
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]


def test_an_empty_folder_and_an_earlier_report_are_replaced(tmp_path, fake):
    out = tmp_path / "out"
    out.mkdir()
    records = _run(out)
    assert records[0].experiment == "fake_fast" and records[0].ok
    _assert_complete_report(out)
    (out / "results.json").write_text("old")  # a listed file may differ: it is still ours
    _run(out)
    _assert_complete_report(out)
    assert fake.calls == 2 and [p.name for p in tmp_path.iterdir()] == ["out"]


def test_an_earlier_report_with_a_user_file_added_is_refused(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)
    for added in ("notes.txt", "figures/mine.png"):
        (out / added).write_text("mine")
        before = _snapshot(tmp_path)
        with pytest.raises(OutputPathError, match=re.escape(str(out / added))):
            _run(out)
        assert _snapshot(tmp_path) == before
        (out / added).unlink()
    assert fake.calls == 1


def test_a_folder_with_an_invalid_marker_is_refused(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)
    (out / reproduce.MARKER).write_text('{"program": "someone-else"}')
    with pytest.raises(OutputPathError, match="not an earlier report"):
        _run(out)


def test_a_read_only_old_report_is_replaced_without_leftovers(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)
    for folder in (out / "figures", out):  # as after `chmod -R a-w out`
        for f in folder.iterdir():
            if f.is_file():
                f.chmod(0o444)
        folder.chmod(0o555)
    _run(out)
    _assert_complete_report(out)
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no .out.old-PID left behind


def test_leftovers_of_a_killed_run_are_removed_at_the_next_start(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)
    code = (
        "import sys, time, types\n"
        "from ilc.report import reproduce\n"
        "m = types.ModuleType('ilc.experiments.fake_slow')\n"
        "m.run = lambda fig_dir, quick=False: time.sleep(120)\n"
        "sys.modules[m.__name__] = m\n"
        "reproduce.run(sys.argv[1], experiments=('fake_slow',), stream=sys.stdout)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code, str(out)], cwd=ROOT)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(f".out.tmp-*/{reproduce.TMP_MARKER}")):
        assert child.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    child.kill()  # kill -9: no clean-up runs
    child.wait()
    killed_tmp = list(tmp_path.glob(".out.tmp-*"))
    assert len(killed_tmp) == 1

    dead = _dead_pid()
    stale_old = tmp_path / f".out.old-{dead}-0bad"  # an old report whose removal was killed
    shutil.copytree(out, stale_old)
    (stale_old / "figures").chmod(0o555)
    stale_tmp = tmp_path / ".out.tmp-dead1234"
    stale_tmp.mkdir()
    host = socket.gethostname()
    (stale_tmp / reproduce.TMP_MARKER).write_text(json.dumps({"pid": dead, "host": host}))
    live_tmp = tmp_path / ".out.tmp-live1234"  # a build of a run that is still going
    live_tmp.mkdir()
    (live_tmp / reproduce.TMP_MARKER).write_text(json.dumps({"pid": os.getpid(), "host": host}))
    foreign = [tmp_path / ".out.tmp-foo", tmp_path / f".out.old-{dead}-nomarker"]
    for f in foreign:  # same names, but not provably ours
        f.mkdir()
        (f / "keep.txt").write_text("not yours")

    _run(out)
    _assert_complete_report(out)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted(["out", live_tmp.name] + [f.name for f in foreign])
    assert all((f / "keep.txt").read_text() == "not yours" for f in foreign)


def _concurrent_worker(out, barrier, rounds):
    barrier.wait()
    for _ in range(rounds):
        _run(out)


def test_concurrent_runs_all_succeed_and_leave_one_complete_report(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)  # an old report to replace, as in the stress loop that found the race
    ctx = multiprocessing.get_context("fork")  # children inherit the fake experiment
    n = 12  # x 15 rounds: without the lock, most workers fail (checked by hand)
    barrier = ctx.Barrier(n)
    procs = [ctx.Process(target=_concurrent_worker, args=(out, barrier, 15)) for _ in range(n)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
    assert [p.exitcode for p in procs] == [0] * n
    _assert_complete_report(out)
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no tmp, old or lock files left


def test_an_os_error_while_writing_is_one_line_and_keeps_the_old_report(
    tmp_path, monkeypatch, fake
):
    out = tmp_path / "out"
    _run(out)
    before = _snapshot(tmp_path)

    def disk_full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out) + ".tmp/report.html")

    monkeypatch.setattr(report, "html_page", disk_full)
    with pytest.raises(OutputPathError, match="No space left on device") as info:
        _run(out)
    assert "\n" not in str(info.value) and "unchanged" in str(info.value)
    assert _snapshot(tmp_path) == before


# --- statuses, checks, headline, captions: the report does not hide a difference -------------

DIFFERS = (  # the rows whose number differs from the thesis' (each note says why)
    "siso: rate of ||du|| at trial",
    "pendulum: case 2 reaches RMS input error 1e-12 earlier",
    "case 1: RMS input error settles at a constant offset",
    "D-ILC impulses, flat: steps until",
    "D-ILC impulses, slope: steps until",
    "section 6.3 gains: spectral radius of the ankle",
    "section 6.3 gains: spectral radius of the hip",
    "designed gains: steps for 5 time constants of the ankle",
    "designed gains: steps for 5 time constants of the hip",
)


def test_every_record_has_a_status_and_a_difference_says_why(quick_run):
    _, records, _ = quick_run
    for r in records:
        assert r.status in STATUSES, r
        assert (r.status == "observed") == (r.thesis is None), r
        assert r.status == report.status_of(r)  # stored status = derived status
        assert r.ok == (r.check is None or r.check.passed), r
        if r.status == "differs":
            assert len(r.note.strip()) > 40, r  # an explanation, not a word
        if r.status == "observed":  # the claim it supports, and the check behind it
            assert r.note.strip() and r.check is not None, r
        if r.tolerance is not None:
            assert r.thesis is not None, r  # a tolerance is against a thesis number
    differs = [r.quantity for r in records if r.status == "differs"]
    assert len(differs) == len(DIFFERS)
    assert all(any(q.startswith(d) for q in differs) for d in DIFFERS), differs
    assert sum(r.status == "match" for r in records) >= 15
    assert all(r.check is not None for r in records)  # nothing unchecked, nothing literal


def _headline_counts(text):
    m = re.search(
        r"(\d+) of (\d+) thesis numbers match; (\d+) differ \(explained\); (\d+) further results "
        r"observed; all (\d+) checks pass",
        text,
    )
    assert m, text[:500]
    return tuple(int(g) for g in m.groups())


def test_the_headline_counts_equal_the_records(quick_run):
    out, records, _ = quick_run
    by = {s: sum(r.status == s for r in records) for s in STATUSES}
    checks = sum(r.check is not None for r in records)
    expected = (by["match"], by["match"] + by["differs"], by["differs"], by["observed"], checks)
    assert _headline_counts(report.headline(records)) == expected
    for name in ("report.md", "report.html"):
        assert _headline_counts((out / name).read_text()) == expected, name
    assert "results reproduced" not in (out / "report.md").read_text()  # the old headline


def test_the_html_has_one_status_class_per_row_and_a_caption_per_figure(quick_run):
    out, records, _ = quick_run
    page = (out / "report.html").read_text()
    assert page.count("<td class='status status-") == len(records)
    for s in STATUSES:
        n = sum(r.status == s for r in records)
        assert page.count(f"<td class='status status-{s}'>{s}</td>") == n, s
    assert page.count("class='check check-pass'") == sum(r.ok for r in records)
    assert "class='check check-fail'" not in page
    figs = [
        p
        for p in (out / "figures").iterdir()
        if re.match(r"(fig|anim)_([3-6]|walkers|gaits|learning|sweeps)_", p.name)
        and p.suffix in (".png", ".gif")
    ]
    assert len(figs) > 20
    assert page.count("<figure id=") == page.count("<figcaption>") == len(figs)
    toc = page[page.index("<nav class='toc'>") : page.index("</nav>")]
    for chapter in registry.names():
        assert f"href='#{chapter}'" in toc and f"<section class='chapter' id='{chapter}'>" in page
    for p in figs:
        assert f"href='#{p.stem}'" in toc and f"<figure id='{p.stem}'>" in page, p.name
    if any(out.glob("figures/anim_*.gif")):
        assert "data:image/gif;base64," in page
    md = (out / "report.md").read_text()
    assert md.count("| match |") == sum(r.status == "match" for r in records)
    assert md.count("| **differs** |") == sum(r.status == "differs" for r in records)


def test_figures_and_animations_go_into_their_chapter_with_captions(tmp_path, monkeypatch):
    from ilc.experiments import chapter3
    from ilc.experiments.records import record

    figs = tmp_path / "figures"
    figs.mkdir()
    png, gif = b"\x89PNG\r\n\x1a\nfake", b"GIF89a-fake"
    for name, data in (
        ("fig_3_3_stick_flat.png", png),
        ("fig_3_10_phase_leg_mass.png", png),
        ("anim_3_passive_slope.gif", gif),
        ("anim_6_learned_flat.gif", gif),
        ("anim_9_nowhere.gif", gif),  # no such chapter
        ("other.gif", gif),  # not an animation of a chapter
    ):
        (figs / name).write_bytes(data)
    monkeypatch.setitem(chapter3.CAPTIONS, "anim_3_passive_slope", "The walker, animated.")
    monkeypatch.setitem(chapter3.CAPTIONS, "fig_3_3_stick_flat", "Ten steps. Shorter each time.")
    recs = [
        record("a", "3.3", None, 1.0, check=True, what="x", note="y").in_experiment("chapter3"),
        record("b", "6.1", 20, 61, check=False, what="z", note="w").in_experiment("chapter6"),
    ]
    page = report.html_page(recs, figs, False, {})
    md = report.markdown(recs, figs, False, {})
    ch3 = page[page.index("id='chapter3'") : page.index("id='chapter4'")]
    ch6 = page[page.index("id='chapter6'") :]
    assert ch3.index("fig_3_3_stick_flat") < ch3.index("fig_3_10") < ch3.index("anim_3_passive")
    assert "<figure id='anim_3_passive_slope'><img alt='anim_3_passive_slope' " in ch3
    assert "src='data:image/gif;base64," in ch3 and "anim_6_learned_flat" in ch6
    assert "The walker, animated.</figcaption></figure>" in ch3
    assert "nowhere" not in page and "other" not in page
    assert page.count("<figcaption>") == 4 and page.count("<table>") == len(registry.names())
    assert "class='check check-fail'>FAILED: z</td>" in page
    assert "1 of 2 checks pass (1 failed)" in page and "Failed checks:" in page
    assert "![anim_3_passive_slope](figures/anim_3_passive_slope.gif)" in md
    shown = md.index("![fig_3_3_stick_flat](figures/fig_3_3_stick_flat.png)")
    assert md[shown:].split("\n")[2] == "*fig_3_3_stick_flat*: Ten steps. Shorter each time."
    assert "  - [fig_3_3_stick_flat](#fig_3_3_stick_flat): Ten steps" in md  # contents


# -- issue 23: foreign files beside the report, interrupts, odd paths -----------------------


def test_a_foreign_lock_file_is_left_alone(tmp_path, fake):
    lock = tmp_path / ".decoy1.lock"
    lock.write_text("x\n")
    _run(tmp_path / "decoy1")  # locks it (flock does not touch it), never deletes it
    assert lock.read_text() == "x\n"
    _assert_complete_report(tmp_path / "decoy1")
    (tmp_path / "decoy1" / "user.txt").write_text("mine\n")
    with pytest.raises(OutputPathError):
        _run(tmp_path / "decoy1")  # refused: the lock file is still the user's
    assert lock.read_text() == "x\n"


def test_our_own_lock_file_is_removed_after_the_run(tmp_path, fake):
    _run(tmp_path / "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_an_old_report_holding_an_unlisted_file_is_kept_with_a_warning(tmp_path, fake):
    out = tmp_path / "out"
    _run(out)
    old = tmp_path / f".out.old-{_dead_pid()}-0bad"
    shutil.copytree(out, old)
    (old / "user_extra.txt").write_text("not yours\n")
    stream = io.StringIO()
    reproduce.run(out, quick=True, experiments=FAKE, stream=stream)
    assert (old / "user_extra.txt").read_text() == "not yours\n"
    assert (old / reproduce.MARKER).exists()
    assert "kept" in stream.getvalue() and "user_extra.txt" in stream.getvalue()


def test_an_interrupt_in_the_gaits_stage_keeps_the_earlier_report(tmp_path, monkeypatch, fake):
    """SIGINT at IPOPT's third iteration of the gaits stage (CasADi swallows it): 130, and
    the earlier report is left byte for byte, with no build folder behind."""
    import signal

    from ilc.cli import main as cli
    from ilc.gait.collocation import GaitNLP

    out = tmp_path / "report"
    _run(out)
    before = _snapshot(tmp_path)
    set_solver = GaitNLP._set_solver

    def patched(self):
        set_solver(self)
        self.opti.callback(lambda i: os.kill(os.getpid(), signal.SIGINT) if i == 2 else None)

    monkeypatch.setattr(GaitNLP, "_set_solver", patched)
    monkeypatch.setattr(registry, "names", lambda: ("gaits",))
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert cli.main(["reproduce", "--out", str(out), "--quick"]) == 130
    finally:
        signal.signal(signal.SIGINT, old)
    assert _snapshot(tmp_path) == before


def test_reproduce_out_on_a_symlink_loop_is_one_line(tmp_path, monkeypatch, capsys):
    from ilc.cli import main as cli

    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["reproduce", "--out", "loop", "--quick"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "loop" in err and "Traceback" not in err


def test_the_api_refuses_a_symlink_loop_and_a_mount_point(tmp_path, monkeypatch, fake):
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    with pytest.raises(OutputPathError, match="loop"):
        _run(loop)
    mounted = tmp_path / "mnt"
    mounted.mkdir()
    real = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: Path(p) == mounted or real(p))
    with pytest.raises(OutputPathError, match="mount point"):
        _run(mounted)
    assert fake.calls == 0 and list(mounted.iterdir()) == []


def _stand_in_run(stage: str, act):
    """``registry.run`` with every experiment a fast stand-in, and ``act()`` inside ``stage``."""
    from ilc.experiments.records import record

    def run(name, fig_dir, quick=False):
        if name == stage:
            act()
        (fig_dir / f"fig_{name}_stand_in.png").write_bytes(b"\x89PNG\r\n\x1a\nfake")
        return [record(f"{name} quantity", "3.1", 1.0, 1.0, 0.0)]

    return run


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("stage", registry.names())
def test_a_signal_in_any_stage_exits_130_and_keeps_the_earlier_report(
    tmp_path, monkeypatch, fake, stage, sig
):
    """A real signal, delivered while one stage runs (each stage in turn, with stand-ins for
    the work): exit 130, the earlier report byte for byte, nothing half-written beside it."""
    import signal

    from ilc.cli import main as cli

    out = tmp_path / "report"
    _run(out)
    before = _snapshot(tmp_path)

    def deliver():
        os.kill(os.getpid(), getattr(signal, sig))
        time.sleep(5)  # the handler raises in here

    monkeypatch.setattr(registry, "run", _stand_in_run(stage, deliver))
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert cli.main(["reproduce", "--out", str(out), "--quick"]) == 130
    finally:
        signal.signal(signal.SIGINT, old)
    assert _snapshot(tmp_path) == before


KILL_SCRIPT = """
import os, signal, sys
sys.path[:0] = [{tests!r}, {tests!r} + "/.."]
import test_reproduce as t
from ilc.experiments import registry
from ilc.cli.main import main
registry.run = t._stand_in_run({stage!r}, lambda: os.kill(os.getpid(), signal.SIGKILL))
main(["reproduce", "--out", {out!r}, "--quick"])
"""


@pytest.mark.parametrize("stage", registry.names()[::3])  # every third stage: a process each
def test_sigkill_in_a_stage_leaves_the_earlier_report_and_the_next_run_completes(
    tmp_path, fake, stage
):
    out = tmp_path / "report"
    _run(out)
    before = _snapshot(out)
    script = KILL_SCRIPT.format(tests=str(ROOT / "tests" / "report"), stage=stage, out=str(out))
    proc = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, timeout=120
    )
    assert proc.returncode == -9, proc.stderr
    assert _snapshot(out) == before  # the swap never began
    _run(out)  # the next run removes the killed run's build folder and completes
    _assert_complete_report(out)
    assert [p.name for p in tmp_path.iterdir()] == ["report"]
