"""Shared by the user-model tests: the example file, a private cache, a tiny model file."""

from __future__ import annotations

import contextlib
import os
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
EXAMPLE = ROOT / "examples" / "long_leg_compass.py"

#: Two one-link pendulums in one file (``FILE.py:SHORT``, ``FILE.py:LONG``): quick to build.
PENDULUMS = textwrap.dedent("""
    import sympy as sp
    from symbolic.mechanism import Mechanism, PointMass, positive

    th = sp.Symbol("th", real=True)
    P = (positive("m", 1.0, "kg", "bob"), positive("L", 1.0, "m", "rod"))
    m, L = (p.symbol for p in P)

    def pendulum(name):
        return Mechanism(
            name=name, description="a pendulum", coordinates=(th,),
            coordinate_descriptions=("angle",), parameters=P,
            bodies=(PointMass("bob", m, (L * sp.sin(th), -L * sp.cos(th))),),
            gravity=(sp.Integer(0), -sp.Float(9.81)), input_matrix=sp.Matrix([[1]]),
            input_names=("u",), equilibrium=(sp.Integer(0),),
        )

    SHORT = pendulum("short_pendulum")
    LONG = pendulum("long_pendulum")
""")


@contextlib.contextmanager
def cache_env(folder: Path):
    """``$ILC_CACHE_DIR`` set to ``folder`` for the block (restored after)."""
    old = os.environ.get("ILC_CACHE_DIR")
    os.environ["ILC_CACHE_DIR"] = str(folder)
    try:
        yield folder
    finally:
        if old is None:
            os.environ.pop("ILC_CACHE_DIR", None)
        else:
            os.environ["ILC_CACHE_DIR"] = old
