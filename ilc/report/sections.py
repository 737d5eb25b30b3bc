"""The report's sections: one per registered experiment, with its records, figures and captions.

The sections, their order, titles, prose and captions come from the experiment registry
(:func:`ilc.experiments.registry.experiments`); nothing here lists them. A section shows its
experiment's figures (``fig_<tag>_*.png``, by thesis number, unnumbered last) and then its
animations (``anim_<tag>_*.gif``), each with the caption its experiment declares.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from ilc.experiments.records import Record
from ilc.experiments.registry import Experiment, all_captions, experiments


def sections() -> list[Experiment]:
    """The report's sections, in order: every registered experiment."""
    return experiments()


def section_records(records: Sequence[Record], name: str) -> list[Record]:
    """The records of the experiment ``name``, in order."""
    return [r for r in records if r.experiment == name]


def _figure_key(p: Path) -> tuple[int, str]:
    match = re.match(r"fig_\d+_(\d+)", p.stem)
    return (int(match.group(1)) if match else 10**6, p.stem)  # unnumbered (extra) last


def figures(fig_dir: Path, section: Experiment) -> list[Path]:
    """The section's figures, by thesis number (unnumbered last), then its animations."""
    pngs = sorted(fig_dir.glob(f"fig_{section.tag}_*.png"), key=_figure_key)
    return pngs + sorted(fig_dir.glob(f"anim_{section.tag}_*.gif"))


def caption(stem: str) -> str:
    """The figure's caption, as its experiment declares it (empty if it has none yet)."""
    return all_captions().get(stem, "")


# the end of a sentence, not of an abbreviation such as "fig. 4.3", "eq. 5.35" or "e.g."
_SENTENCE_END = re.compile(r"(?<![Ff]ig)(?<![Ff]igs)(?<![Ee]q)(?<!e\.g)(?<!i\.e)\.\s+(?=[A-Z(])")


def short_caption(stem: str, limit: int = 90) -> str:
    """The caption's first sentence, cut to about ``limit`` characters (for the contents)."""
    text = _SENTENCE_END.split(caption(stem))[0].rstrip(".")
    if len(text) <= limit:
        return text
    return text[: limit - 3].rsplit(" ", 1)[0].rstrip(",;:") + "..."
