"""The plant registry: the linear plants the models declare (``--plant NAME``), and ``siso``."""

from __future__ import annotations

import numpy as np
import pytest

import generated
from ilc.errors import InputError
from ilc.learn import plants
from ilc.learn.references import pd_tracking_reference, plant_reference
from ilc.learn.runs import Reference
from ilc.sim.linearised import zero_order_hold


def test_the_registry_lists_the_declared_plants_then_siso():
    declared = [
        generated.get(n).plant.name for n in generated.MODEL_NAMES if generated.get(n).plant
    ]
    assert plants.plant_names() == (*declared, "siso")
    assert "pendulum" in declared  # chapters 4-5's plant, a command line contract
    for name in declared:
        entry = plants.plant_entry(name)
        model = generated.get(entry.model)
        assert model.plant.name == name and entry.outputs == model.n_x
        assert entry.conventions == tuple((c.name, c.text) for c in model.plant.conventions)


def test_the_pendulum_plant_is_section_4_7s():
    model = generated.get("pendulum")
    a, b = model.linearize()
    ad, bd = zero_order_hold(a, np.array([[0.0], [1.0]]), 0.05)
    thesis = plants.declared("pendulum")
    assert thesis.name == "pendulum (thesis input)" and thesis.ts == 0.05
    np.testing.assert_array_equal(thesis.A, ad)
    np.testing.assert_array_equal(thesis.B, bd)
    np.testing.assert_array_equal(thesis.C, np.eye(2))
    physical = plants.declared("pendulum", "physical")
    np.testing.assert_array_equal(physical.B, zero_order_hold(a, b, 0.05)[1])
    assert physical.name == "pendulum (physical input)"
    entry = plants.plant_entry("pendulum")
    assert (entry.default_samples(False), entry.default_samples(True)) == (40, 20)
    assert entry.reference == "pd-tracking" and entry.gain_example == "0,0.5"


def test_a_declared_plant_is_importable_by_name():
    from ilc.learn.plants import pendulum

    np.testing.assert_array_equal(pendulum().A, plants.declared("pendulum").A)
    np.testing.assert_array_equal(pendulum("physical").B, plants.declared("pendulum", "physical").B)
    with pytest.raises(AttributeError):
        plants.no_such_plant  # noqa: B018
    with pytest.raises(InputError, match="convention must be 'thesis' or 'physical'"):
        pendulum("other")


def test_make_plant_names_what_it_offers():
    assert plants.make_plant("siso").name == "siso"
    lti = plants.make_plant("model:pendulum", sample_time=0.05)
    np.testing.assert_array_equal(lti.A, plants.declared("pendulum", "physical").A)
    with pytest.raises(InputError, match="needs --sample-time"):
        plants.make_plant("model:pendulum")
    with pytest.raises(InputError, match="unknown plant 'foo'; choose pendulum, siso or model:"):
        plants.make_plant("foo")
    with pytest.raises(InputError, match="unknown plant 'foo'; choose one of pendulum, siso"):
        plants.plant_entry("foo")
    with pytest.raises(InputError, match="not declared by a model"):
        plants.declared("siso")


def test_plant_references():
    siso = plants.siso()
    u = np.ones((5, 1))
    ref = plant_reference("step", siso, 5)
    expected = Reference(siso.simulate(np.zeros(1), u), u)
    np.testing.assert_array_equal(ref.x, expected.x)
    np.testing.assert_array_equal(ref.u, expected.u)
    pend = plants.declared("pendulum")
    np.testing.assert_array_equal(
        plant_reference("pd-tracking", pend, 7).u, pd_tracking_reference(pend, 7).u
    )
    with pytest.raises(InputError, match="unknown reference"):
        plant_reference("sine", siso, 5)


def test_the_jobs_take_samples_and_reference_from_the_registry():
    from ilc.cli.linear_ilc import ilc_problem

    assert ilc_problem("pendulum", "d", kd=[0, 0.5]).samples == 40
    assert ilc_problem("pendulum", "d", kd=[0, 0.5], cyclic=True).samples == 20
    assert ilc_problem("siso", "d", kd=[0.5], cyclic=True).samples == 20
    with pytest.raises(InputError, match="unknown plant"):
        ilc_problem("model:pendulum", "d", kd=[0, 0.5])
