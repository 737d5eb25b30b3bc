"""Learning to walk (thesis chapter 6, any walker): each step is one trial of cyclic ILC.

* :mod:`ilc.walker.impulse`: cyclic D-ILC with one impulse per step (section 6.1);
* :mod:`ilc.walker.reference`: the periodic reference gait of the whole-step scheme;
* :mod:`ilc.walker.trials`: one step as a trial of non-uniform length;
* :mod:`ilc.walker.lifted_step`: a reference step's responses, from compiled sensitivities;
* :mod:`ilc.walker.feedback`: the reference feedback (per-joint PD, periodic LQR);
* :mod:`ilc.walker.walker_law`, :mod:`ilc.walker.law_design`: any lifted law on a walker,
  its learning operator and its design;
* :mod:`ilc.walker.learning_operator`: the linearised learning loop and chapter 6's gains;
* :mod:`ilc.walker.roughness`: walks over rough ground and the roughness limit;
* :mod:`ilc.walker.pd_ilc`: the modified cyclic PD-ILC (sections 6.2-6.3), its schedules and
  its basin of attraction;
* :mod:`ilc.walker.run`: one ``ilc walk-learn`` run: its frozen
  :class:`~ilc.walker.run.spec.WalkLearnSpec` (the walker's declared defaults filled in), its
  preparation, jobs and typed result (:class:`~ilc.walker.run.result.WalkLearnResult`);
* :mod:`ilc.walker.checkpoint`: resumable checkpoints of long runs.

A model is anything that satisfies :class:`WalkerModel` (``generated.protocol``, re-exported
here): what it learns by default is ``model.learning``, declared with the model.
"""

from generated.protocol import LearnDefaults, WalkerModel

__all__ = ["LearnDefaults", "WalkerModel"]
