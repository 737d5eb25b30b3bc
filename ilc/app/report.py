"""The reproduction report: Markdown and a self-contained HTML page, one section per chapter.

Figures are embedded in the HTML as base64 PNG, so the file opens on its own. A small inline
script marks ``<body data-images-loaded="N" data-images-total="M">`` once the page has loaded,
which lets a headless browser check that every figure really rendered.
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path
from typing import Dict, List, Sequence

CHAPTERS = {
    "chapter3": (
        "Chapter 3: the compass-gait biped, passive walking",
        (
            "Passive walking from the thesis initial state: on flat ground the impacts take energy "
            "away and every step is shorter than the last; down a 3 degree slope gravity pays for "
            "the impacts and the gait settles on a stable limit cycle, found here by Newton with "
            "its Floquet multipliers. The linearised model follows the nonlinear one closely over "
            "a swing, and +-20 % hip or leg mass changes the limit cycles only mildly."
        ),
    ),
    "chapter4": (
        "Chapter 4: D-ILC with identical initial conditions",
        (
            "The input-error operator T of D-ILC is lower triangular with one repeated eigenvalue: "
            "a Jordan chain. Every component ends up converging at that eigenvalue's rate, the "
            "first from the start and the later ones only after a transient whose length grows "
            "with the sample index; the rate of the whole error vector lies between the eigenvalue "
            "and the largest singular value. On the pendulum the three gain choices give the "
            "printed eigenvalues and the errors reach machine precision."
        ),
    ),
    "chapter5": (
        "Chapter 5: cyclic ILC without reset",
        (
            "When each swing starts from where the last one ended, the operator gains a block for "
            "the initial state. Cyclic D-ILC then has an eigenvalue exactly 1 with the eigenvector "
            "of Theorem 5.1, so a constant offset remains; adding a proportional term (PD-ILC) "
            "moves every eigenvalue inside the unit circle and the errors vanish. The stability "
            "map shows the sector of stable (Kp, Kd)."
        ),
    ),
    "chapter6": (
        "Chapter 6: cyclic ILC teaches the compass gait to walk",
        (
            "Each step is one trial and the impact carries the state error into the next. "
            "Impulsive D-ILC finds a periodic gait; the modified PD-ILC of eq. 6.4, with gains "
            "designed on the linearised learning loop, learns the whole torque profile of a "
            "flat-ground reference gait from zero torque, ending on feedforward alone in a stable "
            "gait. The section 6.3 gains sit at the stability boundary of our reference and fail, "
            "which we report as measured."
        ),
    ),
}


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        if len(value) > 6:
            return "[" + ", ".join(_fmt(v) for v in value[:3]) + f", ... ({len(value)} values)]"
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


def _chapter_records(records: List[Dict], chapter: str) -> List[Dict]:
    return [r for r in records if r.get("experiment") == chapter]


def _figures(fig_dir: Path, chapter: str) -> List[Path]:
    number = chapter.replace("chapter", "")

    def key(p: Path):
        match = re.match(r"fig_\d+_(\d+)", p.stem)
        return (int(match.group(1)) if match else 10**6, p.stem)  # unnumbered (extra) figures last

    return sorted(fig_dir.glob(f"fig_{number}_*.png"), key=key)


def markdown(records: List[Dict], fig_dir: Path, quick: bool, durations: Dict[str, float]) -> str:
    lines = [
        "# Reproduction of the thesis experiments"
        + (" (QUICK run: fewer trials and steps)" if quick else ""),
        "",
    ]
    ok = sum(r["ok"] for r in records)
    lines += [f"{ok} of {len(records)} results reproduced within tolerance.", ""]
    for chapter, (title, text) in CHAPTERS.items():
        recs = _chapter_records(records, chapter)
        lines += ["---", "", f"## {title}", "", text, ""]
        if chapter in durations:
            lines += [f"_Run time: {durations[chapter]:.1f} s._", ""]
        lines += [
            "| quantity | section | thesis | reproduced | tolerance | ok | note |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in recs:
            cells = [
                r["quantity"],
                r["section"],
                _fmt(r["thesis"]),
                _fmt(r["reproduced"]),
                _fmt(r["tolerance"]),
                "ok" if r["ok"] else "**FAILED**",
                r.get("note", ""),
            ]
            lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
        lines.append("")
        for fig in _figures(fig_dir, chapter):
            lines += [f"![{fig.stem}](figures/{fig.name})", ""]
    return "\n".join(lines) + "\n"


_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
section.chapter { page-break-before: always; border-top: 2px solid #888; padding-top: 1em; }
table { border-collapse: collapse; width: 100%; font-size: 0.85em; margin: 1em 0; }
th, td { border: 1px solid #bbb; padding: 3px 6px; text-align: left; vertical-align: top; }
th { background: #eee; }
td.fail { color: #b00; font-weight: bold; }
td.ok { color: #070; }
figure { display: inline-block; margin: 0.5em; width: 47%; vertical-align: top; }
figure img { width: 100%; }
figcaption { font-size: 0.8em; color: #555; }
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


def html_page(records: List[Dict], fig_dir: Path, quick: bool, durations: Dict[str, float]) -> str:
    e = html.escape
    ok = sum(r["ok"] for r in records)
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
    out.append(f"<p>{ok} of {len(records)} results reproduced within tolerance.</p>")
    for chapter, (title, text) in CHAPTERS.items():
        recs = _chapter_records(records, chapter)
        out += [f"<section class='chapter' id='{chapter}'><h2>{e(title)}</h2><p>{e(text)}</p>"]
        if chapter in durations:
            out.append(f"<p><i>Run time: {durations[chapter]:.1f} s.</i></p>")
        out.append(
            "<table><tr><th>quantity</th><th>section</th><th>thesis</th><th>reproduced</th>"
            "<th>tolerance</th><th>ok</th><th>note</th></tr>"
        )
        for r in recs:
            cls, word = ("ok", "ok") if r["ok"] else ("fail", "FAILED")
            out.append(
                "<tr>"
                + "".join(
                    f"<td>{e(_fmt(v) if not isinstance(v, str) else v)}</td>"
                    for v in (
                        r["quantity"],
                        r["section"],
                        r["thesis"],
                        r["reproduced"],
                        r["tolerance"],
                    )
                )
                + f"<td class='{cls}'>{word}</td><td>{e(r.get('note', ''))}</td></tr>"
            )
        out.append("</table>")
        for fig in _figures(fig_dir, chapter):
            data = base64.b64encode(fig.read_bytes()).decode()
            out.append(
                f"<figure><img alt='{e(fig.stem)}' src='data:image/png;base64,{data}'>"
                f"<figcaption>{e(fig.stem)}</figcaption></figure>"
            )
        out.append("</section>")
    out.append(f"<script>{_SCRIPT}</script></body></html>")
    return "\n".join(out) + "\n"


def results_json(records: Sequence[Dict]) -> str:
    """Deterministic JSON of the records (sorted keys, numpy scalars as Python numbers)."""

    def default(o):
        if hasattr(o, "tolist"):
            return o.tolist()
        if hasattr(o, "item"):
            return o.item()
        raise TypeError(type(o).__name__)

    return json.dumps(list(records), indent=1, sort_keys=True, default=default) + "\n"
