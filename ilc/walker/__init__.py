"""Learning to walk (thesis chapter 6): each step of a walker is one trial of cyclic ILC.

* :mod:`ilc.walker.impulse`: cyclic D-ILC with one impulse per step (section 6.1);
* :mod:`ilc.walker.reference`: the periodic reference gait of the whole-step scheme;
* :mod:`ilc.walker.trials`: one step as a trial of non-uniform length;
* :mod:`ilc.walker.learning_operator`: the linearised learning loop and gains designed on it;
* :mod:`ilc.walker.pd_ilc`: the modified cyclic PD-ILC (sections 6.2-6.3), its schedules and
  its basin of attraction;
* :mod:`ilc.walker.job`: the ``ilc walk-learn`` job;
* :mod:`ilc.walker.result`: its typed result, :class:`~ilc.walker.result.WalkLearnResult`;
* :mod:`ilc.walker.checkpoint`: resumable checkpoints of long runs.
"""
