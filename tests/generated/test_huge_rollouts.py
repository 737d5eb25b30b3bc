"""A rollout too long for the machine is refused in one line naming ``n_steps``, before numpy
tries (and fails) to allocate its trajectory."""

import numpy as np
import pytest

import generated
from generated import InputError

X0 = [0.1, -0.2, 0.0, 0.0]


@pytest.mark.parametrize("method", ["rollout", "rollout_sens", "walk_segment"])
def test_a_huge_rollout_raises_input_error_naming_n_steps(method):
    model = generated.get("compass_gait")
    args = (X0, np.zeros(model.n_u), 1e-3, 10**12)
    extra = (0.01, 0.1) if method == "walk_segment" else ()
    with pytest.raises(InputError, match=rf"compass_gait\.{method}: n_steps too large"):
        getattr(model, method)(*args, *extra)


def test_an_ordinary_rollout_still_runs():
    model = generated.get("compass_gait")
    assert model.rollout(X0, np.zeros(model.n_u), 1e-3, 5).shape == (6, model.n_x)
