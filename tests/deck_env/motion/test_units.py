"""Unit factors and where they come from (:mod:`deck_env.motion._units`)."""

from __future__ import annotations

import math

import pytest

from deck_env.motion._units import _check_units_arg, _parse_unit, _resolve_units


def test_unit_aliases():
    assert _parse_unit("°", "roll") == 1.0
    assert _parse_unit("°/s", "roll.velocity") == 1.0
    assert _parse_unit("rad/sec", "roll.velocity") == 180.0 / math.pi
    assert _parse_unit("Feet", "heave") == 0.3048


def test_resolve_units_sources_and_conflicts():
    keys = ["time", "heave", "roll", "pitch"]
    factors, sources = _resolve_units(keys, {"angle": "rad"}, {"heave": "ft", "roll": "rad"})
    assert factors == {"time": 1.0, "heave": 0.3048, "roll": 180 / math.pi,
                       "pitch": 180 / math.pi}
    assert sources == {"time": "assumed", "heave": "header", "roll": "units", "pitch": "units"}
    with pytest.raises(ValueError, match=r"column 'R \[deg\]' \(roll\): .* 'deg' .* 'rad'"):
        _resolve_units(keys, "rad", {"roll": "deg"}, {"roll": "R [deg]"})
    # equal factors in other spellings agree
    assert _resolve_units(["roll"], {"roll": "degrees"}, {"roll": "deg"})[1] == {"roll": "units"}


@pytest.mark.parametrize(
    "units, msg",
    [("parsec", "unknown unit 'parsec'"), ({"heave": "deg"}, "unknown unit 'deg'"),
     ({"angle": "m"}, "unknown unit 'm'"), ({"rudder": "deg"}, "units given for 'rudder'"),
     ({"heave": "ft", "HEAVE": "m"}, "given twice"), (3, "string or a mapping"),
     ({"angle": 5}, "must be a string")],
)
def test_check_units_arg(units, msg):
    with pytest.raises(ValueError, match=msg):
        _check_units_arg(units)
