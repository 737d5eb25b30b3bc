"""The experiment registry: one module is a report section and an ``ilc experiment`` name."""

import dataclasses
import io
import json
import subprocess
import sys
import textwrap

import pytest

import ilc.experiments
from ilc.cli.main import main
from ilc.experiments import registry
from ilc.experiments.records import Check, Record, record
from ilc.report import report as report
from ilc.report import reproduce

# The sections as they were listed by hand before the registry: names and report order.
THESIS_SECTIONS = (
    "chapter3",
    "chapter4",
    "chapter5",
    "chapter6",
    "walkers",
    "gaits",
    "learning",
    "sweeps",
)

NEW_SECTION = '''
"""A section added by one module: nothing else names it."""

from pathlib import Path

from ilc.experiments.records import record
from ilc.experiments.registry import Experiment

EXPERIMENT = Experiment(
    name="zz_added",
    title="Beyond the thesis: a section added by one module",
    prose="Its records, figures and captions come from this module alone.",
    order=45,
    tag="zzadded",
    captions={"fig_zzadded_1_line": "A figure of the added section. Look for it."},
)


def run(fig_dir: Path, quick: bool = False):
    (fig_dir / "fig_zzadded_1_line.png").write_bytes(b"\\x89PNG\\r\\n\\x1a\\nfake")
    return [
        record(
            "added quantity",
            "new",
            None,
            1.5,
            check=quick,
            what="it ran quick",
            note="the added section ran",
        )
    ]
'''


@pytest.fixture
def added_section(tmp_path, monkeypatch):
    """A new experiment module, in a folder added to the package's search path."""
    folder = tmp_path / "more_experiments"
    folder.mkdir()
    (folder / "zz_added.py").write_text(textwrap.dedent(NEW_SECTION))
    monkeypatch.setattr(ilc.experiments, "__path__", [*ilc.experiments.__path__, str(folder)])
    yield "zz_added"
    sys.modules.pop("ilc.experiments.zz_added", None)


def test_the_registry_finds_the_thesis_sections_in_their_order():
    assert registry.names() == THESIS_SECTIONS
    for e in registry.experiments():
        assert e.title and e.prose and e.captions and e.module == f"ilc.experiments.{e.name}"
        assert all(stem.startswith((f"fig_{e.tag}_", f"anim_{e.tag}_")) for stem in e.captions)
    assert registry.find("chapter6").tag == "6" and registry.find("nothing") is None


def test_one_new_module_is_a_section_a_name_and_a_report_entry(added_section, tmp_path, capsys):
    assert registry.names() == (*THESIS_SECTIONS[:2], added_section, *THESIS_SECTIONS[2:])
    assert registry.caption("fig_zzadded_1_line").startswith("A figure of the added")

    assert main(["experiment", added_section, "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["experiment"] == added_section
    assert [r["quantity"] for r in out["results"]] == ["added quantity"]

    records = reproduce.run(
        tmp_path / "out", quick=True, experiments=(added_section,), stream=io.StringIO()
    )
    assert [(r.experiment, r.ok) for r in records] == [(added_section, True)]
    md = (tmp_path / "out" / "report.md").read_text()
    heading = md.index("## Beyond the thesis: a section added by one module")
    assert md.index("## Chapter 4") < heading < md.index("## Chapter 5")
    assert "*fig_zzadded_1_line*: A figure of the added section. Look for it." in md
    page = (tmp_path / "out" / "report.html").read_text()
    assert f"<section class='chapter' id='{added_section}'>" in page
    assert page.count("<table>") == len(THESIS_SECTIONS) + 1


def test_a_module_without_a_declaration_is_not_a_section():
    assert "records" not in registry.names() and "registry" not in registry.names()
    assert "learning_figures" not in registry.names()


def test_two_sections_with_one_name_are_refused(added_section, monkeypatch):
    from ilc.experiments import chapter3

    monkeypatch.setattr(
        chapter3, "EXPERIMENT", dataclasses.replace(chapter3.EXPERIMENT, name="zz_added")
    )
    with pytest.raises(ValueError, match="zz_added"):
        registry.experiments()


def test_a_record_is_frozen_and_its_json_keeps_the_key_order():
    r = record("q", "3.1", 1.0, 1.0, 0.0, check=True, what="x < 1", note="n")
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.ok = False
    assert list(r.to_json()) == [
        "quantity",
        "section",
        "thesis",
        "reproduced",
        "tolerance",
        "status",
        "check",
        "ok",
        "note",
    ]
    marked = r.in_experiment("chapter3")
    assert marked.to_json() == {**r.to_json(), "experiment": "chapter3"} and r.experiment is None
    assert Record.from_json(marked.to_json()) == marked
    assert marked.check == Check(True, "x < 1") and not marked.failed


def test_an_old_record_without_status_or_check_is_read():
    old = Record.from_json({"quantity": "q", "section": "3.1", "thesis": None, "ok": False})
    assert old.status is None and old.check is None and old.failed and old.note == ""
    assert report.status_of(old) == "observed"


def test_discovery_imports_the_declarations_only():
    code = (
        "import sys\n"
        "from ilc.experiments import registry\n"
        "registry.experiments()\n"
        "studies = [m for m in sys.modules if m.startswith('ilc.experiments.')\n"
        "           and m.rsplit('.', 1)[-1] not in ('captions', 'records', 'registry')\n"
        "           and m.count('.') > 2]\n"
        "print(studies)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout  # the studies load when they run


def test_every_declared_study_resolves_to_a_function():
    """A section's ``studies`` name functions that exist (a typo fails here, not mid-report)."""
    for experiment in registry.experiments():
        for path in experiment.studies:
            study = registry._study(experiment.module, path)
            assert callable(study), (experiment.name, path)
    assert sum(len(e.studies) for e in registry.experiments()) >= 20
