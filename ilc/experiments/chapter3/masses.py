"""Thesis chapter 3, section 3.7: passive walking with +-20 % hip or leg mass (figs 3.9, 3.10)."""

from __future__ import annotations

from pathlib import Path

from generated import compass_gait
from ilc import plots
from ilc.experiments.chapter3.passive import RECORD
from ilc.experiments.records import Record, record
from ilc.sim import THESIS_X0
from ilc.sim.hybrid import walk


def _mass_family(fig_dir: Path, quick: bool, fig: str, name: str) -> list[Record]:
    """Passive walks on flat ground with parameter ``name`` at 80, 100 and 120 %."""
    cg = compass_gait
    family = []
    for scale in (0.8, 1.0, 1.2):
        value = cg.defaults[name] * scale
        family.append(
            (
                f"{name} = {value:g} kg",
                walk(
                    cg,
                    THESIS_X0,
                    6 if quick else 10,
                    params={"slope": 0.0, name: value},
                    options=RECORD,
                ),
            )
        )
    label = "hip" if name == "m_h" else "leg"
    plots.phase_family(
        family,
        fig_dir / f"fig_{fig}_phase_{label}_mass.png",
        f"Fig. {fig.replace('_', '.')}: +-20 % {label} mass, flat ground",
    )
    complete = all(not w.fell for _, w in family)
    return [
        record(
            f"+-20 % {label} mass: all three walks complete",
            "3.7",
            None,
            complete,
            check=complete,
            what=f"none of the walks at 80, 100 and 120 % {label} mass falls",
            note=f"fig. {fig.replace('_', '.')} draws the phase portraits of all three "
            "passive walks: the changed mass changes the gait, not whether it walks",
        )
    ]


def hip_mass_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Passive gait on flat ground with +-20 % hip mass, section 3.7 (fig. 3.9).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Walk 6 steps instead of 10.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    return _mass_family(fig_dir, quick, "3_9", "m_h")


def leg_mass_study(fig_dir: Path, quick: bool = False) -> list[Record]:
    """Passive gait on flat ground with +-20 % leg mass, section 3.7 (fig. 3.10).

    Parameters
    ----------
    fig_dir : Path
        Directory for the figures.
    quick : bool
        Walk 6 steps instead of 10.

    Returns
    -------
    list of Record
        The result records (see :func:`ilc.experiments.records.record`).
    """
    return _mass_family(fig_dir, quick, "3_10", "m")
