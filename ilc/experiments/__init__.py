"""The thesis experiments, one module per chapter, and the sections that go beyond it.

Each chapter module's ``run(fig_dir, quick)`` writes its figures and returns result records
(see :mod:`ilc.experiments.records`); it runs the module's ``STUDIES``, one function per
study, in order. :data:`EXPERIMENTS` names the chapter modules, in the order the command line
and :mod:`ilc.report.reproduce` run them.
"""

EXPERIMENTS = (
    "chapter3",
    "chapter4",
    "chapter5",
    "chapter6",
    "walkers",
    "gaits",
    "learning",
    "sweeps",
)
"""The thesis chapters, then beyond the thesis: ``walkers`` (the kneed walker of its future
work, and RABBIT), ``gaits`` (optimised reference gaits), ``learning`` (learning to walk
for any walker, with any law, on rough ground) and ``sweeps`` (a walking gain map and the
section 3.7 uncertainty study, each one sweep of many runs)."""
