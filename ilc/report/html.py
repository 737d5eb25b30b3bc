"""The reproduction report as one self-contained HTML page.

Figures are embedded as base64 PNG and animations as base64 GIF, so the file opens on its own.
Each table row's status cell carries ``class="status status-<status>"`` and its check cell
``class="check check-pass|check-fail|check-none"``; a failed check is red. A small inline
script marks ``<body data-images-loaded="N" data-images-total="M">`` once the page has loaded,
which lets a headless browser check that every figure really rendered.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, Sequence
from pathlib import Path

from ilc.experiments.records import Record, status_of
from ilc.experiments.registry import Experiment
from ilc.report.report import STATUS_LEGEND, check_text, failed_checks, fmt, headline
from ilc.report.sections import caption, figures, section_records, sections, short_caption

_CSS = """
body { font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
  color: #222; }
section.chapter { page-break-before: always; border-top: 2px solid #888; padding-top: 1em; }
table { border-collapse: collapse; width: 100%; font-size: 0.85em; margin: 1em 0; }
th, td { border: 1px solid #bbb; padding: 3px 6px; text-align: left; vertical-align: top; }
th { background: #eee; }
td.status { font-weight: bold; white-space: nowrap; }
td.status-match { color: #1b5e20; background: #c8e6c9; }
td.status-differs { color: #5d4000; background: #ffd54f; }
td.status-observed { color: #0d47a1; background: #bbdefb; }
tr:has(td.status-differs) td.note { background: #fff8e1; }
td.check-pass { color: #2e7d32; }
td.check-fail { color: #fff; background: #c62828; font-weight: bold; }
td.check-none { color: #888; }
.headline { font-size: 1.15em; font-weight: bold; }
.failed { color: #c62828; }
.legend span.key { padding: 0 0.4em; font-weight: bold; }
.legend .status-match { color: #1b5e20; background: #c8e6c9; }
.legend .status-differs { color: #5d4000; background: #ffd54f; }
.legend .status-observed { color: #0d47a1; background: #bbdefb; }
nav.toc { background: #f6f6f6; border: 1px solid #ddd; padding: 0.5em 1em; }
nav.toc ul ul { font-size: 0.85em; columns: 2; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(460px, 1fr));
  gap: 1em; margin: 1em 0; }
figure { margin: 0; border: 1px solid #ddd; padding: 0.5em; background: #fff; }
figure img { width: 100%; height: auto; }
figcaption { font-size: 0.85em; color: #444; margin-top: 0.3em; }
figcaption code { color: #000; }
.quick { background: #fff3cd; border: 1px solid #e0c060; padding: 0.5em; }
"""

_SCRIPT = (
    """
window.addEventListener('load', function () {
  var imgs = document.images, n = 0;
  for (var i = 0; i < imgs.length; i++) { """
    """if (imgs[i].complete && imgs[i].naturalWidth > 0) { n++; } }
  document.body.setAttribute('data-images-loaded', String(n));
  document.body.setAttribute('data-images-total', String(imgs.length));
});
"""
)

_MIME = {".png": "image/png", ".gif": "image/gif"}
_COLUMNS = ("quantity", "section", "thesis", "reproduced", "tolerance", "status", "check", "note")

e = html.escape


def _caption_html(stem: str, short: bool = False) -> str:
    text = short_caption(stem) if short else caption(stem)
    return f"<code>{e(stem)}</code>" + (f": {e(text)}" if text else "")


def _row(r: Record) -> str:
    status = status_of(r)
    check = r.check
    check_cls = "check-none" if check is None else ("check-pass" if check.passed else "check-fail")
    cells = [
        f"<td>{e(r.quantity)}</td>",
        f"<td>{e(r.section)}</td>",
        f"<td>{e(fmt(r.thesis))}</td>",
        f"<td>{e(fmt(r.reproduced))}</td>",
        f"<td>{e(fmt(r.tolerance))}</td>",
        f"<td class='status status-{status}'>{status}</td>",
        f"<td class='check {check_cls}'>{e(check_text(r))}</td>",
        f"<td class='note'>{e(r.note)}</td>",
    ]
    return "<tr>" + "".join(cells) + "</tr>"


def _figure(fig: Path) -> str:
    data = base64.b64encode(fig.read_bytes()).decode()
    mime = _MIME.get(fig.suffix, "application/octet-stream")
    return (
        f"<figure id='{e(fig.stem)}'><img alt='{e(fig.stem)}' src='data:{mime};base64,{data}'>"
        f"<figcaption>{_caption_html(fig.stem)}</figcaption></figure>"
    )


def _toc(fig_dir: Path) -> list[str]:
    out = ["<nav class='toc'><h2>Contents</h2><ul>"]
    for section in sections():
        out.append(f"<li><a href='#{section.name}'>{e(section.title)}</a><ul>")
        for fig in figures(fig_dir, section):
            out.append(
                f"<li><a href='#{e(fig.stem)}'>{_caption_html(fig.stem, short=True)}</a></li>"
            )
        out.append("</ul></li>")
    out.append("</ul></nav>")
    return out


def _head(records: Sequence[Record], quick: bool) -> list[str]:
    """The page's head, title, headline, failed checks and status legend."""
    out = [
        "<!DOCTYPE html>",
        "<html><head><meta charset='utf-8'><title>Thesis reproduction</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>Reproduction of the thesis experiments</h1>",
    ]
    if quick:
        out.append(
            "<p class='quick'><b>QUICK run</b>: "
            "fewer trials and steps than the full reproduction.</p>"
        )
    out.append(f"<p class='headline'>{e(headline(records))}.</p>")
    failed = failed_checks(records)
    if failed:
        out.append("<p class='failed'>Failed checks:</p><ul class='failed'>")
        out += [
            f"<li>{e(r.quantity)} ({e(r.section)}): {e(check_text(r))}"
            + (f" ({e(r.note)})" if r.note else "")
            + "</li>"
            for r in failed
        ]
        out.append("</ul>")
    out.append("<p class='legend'>Status of a row: ")
    out.append(
        "; ".join(
            f"<span class='key status-{s}'>{s}</span> {e(text)}"
            for s, text in STATUS_LEGEND.items()
        )
        + ". A failed check is red.</p>"
    )
    return out


def _section(
    section: Experiment,
    records: Sequence[Record],
    fig_dir: Path,
    durations: Mapping[str, float],
) -> list[str]:
    """One section: prose, run time, the table of its records and its figures."""
    name = section.name
    out = [
        f"<section class='chapter' id='{name}'><h2>{e(section.title)}</h2><p>{e(section.prose)}</p>"
    ]
    if name in durations:
        out.append(f"<p><i>Run time: {durations[name]:.1f} s.</i></p>")
    out.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in _COLUMNS) + "</tr>")
    out += [_row(r) for r in section_records(records, name)]
    out.append("</table>")
    figs = figures(fig_dir, section)
    if figs:
        out.append("<div class='figures'>")
        out += [_figure(fig) for fig in figs]
        out.append("</div>")
    out.append("</section>")
    return out


def page(
    records: Sequence[Record], fig_dir: Path, quick: bool, durations: Mapping[str, float]
) -> str:
    """The whole report as one HTML page, figures and animations embedded.

    Parameters
    ----------
    records : sequence of Record
        Every record, each with its ``experiment``.
    fig_dir : Path
        The folder of the figures and animations.
    quick : bool
        Whether this was a quick run (the page says so).
    durations : mapping of str to float
        Seconds each experiment ran, by name.

    Returns
    -------
    str
        The HTML page.
    """
    out = _head(records, quick) + _toc(fig_dir)
    for section in sections():
        out += _section(section, records, fig_dir, durations)
    out.append(f"<script>{_SCRIPT}</script></body></html>")
    return "\n".join(out) + "\n"
