"""Simulation: step inputs, the hybrid walking simulator, Poincare analysis, linear models.

``THESIS_X0`` is the thesis' initial (post-impact) state of the compass gait, section 3.3.1,
``[q1, q2, dq1, dq2]``; every module that needs it imports it from here.
"""

import numpy as np

THESIS_X0 = np.array([0.2, -0.4, -0.8, 2.1])
THESIS_X0.setflags(write=False)
