"""The reproduction report: Markdown and a self-contained HTML page, one section per chapter.

Every record has a ``status`` (``match``, ``differs`` or ``observed``, see
:mod:`ilc.experiments.records`) and, where something is checked, a ``check``; the report's
headline (:func:`headline`) counts both, and each chapter's table shows them beside the
thesis' number and ours. The sections, their titles, prose, figures and captions come from the
experiment registry (:mod:`ilc.report.sections`); figures (``fig_<tag>_*.png``) and animations
(``anim_<tag>_*.gif``) follow their section's table, each with its caption; a table of contents
lists the sections and their figures.

The HTML page (:mod:`ilc.report.html`) embeds figures as base64, so the file opens on its
own.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ilc.core.jsonio import finite_or_none
from ilc.experiments.records import Record, status_of
from ilc.report.sections import caption, figures, section_records, sections, short_caption

__all__ = [
    "STATUS_LEGEND",
    "caption",
    "check_text",
    "failed_checks",
    "figures",
    "fmt",
    "headline",
    "html_page",
    "markdown",
    "results_json",
    "section_records",
    "sections",
    "short_caption",
    "status_of",
]

STATUS_LEGEND = {
    "match": "the thesis prints a number and ours is within the stated tolerance",
    "differs": "the thesis prints a number and ours is not; the note says why",
    "observed": "the thesis prints no number; ours is shown with the claim it supports",
}


def _plural(n: int, one: str, many: str) -> str:
    return one if n == 1 else many


def headline(records: Sequence[Record]) -> str:
    """One line that counts the records by status and their checks.

    For example ``"19 of 28 thesis numbers match; 9 differ (explained); 36 further results
    observed; all 64 checks pass"``. A ``differs`` record without a note is counted as
    unexplained; failed checks read ``"62 of 64 checks pass (2 failed)"`` (see
    :func:`failed_checks` for which).
    """
    status = [status_of(r) for r in records]
    match, differs, observed = (status.count(s) for s in ("match", "differs", "observed"))
    printed = match + differs
    unexplained = sum(
        s == "differs" and not r.note.strip() for s, r in zip(status, records, strict=True)
    )
    parts = [
        f"{match} of {printed} {_plural(printed, 'thesis number', 'thesis numbers')} "
        f"{_plural(match, 'matches', 'match')}",
        f"{differs} {_plural(differs, 'differs', 'differ')} "
        + (f"({unexplained} without an explanation)" if unexplained else "(explained)"),
        f"{observed} further {_plural(observed, 'result', 'results')} observed",
    ]
    checked = [r for r in records if r.check is not None]
    failed = len(failed_checks(records))
    if not checked:
        parts.append("nothing checked")
    elif not failed:
        parts.append(
            "the 1 check passes" if len(checked) == 1 else f"all {len(checked)} checks pass"
        )
    else:
        passed = len(checked) - failed
        parts.append(f"{passed} of {len(checked)} checks pass ({failed} failed)")
    return "; ".join(parts)


def failed_checks(records: Sequence[Record]) -> list[Record]:
    """The records whose check failed (``ok`` false), in order."""
    return [r for r in records if not r.ok]


def check_text(rec: Record) -> str:
    """``"pass: <what>"``, ``"FAILED: <what>"`` or ``"-"`` (nothing checked)."""
    if rec.check is None:
        return "-"
    return ("pass: " if rec.check.passed else "FAILED: ") + rec.check.what


def fmt(value: Any) -> str:
    """A value as the tables print it: floats to 6 digits, long lists shortened."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        if len(value) > 6:
            return "[" + ", ".join(fmt(v) for v in value[:3]) + f", ... ({len(value)} values)]"
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return str(value)


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_head(records: Sequence[Record], quick: bool) -> list[str]:
    """The title, headline, failed checks and status legend."""
    lines = [
        "# Reproduction of the thesis experiments"
        + (" (QUICK run: fewer trials and steps)" if quick else ""),
        "",
        f"**{headline(records)}.**",
        "",
    ]
    failed = failed_checks(records)
    if failed:
        lines += ["Failed checks:", ""]
        lines += [
            f"- {r.quantity} ({r.section}): {check_text(r)}" + (f" ({r.note})" if r.note else "")
            for r in failed
        ]
        lines.append("")
    lines += ["Status of a row:", ""]
    lines += [f"- `{s}`: {text}" for s, text in STATUS_LEGEND.items()]
    return lines


def _md_contents(fig_dir: Path) -> list[str]:
    """The table of contents: each section and its figures."""
    lines = ["", "## Contents", ""]
    for section in sections():
        lines.append(f"- [{section.title}](#{section.name})")
        for fig in figures(fig_dir, section):
            text = short_caption(fig.stem)
            lines.append(f"  - [{fig.stem}](#{fig.stem})" + (f": {text}" if text else ""))
    lines.append("")
    return lines


def _md_row(r: Record) -> str:
    status = status_of(r)
    cells = [
        r.quantity,
        r.section,
        fmt(r.thesis),
        fmt(r.reproduced),
        fmt(r.tolerance),
        f"**{status}**" if status == "differs" else status,
        check_text(r).replace("FAILED", "**FAILED**"),
        r.note,
    ]
    return "| " + " | ".join(_md_cell(c) for c in cells) + " |"


def _md_sections(
    records: Sequence[Record], fig_dir: Path, durations: Mapping[str, float]
) -> list[str]:
    """Every section: its prose, run time, table of records and figures with captions."""
    lines: list[str] = []
    for section in sections():
        name = section.name
        lines += ["---", "", f'<a id="{name}"></a>', "", f"## {section.title}", "", section.prose]
        lines.append("")
        if name in durations:
            lines += [f"_Run time: {durations[name]:.1f} s._", ""]
        lines += [
            "| quantity | section | thesis | reproduced | tolerance | status | check | note |",
            "|---|---|---|---|---|---|---|---|",
        ]
        lines += [_md_row(r) for r in section_records(records, name)]
        lines.append("")
        for fig in figures(fig_dir, section):
            lines += [f'<a id="{fig.stem}"></a>', "", f"![{fig.stem}](figures/{fig.name})", ""]
            text = caption(fig.stem)
            lines += [f"*{fig.stem}*" + (f": {text}" if text else ""), ""]
    return lines


def markdown(
    records: Sequence[Record], fig_dir: Path, quick: bool, durations: Mapping[str, float]
) -> str:
    """The report as Markdown (figures linked from ``figures/``).

    Parameters
    ----------
    records : sequence of Record
        Every record, each with its ``experiment``.
    fig_dir : Path
        The folder of the figures and animations.
    quick : bool
        Whether this was a quick run (the title says so).
    durations : mapping of str to float
        Seconds each experiment ran, by name (a section without one shows no run time).

    Returns
    -------
    str
        The Markdown text.
    """
    lines = (
        _md_head(records, quick) + _md_contents(fig_dir) + _md_sections(records, fig_dir, durations)
    )
    return "\n".join(lines) + "\n"


def html_page(
    records: Sequence[Record], fig_dir: Path, quick: bool, durations: Mapping[str, float]
) -> str:
    """The report as one self-contained HTML page (see :mod:`ilc.report.html`).

    The parameters are those of :func:`markdown`.
    """
    from ilc.report import html as report_html  # it builds on this module's helpers

    return report_html.page(records, fig_dir, quick, durations)


def results_json(records: Sequence[Record]) -> str:
    """Deterministic, strict JSON of the records (sorted keys, numpy scalars as Python
    numbers, a non-finite number as ``null``): :meth:`Record.to_json` of each."""

    def default(o: Any) -> Any:
        if hasattr(o, "tolist"):
            return o.tolist()
        if hasattr(o, "item"):
            return o.item()
        raise TypeError(type(o).__name__)

    return (
        json.dumps(
            finite_or_none([r.to_json() for r in records]),
            indent=1,
            sort_keys=True,
            default=default,
            allow_nan=False,
        )
        + "\n"
    )
