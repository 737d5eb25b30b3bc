"""A walk whose state turns non-finite ends in a ``non_finite_state`` fall under either
integrator (the fixed-step RK4 loop in Python and the compiled error-controlled walk)."""

import numpy as np
import pytest

import generated
from ilc.sim.hybrid import SimulationOptions, walk


@pytest.mark.parametrize("rtol", [None, 1e-6])
def test_a_degenerate_mass_ends_the_walk_as_a_non_finite_fall(rtol):
    model = generated.get("compass_gait")
    params = {**model.params(), "m": 1e-300}
    result = walk(
        model, np.array(model.default_state), 3, params=params, options=SimulationOptions(rtol=rtol)
    )
    assert result.fall is not None and result.fall.reason == "non_finite_state"
    assert all(np.isfinite(s.x_post).all() for s in result.steps)
