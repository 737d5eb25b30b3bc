"""Actuator work per step: the energy balance of a periodic actuated gait, and against the gait
optimiser's own quadrature."""

import numpy as np
import pytest
from conftest import model

from ilc.gait import GaitTargets, optimise_gait
from ilc.sim.energy import cost_of_transport
from ilc.sim.hybrid import SimulationOptions, simulate_step

cg, kw = model("compass_gait"), model("kneed_walker")
MEASURE = SimulationOptions(measure_work=True)


@pytest.mark.parametrize(
    "walker,targets",
    [
        (cg, GaitTargets(period=0.7, step_length=0.5)),
        (kw, GaitTargets(period=0.6, step_length=0.4)),
    ],
    ids=["compass_gait", "kneed_walker"],
)
def test_on_flat_ground_the_inputs_pay_for_the_impacts(walker, targets):
    """Periodic and flat: the net work of the inputs equals the energy the impacts take."""
    gait = optimise_gait(walker, {"slope": 0.0}, targets)
    step = simulate_step(walker, gait.x0, gait.step_input(), gait.params, MEASURE)
    lost = sum(e.energy_lost for e in step.events)
    assert step.net_work == pytest.approx(lost, rel=1e-4)
    assert step.positive_work >= step.net_work > 0
    cot = cost_of_transport(walker, gait.params, step.positive_work, step.step_length)
    assert cot == pytest.approx(gait.cost_of_transport, rel=2e-3)  # two quadratures


def test_a_passive_step_does_no_work_and_measuring_changes_nothing():
    x0 = np.array([0.2, -0.4, -0.8, 2.1])
    plain = simulate_step(cg, x0)
    measured = simulate_step(cg, x0, options=MEASURE)
    assert measured.positive_work == 0.0 and measured.net_work == 0.0
    assert plain.positive_work is None
    np.testing.assert_array_equal(plain.x_post, measured.x_post)
