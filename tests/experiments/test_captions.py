"""Every figure (and animation) a run writes has a caption, and no caption is empty."""

import pytest

from ilc.experiments import registry
from ilc.experiments.registry import all_captions, caption

CAPTIONS = all_captions()


def _written_stems(folder):
    return {p.stem for p in folder.iterdir() if p.suffix in (".png", ".gif")}


@pytest.mark.parametrize("chapter", registry.names())
def test_a_quick_run_writes_only_captioned_figures(chapter_run, chapter):
    figures = chapter_run(chapter).figures  # the session's shared run (tests/shared_runs.py)
    stems = _written_stems(figures)
    assert stems, f"{chapter} wrote no figures"
    missing = sorted(stems - set(CAPTIONS))
    assert not missing, f"figures without a caption in {chapter}/captions.py: {missing}"
    animation = ANIMATIONS.get(chapter)
    if animation:
        assert animation in stems
        assert (figures / f"{animation}.gif").stat().st_size < 1_500_000


ANIMATIONS = {
    "chapter3": "anim_3_passive_slope",
    "chapter6": "anim_6_learned_flat",
    "walkers": "anim_walkers_kneed",
}


def test_no_caption_is_empty():
    assert CAPTIONS
    empty = [stem for stem, text in CAPTIONS.items() if not text.strip()]
    assert not empty
    for stem, text in CAPTIONS.items():
        assert stem.startswith(("fig_", "anim_")), stem
        assert text.strip().endswith((".", ")")), stem
        assert "  " not in text, stem


def test_caption_names_a_missing_figure():
    with pytest.raises(KeyError, match="fig_9_9_nothing"):
        caption("fig_9_9_nothing")
