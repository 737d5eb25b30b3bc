"""``ilc fixed-point``: the periodic passive gait by Newton, with its Floquet multipliers."""

from __future__ import annotations

import argparse

from ilc.cli.argtypes import add_subcommand, state_vector
from ilc.cli.options import walker_options
from ilc.core.jsonio import dumps

NAME = "fixed-point"
SUMMARY = "periodic passive gait by Newton, with its multipliers"
ORDER = 30
EXAMPLES = ["ilc fixed-point", "ilc fixed-point --slope-deg -4 --json"]


def add_arguments(sub) -> argparse.ArgumentParser:
    """Add ``ilc fixed-point`` to the subparsers ``sub``."""
    p = add_subcommand(sub, NAME, SUMMARY, examples=EXAMPLES)
    walker_options(p)
    p.add_argument(
        "--guess",
        type=state_vector,
        default=None,
        help="initial guess, one number per state (default for the compass gait: the thesis "
        "initial state; other walkers need it)",
    )
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """``ilc fixed-point``: the fixed point (:func:`ilc.cli.passive_walks.fixed_point_job`)."""
    from ilc.cli import passive_walks

    result = passive_walks.fixed_point_job(
        args.slope_deg, args.guess, args.g, model=args.model, params=dict(args.param or [])
    )
    fp = result.fixed_point
    if args.json:
        print(dumps(result.to_json(), indent=2))
        return 0
    print(f"post-impact fixed point: {' '.join(f'{v:+.10f}' for v in fp.state)}")
    print(
        f"period {fp.period:.10f} s, step length {fp.step_length:.6f} m, residual {fp.residual:.1e}"
    )
    print("multipliers: " + ", ".join(f"{m:.6f}" for m in fp.multipliers))
    print(f"{'stable' if fp.stable else 'unstable'} (spectral radius {fp.spectral_radius:.6f})")
    for event, t in result.event_times.items():
        print(f"{event}: at {t:.6f} s, energy lost {result.energy_lost[event]:.6f} J")
    return 0
