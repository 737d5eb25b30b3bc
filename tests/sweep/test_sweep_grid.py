"""Points of a sweep: value lists and ranges, grids, variations and Monte Carlo draws."""

from __future__ import annotations

import numpy as np
import pytest

from ilc.errors import InputError
from ilc.sweep import grid_points, monte_carlo_points, parse_values, parse_variation


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1,2,3", [1.0, 2.0, 3.0]),
        (" 0.5 , -1e-3 ", [0.5, -0.001]),
        ("7", [7.0]),
        ("0:1:5", [0.0, 0.25, 0.5, 0.75, 1.0]),
        ("1:-1:3", [1.0, 0.0, -1.0]),
        ("2:2:1", [2.0]),
        ("0:1:1", [0.0]),
    ],
)
def test_values_parse_lists_and_inclusive_ranges(text, expected):
    values = parse_values(text, "kp")
    assert values == expected
    assert all(type(v) is float for v in values)


def test_a_range_is_numpy_linspace():
    assert parse_values("0.1:2.3:7", "kd") == np.linspace(0.1, 2.3, 7).tolist()


@pytest.mark.parametrize(
    "text",
    ["", "  ", "1,,2", "1,", "a,b", "nan", "inf,1", "1,-inf", "0:1", "0:1:2:3", "0:1:0",
     "0:1:-2", "0:1:x", "0:1:2.5", "0:nan:3", "x:1:3", "1:1:3", "1,2,1", "0:1:99999999"],
)  # fmt: skip
def test_bad_values_are_refused_in_one_line_naming_the_axis(text):
    with pytest.raises(InputError) as info:
        parse_values(text, "kp_scale")
    message = str(info.value)
    assert message.startswith("kp_scale") and "\n" not in message


def test_values_must_be_text():
    with pytest.raises(InputError, match="kp"):
        parse_values(None, "kp")


def test_the_grid_is_the_product_with_the_last_axis_fastest():
    points = grid_points({"b": [1.0, 2.0], "a": [10.0, 20.0, 30.0]})
    assert points == [
        {"b": 1.0, "a": 10.0},
        {"b": 1.0, "a": 20.0},
        {"b": 1.0, "a": 30.0},
        {"b": 2.0, "a": 10.0},
        {"b": 2.0, "a": 20.0},
        {"b": 2.0, "a": 30.0},
    ]
    assert [list(p) for p in points] == [["b", "a"]] * 6  # the axes' order, not sorted


def test_grids_without_axes_or_values_or_too_large_are_refused():
    with pytest.raises(InputError, match="at least one axis"):
        grid_points({})
    with pytest.raises(InputError, match="kd"):
        grid_points({"kp": [1.0], "kd": []})
    with pytest.raises(InputError, match="limit"):
        grid_points({"a": list(range(1001)), "b": list(range(1000))})


NOMINAL = {"m_h": 10.0, "m": 5.0, "slope": -0.05}


def test_variations_in_percent_and_absolute():
    assert parse_variation("m_h=-20%:+20%", NOMINAL) == ("m_h", 8.0, 12.0)
    assert parse_variation(" m = 4 : 6.5 ", NOMINAL) == ("m", 4.0, 6.5)
    assert parse_variation("m_h=-50%:0%", NOMINAL) == ("m_h", 5.0, 10.0)
    name, low, high = parse_variation("slope=-10%:+10%", NOMINAL)  # a negative nominal
    assert name == "slope" and low == pytest.approx(-0.055) and high == pytest.approx(-0.045)


def test_an_unknown_parameter_is_refused_listing_the_known_ones():
    with pytest.raises(InputError) as info:
        parse_variation("mh=-20%:20%", NOMINAL)
    assert "'mh'" in str(info.value) and "m, m_h, slope" in str(info.value)


@pytest.mark.parametrize(
    "text", ["m_h", "m_h=", "m_h=1", "m_h=1:2:3", "m_h=a:2", "m_h=3:2", "m_h=nan:2", "m_h=-x%:2%"]
)
def test_malformed_variations_are_refused_in_one_line(text):
    with pytest.raises(InputError) as info:
        parse_variation(text, NOMINAL)
    assert "\n" not in str(info.value)


VARIATIONS = [("m_h", 8.0, 12.0), ("m", 4.0, 6.0)]


def test_monte_carlo_is_reproducible_and_within_bounds():
    points = monte_carlo_points(VARIATIONS, 50, seed=3)
    assert points == monte_carlo_points(VARIATIONS, 50, seed=3)
    assert points != monte_carlo_points(VARIATIONS, 50, seed=4)
    assert all(list(p) == ["m_h", "m"] for p in points)
    assert all(8.0 <= p["m_h"] <= 12.0 and 4.0 <= p["m"] <= 6.0 for p in points)
    assert all(type(v) is float for p in points for v in p.values())
    draws = np.random.default_rng(3).uniform([8.0, 4.0], [12.0, 6.0], size=(50, 2))
    assert [[p["m_h"], p["m"]] for p in points] == draws.tolist()
    assert monte_carlo_points(VARIATIONS, 80, seed=3)[:50] == points  # a longer study extends


@pytest.mark.parametrize(
    "variations, n, seed",
    [
        ([], 5, 0),
        (VARIATIONS, 0, 0),
        (VARIATIONS, 2.0, 0),
        (VARIATIONS, True, 0),
        (VARIATIONS, 5, -1),
        (VARIATIONS, 5, 1.5),
        ([("m", 1.0, 2.0), ("m", 1.0, 3.0)], 5, 0),
        ([("m", 2.0, 1.0)], 5, 0),
        ([("m", 1.0, float("inf"))], 5, 0),
    ],
)
def test_bad_monte_carlo_requests_are_refused(variations, n, seed):
    with pytest.raises(InputError):
        monte_carlo_points(variations, n, seed)
