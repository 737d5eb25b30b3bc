"""The application: the ``ilc`` command line, the main job (``reproduce``), its report, and
the benchmark against the baselines a user would otherwise write."""
