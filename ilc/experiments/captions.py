"""The caption of every figure the experiments write: what it shows and what to look for.

Keys are figure file stems (``fig_3_6_stick_slope``); the report prints the caption under the
figure (``<figcaption>`` in HTML, a line of text in Markdown). A test checks that every
figure a run writes has one.
"""

from __future__ import annotations

from typing import Dict

CAPTIONS: Dict[str, str] = {}


def caption(stem: str) -> str:
    """The caption of figure ``stem``; ``KeyError`` (naming it) if it has none."""
    try:
        return CAPTIONS[stem]
    except KeyError:
        raise KeyError(f"figure {stem!r} has no caption in ilc/experiments/captions.py") from None
