"""One walk-learn run: its spec, its preparation, its jobs and its result.

The flow, module by module:

* :mod:`~ilc.walker.run.spec`: :class:`WalkLearnSpec`, every setting of a run, built once
  (:meth:`WalkLearnSpec.defaults_for` fills in what the model declares);
* :mod:`~ilc.walker.run.setup`: the reference, feedback and law the spec asks for
  (:func:`~ilc.walker.run.setup.prepare`), the simulated robot's parameters;
* :mod:`~ilc.walker.run.jobs`: the job (:func:`run_spec`), with its branches
  :mod:`~ilc.walker.run.pd` (whole-step learning, checkpoints) and
  :mod:`~ilc.walker.run.impulse` (section 6.1);
* :mod:`~ilc.walker.run.result` and :mod:`~ilc.walker.run.record`: the typed result and how
  a whole-step run fills it (the ``ilc walk-learn --json`` record).
"""

from ilc.walker.run.jobs import run_spec
from ilc.walker.run.pd import Interrupted
from ilc.walker.run.result import WalkLearnResult
from ilc.walker.run.setup import LearnSetup, prepare
from ilc.walker.run.spec import WalkLearnSpec

__all__ = [
    "Interrupted",
    "LearnSetup",
    "WalkLearnResult",
    "WalkLearnSpec",
    "prepare",
    "run_spec",
]
