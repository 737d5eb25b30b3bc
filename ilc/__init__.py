"""Runtime for iterative learning control of walking robots.

This package drives the generated, compiled dynamics of :mod:`generated`; it never imports
SymPy. Its layers read in the order data flows, and nothing imports upward:

* :mod:`ilc.core` and :mod:`ilc.errors`: validation, spectra, strict JSON, output paths,
  memory budgets, progress bars, and the exceptions;
* :mod:`ilc.sim`: step inputs, the hybrid walking simulator, Poincare analysis, linear models;
* :mod:`ilc.learn`: plants, update laws, learning runs, references, lifted error operators and
  their eigen-analysis;
* :mod:`ilc.walker`: learning to walk, each step one trial (the ``walk-learn`` job);
* :mod:`ilc.plots`: figures;
* :mod:`ilc.experiments`: the thesis' chapters, one function per study;
* :mod:`ilc.app`: the ``ilc`` command line, the main job ``reproduce`` with its report, and
  the benchmark.
"""

__version__ = "0.1.0"
