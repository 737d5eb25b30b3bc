"""``ilc bench``: our compiled code against the baseline a user would write, in one run.

Each entry is ``{"name", "ours_s", "baseline", "baseline_s", "ratio"}`` with
``ratio = baseline_s / ours_s`` (above 1: we are faster), plus entry-specific extras. Times
are the best of several repetitions (``time.perf_counter``), both sides measured in the same
process and run. Entries that time one-off costs against a budget name the budget as their
baseline. New benchmarks are entries of :data:`BENCHMARKS`.

This module is the runner (groups, selection, the table); the cases live in
:mod:`benchmarks.models` and :mod:`benchmarks.learning`, timed with
:mod:`benchmarks.timing`.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Optional

from benchmarks.adaptive import bench_adaptive
from benchmarks.gait import bench_gait
from benchmarks.learning import bench_ilc, bench_walk_learn
from benchmarks.models import bench_dynamics, bench_regenerate, bench_walking
from benchmarks.phases import bench_kneed_step
from benchmarks.sweeps import bench_sweeps
from benchmarks.walkers import bench_walkers
from ilc.errors import InputError

BENCHMARKS: Dict[str, Callable[[bool], List[Dict]]] = {
    "regenerate": bench_regenerate,
    "dynamics": bench_dynamics,
    "walking": bench_walking,
    "adaptive": bench_adaptive,
    "phases": bench_kneed_step,
    "ilc": bench_ilc,
    "walk_learn": bench_walk_learn,
    "gait": bench_gait,
    "walkers": bench_walkers,
    "sweeps": bench_sweeps,
}


# Entry names (or their stems, for entries named after their size) -> the group that makes them.
ENTRY_GROUPS = (
    ("regenerate", "regenerate"),
    ("compile", "regenerate"),
    ("dynamics", "dynamics"),
    ("rk4_rollout", "dynamics"),
    ("passive_step_adaptive", "adaptive"),
    ("passive_step", "walking"),
    ("kneed_step", "phases"),
    ("walk_learn_five_link", "walkers"),
    ("walk_learn", "walk_learn"),
    ("walk_", "walking"),
    ("learn_pendulum", "ilc"),
    ("analyse_T_D", "ilc"),
    ("gait_opt", "gait"),
    ("sweep_", "sweeps"),
)


def group_of(name: str) -> str:
    """The benchmark group that makes ``name`` (a group name, or an entry name or its stem).

    Raises
    ------
    InputError
        If ``name`` is neither a group nor an entry of one.
    """
    if name in BENCHMARKS:
        return name
    for stem, group in ENTRY_GROUPS:
        if name.startswith(stem):
            return group
    raise InputError(f"unknown benchmark {name!r}; groups: {', '.join(BENCHMARKS)}")


def run(quick: bool = False, only: Optional[List[str]] = None, log=print) -> List[Dict]:
    """Run the benchmark groups (all, or those that make the ``only`` entries).

    Returns the entries.
    """
    wanted = {group_of(o) for o in only} if only else set(BENCHMARKS)
    results = []
    for group in BENCHMARKS:
        if group not in wanted:
            continue
        log(f"[bench] {group} ...")
        for entry in BENCHMARKS[group](quick):
            if not only or group in only or entry["name"] in only:
                results.append(entry)
    return results


def _fmt_time(s: Optional[float]) -> str:
    if s is None:
        return "-"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if s >= scale:
            return f"{s / scale:.3g} {unit}"
    return f"{s / 1e-9:.3g} ns"


def format_table(results: List[Dict]) -> str:
    """The benchmark entries as a plain-text table: times, ratio, baseline and extras."""
    lines = [f"{'benchmark':<26} {'ours':>10} {'baseline':>10} {'ratio':>8}  baseline", "-" * 100]
    for r in results:
        ratio = (
            "-"
            if r["ratio"] is None
            else f"{r['ratio']:.2g}x"
            if r["ratio"] < 1
            else f"{r['ratio']:.1f}x"
        )
        extra = f"  [{r['states_per_s']:.3g} states/s]" if "states_per_s" in r else ""
        extra += f"  [{r['steps_per_s']:.0f} steps/s]" if "steps_per_s" in r else ""
        if "ours_error" in r:
            extra += f"  [errors: ours {r['ours_error']:.1e}, baseline {r['baseline_error']:.1e}]"
        lines.append(
            f"{r['name']:<26} {_fmt_time(r['ours_s']):>10} "
            f"{_fmt_time(r['baseline_s']):>10} {ratio:>8}  "
            f"{r['baseline']}{extra}"
        )
    return "\n".join(lines)
