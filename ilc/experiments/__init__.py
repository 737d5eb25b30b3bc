"""The thesis experiments, one module per chapter. Each ``run(fig_dir, quick)`` writes its
figures and returns result records (see :mod:`ilc.experiments.records`)."""
