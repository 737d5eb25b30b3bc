"""What a walk holds in memory: the estimate the memory budget checks before walking."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ilc.sim.steps import DEFAULT_OPTIONS, SimulationOptions

if TYPE_CHECKING:
    from generated.protocol import WalkerModel

ALLOCATOR_FACTOR = 1.3
"""What the allocator and the objects' headers add to a kept step's bytes, as measured."""


def walk_memory_bytes(
    model: WalkerModel,
    n_steps: int,
    options: SimulationOptions = DEFAULT_OPTIONS,
    keep: int | None = None,
) -> float:
    """Bytes that :func:`~ilc.sim.hybrid.walk` keeps for ``n_steps`` steps (all, or the last
    ``keep``), as the process measures them.

    A kept :class:`~ilc.sim.steps.Step` holds its start, pre- and post-impact states, its
    input, and per event (knee strike, heel strike) an :class:`~ilc.sim.steps.EventRecord`
    with two more states: about 400 bytes, 900 per event and ``8 n_x`` per state vector,
    times :data:`ALLOCATOR_FACTOR`; with
    ``options.record_trajectory`` also about ``3 / h`` samples of the state.
    ``tests/cli/test_memory_estimates.py`` holds it within 2x of the measured peak.

    Parameters
    ----------
    model, n_steps, options, keep
        As for :func:`~ilc.sim.hybrid.walk`.

    Returns
    -------
    float
    """
    kept = n_steps if keep is None else min(keep, n_steps)
    events = max(1, len(getattr(model, "cycle", ()) or ()))
    objects = 400.0 + 900.0 * events + 8.0 * model.n_x * (3 + 2 * events)
    per_step = ALLOCATOR_FACTOR * objects
    if options.record_trajectory:
        per_step += ALLOCATOR_FACTOR * 8.0 * (model.n_x + 1) * 3.0 / options.h
    return kept * per_step
