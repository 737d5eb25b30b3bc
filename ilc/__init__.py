"""Runtime for iterative learning control of walking robots.

This package drives the generated, compiled dynamics of :mod:`generated`; it never imports
SymPy. Its layers read in the order data flows, and nothing imports upward:

* :mod:`ilc.core` and :mod:`ilc.errors`: validation, spectra, strict JSON, output paths,
  memory budgets, progress bars, and the exceptions;
* :mod:`ilc.sim`: step inputs, the hybrid walking simulator (fixed-step RK4, or whole steps
  and walks in one compiled error-controlled call), Poincare analysis, linear models;
* :mod:`ilc.gait`: optimised reference gaits (direct collocation through the impacts);
* :mod:`ilc.learn`: plants, update laws, learning runs, references, lifted error operators and
  their eigen-analysis;
* :mod:`ilc.walker`: learning to walk, each step one trial (the ``walk-learn`` job);
* :mod:`ilc.sweep`: many independent runs (gain maps, robustness studies) on local processes
  or a Dask cluster, streamed to a resumable Parquet file;
* :mod:`ilc.plots`: figures;
* :mod:`ilc.experiments`: the thesis' chapters and the sections beyond it, one function per
  study;
* :mod:`ilc.report`: the main job ``reproduce`` and its report;
* :mod:`ilc.cli`: the ``ilc`` command line (the benchmarks live outside the package, in the
  top-level ``benchmarks``; ``ilc bench`` is a thin entry to them).
"""

__version__ = "0.1.0"
