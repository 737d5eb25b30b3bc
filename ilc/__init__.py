"""Runtime for iterative learning control of walking robots.

This package drives the generated, compiled dynamics of :mod:`generated`; it never imports
SymPy. Later modules add hybrid walking simulation, lifted ILC operators, update laws,
cyclic learning and the thesis experiments. The command line is :mod:`ilc.app.cli`.
"""

__version__ = "0.1.0"
