"""Beyond the thesis: learning to walk for any walker, with any law, on rough ground.

The section's studies live in two modules: :mod:`ilc.experiments.learning_walkers` (RABBIT
and the kneed walker learn optimised gaits; every walker with 15 % mass errors) and
:mod:`ilc.experiments.learning_ground` (norm-optimal ILC beside eq. 6.4; the compass gait on
rough ground). Each study takes ``(fig_dir, quick)``, writes its figures and returns records.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List

from ilc.experiments import learning_ground, learning_walkers

STUDIES = learning_walkers.STUDIES + learning_ground.STUDIES


def run(fig_dir: Path, quick: bool = False) -> List[Dict]:
    """Run every study of this section; returns the records."""
    records: List[Dict] = []
    for study in STUDIES:
        records += study(Path(fig_dir), quick)
    return records
