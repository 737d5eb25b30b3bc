"""The benchmark's baselines compute the same thing as the compiled code."""

import numpy as np

from ilc.learn import laws
from ilc.learn.operators import (
    input_error_operator,
)
from ilc.learn.plants import pendulum
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import learn

PEND = pendulum()


def test_benchmark_baselines_compute_the_same_thing():
    from benchmarks.lifted_ilc import naive_cyclic_operator, per_sample_learning

    ref = pd_tracking_reference(PEND, 40)
    kd = np.array([[0.0, 0.5]])
    np.testing.assert_allclose(
        per_sample_learning(PEND, kd[0], ref, 50),
        learn(PEND, laws.D(kd), ref, 51).u[-1, :, 0],
        atol=1e-12,
    )
    kd2 = np.array([[0.5, 0.5]])
    np.testing.assert_allclose(
        naive_cyclic_operator(PEND, kd2, 20),
        input_error_operator(PEND, laws.D(kd2), 20, True),
        atol=1e-14,
    )
