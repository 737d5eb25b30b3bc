"""The thesis experiments, one package per report section, found by the registry.

Each section (``chapter3`` ... ``chapter6``, then beyond the thesis ``walkers``, ``gaits``,
``learning`` and ``sweeps``) is a package whose ``__init__`` declares an
:class:`~ilc.experiments.registry.Experiment` (name, title, prose, order, figure tag and
captions) and a ``run(fig_dir, quick)`` that runs its studies and returns
:class:`~ilc.experiments.records.Record` s. Inside a package the studies are split by topic
(``chapter6/{impulse,gains,learning,figures,captions}.py``). The report
(:mod:`ilc.report`) and ``ilc experiment`` discover the sections through
:func:`ilc.experiments.registry.experiments`: a new section is one more module here.
"""
