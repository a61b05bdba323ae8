"""Header names, header units and the delimiter/decimal sniffing of
:mod:`deck_env.motion._text_table` (the loader tests in ``test_io.py`` go through files)."""

from __future__ import annotations

import pytest

from deck_env.motion._text_table import (
    WHITESPACE,
    _auto_columns,
    _column_unit,
    _is_number,
    _name_key,
    _odd_first_line,
    _odd_hint,
    _says_radians,
    _sniff,
    _split_unit,
)


@pytest.mark.parametrize(
    "name, key",
    [("Heave", "heave"), ("  ROLL ", "roll"), ("t", "time"), ("Time", "time"),
     ("pitch rate", "pitch.velocity"), ("Pitch  Rate", "pitch.velocity"),
     ("roll_velocity", "roll.velocity"), ("heave-acceleration", "heave.acceleration"),
     ("yaw.vel", "yaw.velocity"), ("surge_displacement", "surge"), ("Rolling", None),
     ("YawRate", None), ("rudder", None), ("heave_jerk", None), ("2", None)],
)
def test_name_key(name, key):
    assert _name_key(name) == key


@pytest.mark.parametrize(
    "header, parts",
    [("Heave [m]", ("Heave", "m", True)), ("Time (s)", ("Time", "s", True)),
     ("pitch rate (deg/s)", ("pitch rate", "deg/s", True)),
     ("roll_acceleration[deg/s^2]", ("roll_acceleration", "deg/s^2", True)),
     ("Heave [ ft ]", ("Heave", "ft", True)), ("heave_m", ("heave", "m", False)),
     ("roll_rad", ("roll", "rad", False)), ("Roll Deg", ("roll", "deg", False)),
     ("roll_rate_deg_s", ("roll_rate", "deg/s", False)),
     ("heave_vel_m_per_s", ("heave_vel", "m/s", False)), ("t_s", ("t", "s", False)),
     ("time_ms", ("time", "ms", False)), ("Rolling", None), ("roll", None),
     ("roll_rate", None)],
)
def test_split_unit(header, parts):
    assert _split_unit(header) == parts


@pytest.mark.parametrize(
    "header, key, out",
    [("Heave [ft]", "heave", ("ft", None)), ("z_ft", "heave", ("ft", None)),
     ("Heave_ms", "heave", (None, None)),  # a time unit after a length: part of the name
     ("Rolling (port up)", "roll", (None, "port up")), ("Heave []", "heave", (None, None)),
     ("Roll (°)", "roll", ("°", None)), ("rate (deg/sec)", "roll.velocity", ("deg/sec", None)),
     ("Rolling", "roll", (None, None))],
)
def test_column_unit(header, key, out):
    assert _column_unit(header, key) == out


def test_auto_columns():
    cols, ignored = _auto_columns(["Time (s)", "Heave [m]", "roll_rad", "Pitch rate (deg/s)",
                                   "pitch", "pitch_s", "Rudder", "heave_m_s"])
    assert cols == {"time": "Time (s)", "heave": "Heave [m]", "roll": "roll_rad",
                    "pitch.velocity": "Pitch rate (deg/s)", "pitch": "pitch"}
    assert ignored == ["pitch_s", "Rudder", "heave_m_s"]
    with pytest.raises(ValueError, match="'t' and 'time_s' both look like 'time'"):
        _auto_columns(["t", "time_s"])


@pytest.mark.parametrize(
    "line, delimiter, decimal, out",
    [("1,25;0,37\n", None, "auto", (";", ",")), ("1,25\t0,37\n", None, "auto", ("\t", ",")),
     ("1,25 0,37\n", None, "auto", (None, ",")), ("1,25|-0,5e-3\n", None, "auto", ("|", ",")),
     ("1.5,2.5\n", None, "auto", (",", ".")), ("1, 2\n", None, "auto", (",", ".")),
     ("0,5\n", None, "auto", (",", "?")), ("0;0\n", None, "auto", (";", None)),
     ("0 0.5\n", None, "auto", (None, ".")), ("1;2,5\n", ";", "auto", (";", ",")),
     ("1,2\n", ",", "auto", (",", ".")), ("1,25;0,37\n", None, ".", (",", ".")),
     ("1,25 0,37\n", None, ",", (None, ",")), ("0;1.250,5\n", None, "auto", (";", None)),
     ("Time (s);Heave (m)\n", None, "auto", (";", None))],
)
def test_sniff(line, delimiter, decimal, out):
    assert _sniff(line, delimiter, decimal) == out


def test_is_number_and_radian_words():
    assert _is_number("1,25") and _is_number(" -0,5e-3 ") and _is_number("1.5")
    assert not _is_number("1,2,3") and not _is_number("heave")
    assert _says_radians("RollRad") and _says_radians("phi_rad_filt")
    assert _says_radians("ROLL RADIANS")
    assert not _says_radians("RadarRoll") and not _says_radians("Rolling")


# ------------------------------------------------------------------ issue 25: odd first lines
@pytest.mark.parametrize(
    "fields, bad",
    [(["0", ""], 1), (["NA", "1.5", "2"], 0), (["0.1", "-", "3"], 1),
     (["\u22120.5", "2"], 0), (["0", "1 000"], 1), (["0x0", "4.5"], 0), (["0.0 s", "9"], 0),
     (["1", "2", "n/a"], 2), (["0.5", "s", "1.5"], 1), (["7", "null", "\u22121"], 1)],
)
def test_odd_first_line_is_data_with_a_bad_field(fields, bad):
    assert _odd_first_line(fields) == bad


@pytest.mark.parametrize(
    "fields",
    [["time", " heave [m]"], ["t", "Heave (ft)", "Roll [deg]"], ["0", "1", "2"],
     ["", "heave", "roll"], ["time", "1"], ["1st", "2nd"], ["NA", "-"], ["Time (s)", ""]],
)
def test_odd_first_line_leaves_headers_and_numbers(fields):
    assert _odd_first_line(fields) is None


@pytest.mark.parametrize(
    "raw, words",
    [("NA", "missing value"), ("", "missing value"), ("\u22123", "U+2212"),
     ("0x1f", "hexadecimal"), ("12 345", "thousands"), ("0.0 s", "unit"), ("4.2m", "unit"),
     ("heave", None)],
)
def test_odd_hint_says_why(raw, words):
    hint = _odd_hint(raw)
    assert (hint == "") if words is None else (words in hint), hint


@pytest.mark.parametrize(
    "line, decimal, out",
    [("0 \t1.5\t 2\n", "auto", (None, ".")), ("1,5\t 2,5  3\n", "auto", (None, ",")),
     ("0\t1\n", "auto", (None, None)), ("1,5 2\n", ",", (None, ",")),
     ("1 2\n", ".", (None, "."))],
)
def test_sniff_with_whitespace_said_outright(line, decimal, out):
    assert _sniff(line, WHITESPACE, decimal) == out
