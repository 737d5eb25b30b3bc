"""The shared argument checks, and their use where a bad value once went unchecked."""

import numpy as np
import pytest

import generated
from ilc.core import validation
from ilc.errors import InputError
from ilc.learn.runs import ModelPlant


@pytest.mark.parametrize("value", [0, -1.0, float("nan"), float("inf"), "1", True, None, [1.0]])
def test_positive_finite_refuses_what_is_not_a_positive_number(value):
    with pytest.raises(InputError, match="ts must be a positive number"):
        validation.positive_finite(value, "ts")


@pytest.mark.parametrize("value", [0, -2, 2.0, True, "3"])
def test_positive_int_refuses_non_integers_and_zero(value):
    with pytest.raises(InputError, match="n must be a positive integer"):
        validation.positive_int(value, "n")


def test_accepted_values_come_back_converted():
    assert validation.positive_finite(np.float32(0.5), "x") == 0.5
    assert validation.positive_int(np.int64(3), "n") == 3
    assert validation.nonnegative_int(0, "k") == 0
    with pytest.raises(InputError, match="k must be a non-negative integer"):
        validation.nonnegative_int(-1, "k")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(ts=0.0), "ModelPlant.ts must be a positive number"),
        (dict(ts=0.05, substeps=0), "ModelPlant.substeps must be a positive integer"),
    ],
)
def test_model_plant_checks_its_sample_time_and_substeps(kwargs, message):
    with pytest.raises(InputError, match=message):
        ModelPlant(generated.pendulum, **kwargs)
