"""Learning to walk (thesis chapter 6, any walker): each step is one trial of cyclic ILC.

* :mod:`ilc.walker.impulse`: cyclic D-ILC with one impulse per step (section 6.1);
* :mod:`ilc.walker.reference`: the periodic reference gait of the whole-step scheme;
* :mod:`ilc.walker.trials`: one step as a trial of non-uniform length;
* :mod:`ilc.walker.lifted_step`: a reference step's responses, from compiled sensitivities;
* :mod:`ilc.walker.feedback`: the reference feedback (per-joint PD, periodic LQR);
* :mod:`ilc.walker.walker_law`, :mod:`ilc.walker.law_design`: any lifted law on a walker,
  its learning operator and its design;
* :mod:`ilc.walker.learning_operator`: the linearised learning loop and chapter 6's gains;
* :mod:`ilc.walker.learn_setup`: a run's reference, feedback and law, from its choices;
* :mod:`ilc.walker.roughness`: walks over rough ground and the roughness limit;
* :mod:`ilc.walker.pd_ilc`: the modified cyclic PD-ILC (sections 6.2-6.3), its schedules and
  its basin of attraction;
* :mod:`ilc.walker.job`: the ``ilc walk-learn`` job;
* :mod:`ilc.walker.result`, :mod:`ilc.walker.learn_result`: its typed result,
  :class:`~ilc.walker.result.WalkLearnResult`, and how a run fills it;
* :mod:`ilc.walker.checkpoint`: resumable checkpoints of long runs.
"""
