"""The reproduction report: Markdown and a self-contained HTML page, one section per chapter.

Every record has a ``status`` (``match``, ``differs`` or ``observed``, see
:mod:`ilc.experiments.records`) and, where something is checked, a ``check``; the report's
headline (:func:`headline`) counts both, and each chapter's table shows them beside the
thesis' number and ours. Figures (``fig_<chapter>_*.png``) and animations
(``anim_<chapter>_*.gif``) follow their chapter's table, each with its caption from
:mod:`ilc.experiments.captions`; a table of contents lists the chapters and their figures.

The HTML page (:mod:`ilc.report.html`) embeds figures as base64, so the file opens on its
own.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Dict, List, Sequence

from ilc.core.jsonio import finite_or_none
from ilc.experiments import captions
from ilc.experiments.records import status_of

CHAPTERS = {
    "chapter3": (
        "Chapter 3: the compass-gait biped, passive walking",
        (
            "Passive walking from the thesis initial state: on flat ground the impacts take energy "
            "away and every step is shorter than the last; down a 3 degree slope gravity pays for "
            "the impacts and the gait settles on a stable limit cycle, found here by Newton with "
            "its Floquet multipliers. The linearised model follows the nonlinear one closely over "
            "a swing, and with +-20 % hip or leg mass the passive gait changes but still walks."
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
    "walkers": (
        "Beyond the thesis: walkers with knees",
        (
            "The thesis' future work names a kneed robot model. The passive kneed walker "
            "(McGeer 1990, with Hsu Chen's 2007 masses) is declared as a cycle of two phases, "
            "swing knee free until it locks at the knee strike, then straight legs until the heel "
            "strike, and goes through the same derivation, generated code and simulator as the "
            "compass gait. Newton finds its passive gait from the declared start; the two impacts "
            "together take exactly the energy that the descent gives, and the gait is stable. "
            "The five-link RABBIT has no passive gait; under a virtual-constraint PD controller "
            "(phase variable the stance tibia angle) it walks on flat ground, and Newton through "
            "the controlled step map finds a stable periodic gait with moderate torques, the "
            "stance foot pressed on the ground throughout the step."
        ),
    ),
    "gaits": (
        "Beyond the thesis: optimised reference gaits",
        (
            "Walking ILC needs a reference gait, and the thesis lists optimality and energy as "
            "future work. Direct collocation through the impacts (Hermite-Simpson on every "
            "phase, the generated reset maps, IPOPT) finds the least-torque compass gait at the "
            "chapter-6 reference's period and step length, with less torque than that PD "
            "reference, and the cost of transport against speed by continuation."
        ),
    ),
    "learning": (
        "Beyond the thesis: learning to walk, any walker, any law, rough ground",
        (
            "Chapter 6's learning loop, generalised: each step of any declared walker is one "
            "trial, its sensitivities come from the compiled step through every phase and "
            "impact, and any lifted law runs on it. RABBIT and the kneed walker learn optimised "
            "gaits that are unstable open loop: RABBIT keeps a periodic LQR feedback whose "
            "effort learning removes; the kneed walker learns from zero feedforward and its "
            "feedback fades to nothing. Norm-optimal ILC converges on the compass gait at the "
            "rate its learning operator predicts, and learning on the way lets the compass gait "
            "walk far rougher ground than its passive or replayed gait."
        ),
    ),
    "sweeps": (
        "Beyond the thesis: sweeps, gain maps and robustness",
        (
            "Questions one run cannot answer, each answered by one sweep of many independent "
            "runs on local processes (the same command runs on a Dask cluster), its rows "
            "streamed to a Parquet file kept beside the figures. A walking gain map runs "
            "chapter 6's learning at every point of a grid of gain scalings and marks where "
            "the linearised learning loop's prediction and the nonlinear outcome disagree. The "
            "section 3.7 question, how model errors affect walking, becomes a Monte Carlo "
            "study of the hip and leg masses and the leg's split within 20 percent: does the "
            "robot keep a stable passive gait, and does learning designed on the nominal "
            "model still converge on it?"
        ),
    ),
}

STATUS_LEGEND = {
    "match": "the thesis prints a number and ours is within the stated tolerance",
    "differs": "the thesis prints a number and ours is not; the note says why",
    "observed": "the thesis prints no number; ours is shown with the claim it supports",
}


def _plural(n: int, one: str, many: str) -> str:
    return one if n == 1 else many


def headline(records: Sequence[Dict]) -> str:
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
        s == "differs" and not r.get("note", "").strip() for s, r in zip(status, records)
    )
    parts = [
        f"{match} of {printed} {_plural(printed, 'thesis number', 'thesis numbers')} "
        f"{_plural(match, 'matches', 'match')}",
        f"{differs} {_plural(differs, 'differs', 'differ')} "
        + (f"({unexplained} without an explanation)" if unexplained else "(explained)"),
        f"{observed} further {_plural(observed, 'result', 'results')} observed",
    ]
    checked = [r for r in records if r.get("check") is not None]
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


def failed_checks(records: Sequence[Dict]) -> List[Dict]:
    """The records whose check failed (``ok`` false), in order."""
    return [r for r in records if not r.get("ok", True)]


def check_text(rec: Dict) -> str:
    """``"pass: <what>"``, ``"FAILED: <what>"`` or ``"-"`` (nothing checked)."""
    check = rec.get("check")
    if check is None:
        return "-"
    return ("pass: " if check["passed"] else "FAILED: ") + check["what"]


def fmt(value) -> str:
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


def chapter_records(records: Sequence[Dict], chapter: str) -> List[Dict]:
    """The records of one experiment (``"chapter3"``, ...), in order."""
    return [r for r in records if r.get("experiment") == chapter]


def figures(fig_dir: Path, chapter: str) -> List[Path]:
    """The chapter's figures, by thesis number (unnumbered last), then its animations."""
    number = chapter.replace("chapter", "")

    def key(p: Path):
        match = re.match(r"fig_\d+_(\d+)", p.stem)
        return (int(match.group(1)) if match else 10**6, p.stem)  # unnumbered (extra) last

    pngs = sorted(fig_dir.glob(f"fig_{number}_*.png"), key=key)
    return pngs + sorted(fig_dir.glob(f"anim_{number}_*.gif"))


def caption(stem: str) -> str:
    """The figure's caption from :mod:`ilc.experiments.captions` (empty if it has none yet)."""
    return captions.CAPTIONS.get(stem, "")


# the end of a sentence, not of an abbreviation such as "fig. 4.3", "eq. 5.35" or "e.g."
_SENTENCE_END = re.compile(r"(?<![Ff]ig)(?<![Ff]igs)(?<![Ee]q)(?<!e\.g)(?<!i\.e)\.\s+(?=[A-Z(])")


def short_caption(stem: str, limit: int = 90) -> str:
    """The caption's first sentence, cut to about ``limit`` characters (for the contents)."""
    text = _SENTENCE_END.split(caption(stem))[0].rstrip(".")
    if len(text) <= limit:
        return text
    return text[: limit - 3].rsplit(" ", 1)[0].rstrip(",;:") + "..."


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def markdown(records: List[Dict], fig_dir: Path, quick: bool, durations: Dict[str, float]) -> str:
    """The report as Markdown (figures linked from ``figures/``)."""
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
            f"- {r['quantity']} ({r['section']}): {check_text(r)}"
            + (f" ({r['note']})" if r.get("note") else "")
            for r in failed
        ]
        lines.append("")
    lines += ["Status of a row:", ""]
    lines += [f"- `{s}`: {text}" for s, text in STATUS_LEGEND.items()]
    lines += ["", "## Contents", ""]
    for chapter, (title, _) in CHAPTERS.items():
        lines.append(f"- [{title}](#{chapter})")
        for fig in figures(fig_dir, chapter):
            text = short_caption(fig.stem)
            lines.append(f"  - [{fig.stem}](#{fig.stem})" + (f": {text}" if text else ""))
    lines.append("")
    for chapter, (title, text) in CHAPTERS.items():
        lines += ["---", "", f'<a id="{chapter}"></a>', "", f"## {title}", "", text, ""]
        if chapter in durations:
            lines += [f"_Run time: {durations[chapter]:.1f} s._", ""]
        lines += [
            "| quantity | section | thesis | reproduced | tolerance | status | check | note |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in chapter_records(records, chapter):
            status = status_of(r)
            cells = [
                r["quantity"],
                r["section"],
                fmt(r["thesis"]),
                fmt(r["reproduced"]),
                fmt(r["tolerance"]),
                f"**{status}**" if status == "differs" else status,
                check_text(r).replace("FAILED", "**FAILED**"),
                r.get("note", ""),
            ]
            lines.append("| " + " | ".join(_md_cell(c) for c in cells) + " |")
        lines.append("")
        for fig in figures(fig_dir, chapter):
            lines += [f'<a id="{fig.stem}"></a>', "", f"![{fig.stem}](figures/{fig.name})", ""]
            text = caption(fig.stem)
            lines += [f"*{fig.stem}*" + (f": {text}" if text else ""), ""]
    return "\n".join(lines) + "\n"


def html_page(records: List[Dict], fig_dir: Path, quick: bool, durations: Dict[str, float]) -> str:
    """The report as one self-contained HTML page (see :mod:`ilc.report.html`)."""
    from ilc.report import html as report_html  # it builds on this module's helpers

    return report_html.page(records, fig_dir, quick, durations)


def results_json(records: Sequence[Dict]) -> str:
    """Deterministic, strict JSON of the records (sorted keys, numpy scalars as Python
    numbers, a non-finite number as ``null``)."""

    def default(o):
        if hasattr(o, "tolist"):
            return o.tolist()
        if hasattr(o, "item"):
            return o.item()
        raise TypeError(type(o).__name__)

    return (
        json.dumps(
            finite_or_none(list(records)),
            indent=1,
            sort_keys=True,
            default=default,
            allow_nan=False,
        )
        + "\n"
    )
