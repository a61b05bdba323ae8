"""Loader hardening: headers, gaps, timestamp jitter, file lines, hostile files, memory.

Each test reproduces a failure of the loaders as they were before this file existed (a new
user's or an attacker's file that was mis-read, silently altered, or crashed with something
other than a ``ValueError`` naming the file and the problem).

Also here (the aspects marked `pinned` or `hardening`):

* Loader hardening: headers, gaps, timestamp jitter, file lines, hostile files, memory. Each test
  reproduces a failure of the loaders as they were before this file existed (a new user's or an
  attacker's file that was mis-read, silently altered, or crashed with something other than a
  ``ValueError`` naming the file and the problem).
"""

from __future__ import annotations

import io
import json
import logging
import math
import os
import tracemalloc
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from deck_env.motion import (
    HAKUSAN_COLUMNS,
    MotionRecord,
    load_hakusan,
    load_motion,
    load_motion_segments,
    save_motion,
    synthesize,
)
from deck_env.motion import io as mio


@pytest.fixture(scope="module")
def rec():
    return synthesize("high", 1, duration=60.0, fs=10.0)


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_exact(tmp_path, rec, suffix):
    p = save_motion(rec, tmp_path / f"r{suffix}")
    back = load_motion(p)
    assert back.fingerprint() == rec.fingerprint()  # arrays bit-identical and same metadata
    assert back.metadata == rec.metadata
    assert back.dofs == rec.dofs
    assert back.fs == rec.fs
    assert sorted(os.listdir(tmp_path)) == [f"r{suffix}"]


def test_round_trip_keeps_derived_flags(tmp_path):
    t = np.arange(50) / 5.0
    r = MotionRecord(t, {"heave": np.sin(t), "roll": np.cos(t)}, velocity={"heave": np.cos(t)})
    for suffix in (".csv", ".npz"):
        back = load_motion(save_motion(r, tmp_path / f"d{suffix}"))
        assert back.derived == r.derived
        np.testing.assert_array_equal(back.acceleration("roll"), r.acceleration("roll"))


def test_csv_header_names_columns_and_units(tmp_path, rec):
    p = save_motion(rec, tmp_path / "r.csv")
    lines = p.read_text().splitlines()
    assert lines[0] == "# deck-landing motion record"
    assert lines[1].startswith("# {")
    cols = lines[2].split(",")
    assert cols[0] == "time[s]"
    assert "heave_displacement[m]" in cols
    assert "roll_velocity[deg/s]" in cols
    assert "pitch_acceleration[deg/s^2]" in cols
    assert len(cols) == 1 + 6 * 3


def test_npz_has_no_pickled_objects(tmp_path, rec):
    p = save_motion(rec, tmp_path / "r.npz")
    with np.load(p, allow_pickle=False) as z:
        assert z["metadata"].dtype.kind == "U"
        assert all(z[k].dtype != object for k in z.files)


def test_failed_save_leaves_no_partial_file(tmp_path, rec, monkeypatch):
    target = tmp_path / "out.csv"

    def broken_savetxt(fh, data, **kw):
        fh.write("0,1,2\n")  # half-written
        raise OSError("disk full")

    monkeypatch.setattr(mio.np, "savetxt", broken_savetxt)
    with pytest.raises(OSError, match="disk full"):
        save_motion(rec, target)
    assert os.listdir(tmp_path) == []


def test_failed_save_keeps_previous_file(tmp_path, rec, monkeypatch):
    target = save_motion(rec, tmp_path / "out.npz")
    before = target.read_bytes()

    def broken_savez(fh, **arrays):
        fh.write(b"PK partial")
        raise RuntimeError("interrupted")

    monkeypatch.setattr(mio.np, "savez", broken_savez)
    with pytest.raises(RuntimeError):
        save_motion(rec, target)
    assert os.listdir(tmp_path) == ["out.npz"]
    assert target.read_bytes() == before


def test_save_bad_format(tmp_path, rec):
    with pytest.raises(ValueError, match="format"):
        save_motion(rec, tmp_path / "r.json")


def test_hakusan(hakusan_path):
    HAKUSAN = hakusan_path
    r = load_motion(HAKUSAN, columns=HAKUSAN_COLUMNS, units="deg", fs=1.0)
    assert r.dofs == ("roll", "pitch")
    assert r.n_samples == 1000 and r.fs == 1.0
    assert r.time[-1] == 999.0
    raw = np.genfromtxt(HAKUSAN, delimiter=",", names=True)
    np.testing.assert_array_equal(r.displacement("roll"), raw["Rolling"])
    np.testing.assert_array_equal(r.displacement("pitch"), raw["Pitching"])
    h = load_hakusan(HAKUSAN)
    assert h.metadata.source == "hakusan"
    np.testing.assert_array_equal(h.displacement("pitch"), r.displacement("pitch"))
    assert "roll.velocity" in h.derived  # derived numerically (documented)
    with pytest.raises(ValueError, match="no time column"):
        load_motion(HAKUSAN, columns=HAKUSAN_COLUMNS)
    with pytest.raises(ValueError, match="no motion columns recognised"):
        load_motion(HAKUSAN)


def _scone_fixture(path: Path, n=200, fs=20.0, sep=";"):
    t = np.arange(n) / fs
    heave_ft = 1.5 * np.sin(0.7 * t)
    roll_rad = 0.03 * np.sin(0.6 * t + 0.2)
    roll_rate = 0.03 * 0.6 * np.cos(0.6 * t + 0.2)
    pitch_rad = 0.01 * np.cos(0.8 * t)
    lines = [sep.join(["Time_s", "HeaveFt", "RollRad", "RollRateRadS", "PitchRad", "Unused"])]
    for i in range(n):
        vals = (t[i], heave_ft[i], roll_rad[i], roll_rate[i], pitch_rad[i], 7.0)
        lines.append(sep.join(f"{v:.17g}" for v in vals))
    path.write_text("\n".join(lines) + "\n")
    return t, heave_ft, roll_rad, roll_rate, pitch_rad


SCONE_MAP = {
    "time": "Time_s",
    "heave": "HeaveFt",
    "roll": "RollRad",
    "roll.velocity": "RollRateRadS",
    "pitch": "PitchRad",
}


def test_scone_style_column_map_and_units(tmp_path):
    p = tmp_path / "scone_like.txt"
    t, h, r, rr, pr = _scone_fixture(p)
    rec = load_motion(p, columns=SCONE_MAP, units={"length": "ft", "angle": "rad"})
    np.testing.assert_allclose(rec.time, t)
    np.testing.assert_allclose(rec.displacement("heave"), h * 0.3048, rtol=1e-15)
    np.testing.assert_allclose(rec.displacement("roll"), np.degrees(r), rtol=1e-14)
    np.testing.assert_allclose(rec.velocity("roll"), np.degrees(rr), rtol=1e-14)
    np.testing.assert_allclose(rec.displacement("pitch"), np.degrees(pr), rtol=1e-14)
    assert rec.fs == pytest.approx(20.0)
    assert rec.metadata.extra["columns"]["heave"] == "HeaveFt"
    # per-column units, derivative spellings, and one string for everything
    rec2 = load_motion(
        p, columns=SCONE_MAP,
        units={"heave": "ft", "roll": "rad", "roll.velocity": "rad/s", "pitch": "radians"},
    )
    np.testing.assert_array_equal(rec2.displacement("roll"), rec.displacement("roll"))
    np.testing.assert_array_equal(rec2.velocity("roll"), rec.velocity("roll"))
    rec3 = load_motion(p, columns={"time": "Time_s", "heave": "HeaveFt"}, units="ft")
    np.testing.assert_array_equal(rec3.displacement("heave"), rec.displacement("heave"))
    # column indices work too
    rec4 = load_motion(p, columns={"time": 0, "roll": 2}, units="rad", delimiter=";")
    np.testing.assert_array_equal(rec4.displacement("roll"), rec.displacement("roll"))


def test_ft_to_m_and_rad_to_deg_values(tmp_path):
    p = tmp_path / "u.csv"
    p.write_text("t,z,phi\n0,1,3.141592653589793\n0.5,10,1\n1.0,-2,0\n")
    r = load_motion(p, columns={"time": "t", "heave": "z", "roll": "phi"},
                    units={"heave": "ft", "roll": "rad"})
    np.testing.assert_allclose(r.displacement("heave"), [0.3048, 3.048, -0.6096])
    np.testing.assert_allclose(r.displacement("roll"), [180.0, 180.0 / math.pi, 0.0])
    r = load_motion(p, columns={"time": "t", "heave": "z"}, units={"time": "ms"})
    np.testing.assert_allclose(r.time, [0.0, 0.0005, 0.001])


def test_auto_detected_headers(tmp_path):
    p = tmp_path / "auto.tsv"
    p.write_text("time\tHeave\troll_displacement[rad]\n0\t1\t0.5\n1\t2\t0.25\n2\t3\t0\n")
    r = load_motion(p)
    np.testing.assert_array_equal(r.displacement("heave"), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(r.displacement("roll"), np.degrees([0.5, 0.25, 0.0]))
    w = tmp_path / "ws.txt"
    w.write_text("# a comment\nt heave pitch\n0 1 2\n1 2 3\n")
    r = load_motion(w)
    assert r.dofs == ("heave", "pitch")
    # a header with one numeric name (a sensor channel "2") is still a header: only a line of
    # numbers is data
    n = tmp_path / "num.csv"
    n.write_text("time,heave,2\n0,1,7\n1,2,8\n2,3,9\n")
    r = load_motion(n, columns={"time": "time", "heave": "heave"})
    np.testing.assert_array_equal(r.time, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(r.displacement("heave"), [1.0, 2.0, 3.0])


def test_resample_irregular(tmp_path):
    p = tmp_path / "irr.csv"
    t = np.array([0.0, 1.0, 2.1, 3.0, 4.0, 5.0])
    p.write_text("t,heave\n" + "".join(f"{float(a)!r},{float(2 * a)!r}\n" for a in t))
    with pytest.raises(ValueError, match="irregular"):
        load_motion(p, columns={"time": "t", "heave": "heave"})
    r = load_motion(p, columns={"time": "t", "heave": "heave"}, resample=True)
    np.testing.assert_allclose(r.time, np.arange(6.0))
    np.testing.assert_allclose(r.displacement("heave"), 2 * np.arange(6.0))
    assert r.metadata.extra["resampled"]["original_samples"] == 6


def _write(tmp_path, text, name="bad.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


COLS = {"time": "t", "heave": "z"}


@pytest.mark.parametrize(
    "text, kw, msg",
    [
        ("t,z\n0,1\n1,nan\n2,3\n", {}, "NaN or inf"),
        ("t,z\n0,1\n1,inf\n2,3\n", {}, "NaN or inf"),
        ("t,z\n0,1\n1,\n2,3\n", {}, "non-numeric or missing"),
        ("t,z\n0,1\n2,2\n1,3\n", {}, "not strictly increasing"),
        ("t,z\n0,1\n1,2\n1,3\n", {}, "not strictly increasing"),
        ("t,z\n0,1\n1,2\n3,3\n4,4\n", {}, "irregular"),
        ("t,z\n0,1\n", {}, "fewer than two samples"),
        ("t,z\n", {}, "fewer than two samples"),
        ("t,z\n0,1\n1,2,5\n", {}, "mismatched lengths"),
        ("t,z\n0,1\n1\n", {}, "mismatched lengths"),
        ("t,z\n0,1\n1,2\n", {"columns": {"time": "t", "heave": "Z"}}, "unknown column name 'Z'"),
        ("t,z\n0,1\n1,2\n", {"columns": {"time": "t", "heaves": "z"}}, "unknown column-map key"),
        ("t,z\n0,1\n1,2\n", {"columns": {"time": "t", "heave.jerk": "z"}}, "unknown quantity"),
        ("t,z\n0,1\n1,2\n", {"units": {"heave": "furlong"}}, "unknown unit 'furlong'"),
        ("t,z\n0,1\n1,2\n", {"units": "parsec"}, "unknown unit 'parsec'"),
        ("t,z\n0,1\n1,2\n", {"units": {"heave": "deg"}}, "unknown unit 'deg'"),
        ("t,z\n0,1\n1,2\n", {"units": {"heave": "m/s"}}, "velocity unit"),
        ("t,z\n0,1\n1,2\n", {"units": {"rudder": "deg"}}, "units given for 'rudder'"),
        ("t,z\n0,1\n1,2\n", {"fs": 2.0}, "fs only for a file without a time column"),
        ("z\n1\n2\n", {"columns": {"heave": "z"}, "fs": -1.0},
         r"\.csv: fs must be a finite sample rate in Hz > 0"),
        ("t,z\n0,1\n1,2\n", {"columns": {"time": "t"}}, "names no DOF"),
    ],
)
def test_bad_input_raises_valueerror(tmp_path, text, kw, msg):
    p = _write(tmp_path, text)
    kw = {"columns": COLS, **kw}
    with pytest.raises(ValueError, match=msg):
        load_motion(p, **kw)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_motion(tmp_path / "nope.csv")
    with pytest.raises(FileNotFoundError):
        load_motion(tmp_path / "nope.npz")


def test_corrupt_npz_and_foreign_npz(tmp_path):
    p = tmp_path / "x.npz"
    p.write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="NPZ"):
        load_motion(p)
    q = tmp_path / "y.npz"
    np.savez(q, a=np.arange(3))
    with pytest.raises(ValueError, match="metadata"):
        load_motion(q)
    o = tmp_path / "obj.npz"
    np.savez(o, time=np.arange(3.0), metadata=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError):
        load_motion(o)


def test_metadata_override(tmp_path, rec):
    p = save_motion(rec, tmp_path / "r.npz")
    r = load_motion(p, metadata={"condition": "custom", "note": "hello"})
    assert r.metadata.condition == "custom"
    assert r.metadata.extra["note"] == "hello"
    assert r.metadata.hull == "ddg51"


# ------------------------------------------------------------------ property-based
_settings = settings(max_examples=40, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture])


@st.composite
def _valid_series(draw):
    n = draw(st.integers(min_value=2, max_value=60))
    fs = draw(st.sampled_from([0.5, 1.0, 2.0, 10.0, 20.0, 50.0]))
    t0 = draw(st.floats(min_value=-1e3, max_value=1e3, allow_nan=False))
    vals = draw(
        st.lists(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, width=64),
                 min_size=n, max_size=n)
    )
    return t0 + np.arange(n) / fs, np.array(vals)


def _csv(path, t, z):
    rows = (f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, z, strict=True))
    path.write_text("t,z\n" + "".join(rows))


@_settings
@given(data=_valid_series())
def test_property_valid_data_round_trips(tmp_path, data):
    t, z = data
    p = tmp_path / "v.csv"
    _csv(p, t, z)
    r = load_motion(p, columns=COLS)
    np.testing.assert_array_equal(r.time, t)
    np.testing.assert_array_equal(r.displacement("heave"), z)
    for suffix in (".csv", ".npz"):
        back = load_motion(save_motion(r, tmp_path / f"o{suffix}"))
        assert back.fingerprint() == r.fingerprint()


@_settings
@given(data=_valid_series(), where=st.integers(min_value=0), back=st.floats(0.0, 5.0))
def test_property_non_monotonic_time_rejected(tmp_path, data, where, back):
    t, z = data
    i = 1 + where % (len(t) - 1)
    t = t.copy()
    t[i] = t[i - 1] - back  # step backwards (or repeat when back == 0)
    p = tmp_path / "m.csv"
    _csv(p, t, z)
    with pytest.raises(ValueError, match="not strictly increasing"):
        load_motion(p, columns=COLS)
    with pytest.raises(ValueError, match="not strictly increasing"):
        load_motion(p, columns=COLS, resample=True)


@_settings
@given(data=_valid_series(), where=st.integers(min_value=0),
       bad=st.sampled_from(["nan", "inf", "-inf", "NaN"]), in_time=st.booleans())
def test_property_nan_or_inf_rejected(tmp_path, data, where, bad, in_time):
    t, z = data
    i = where % len(t)
    rows = [[repr(float(a)), repr(float(b))] for a, b in zip(t, z, strict=True)]
    rows[i][0 if in_time else 1] = bad
    p = tmp_path / "n.csv"
    p.write_text("t,z\n" + "".join(",".join(r) + "\n" for r in rows))
    with pytest.raises(ValueError, match="NaN or inf") as exc:
        load_motion(p, columns=COLS)
    assert f"line {i + 2}" in str(exc.value)  # 1-based file line; the header is line 1
    assert ("'t'" if in_time else "'z'") in str(exc.value)


@_settings
@given(data=_valid_series(), jitter=st.floats(0.05, 0.45), where=st.integers(min_value=0))
def test_property_irregular_rejected_unless_resampled(tmp_path, data, jitter, where):
    t, z = data
    if len(t) < 3:
        t = np.append(t, 2 * t[-1] - t[-2])
        z = np.append(z, 0.0)
    dt = t[1] - t[0]
    i = 1 + where % (len(t) - 2)
    t = t.copy()
    t[i] += jitter * dt
    p = tmp_path / "j.csv"
    _csv(p, t, z)
    with pytest.raises(ValueError, match="irregular"):
        load_motion(p, columns=COLS)
    r = load_motion(p, columns=COLS, resample=True)
    assert "resampled" in r.metadata.extra
    assert np.all(np.isfinite(r.displacement("heave")))


def test_own_format_rejects_column_map_units_fs(tmp_path, rec):
    p = save_motion(rec, tmp_path / "r.csv")
    with pytest.raises(ValueError, match="without a column map"):
        load_motion(p, columns={"heave": "heave_displacement[m]"})
    with pytest.raises(ValueError, match="do not pass units or fs"):
        load_motion(p, units="ft")
    q = save_motion(rec, tmp_path / "r.npz")
    with pytest.raises(ValueError, match="no column map"):
        load_motion(q, fs=20.0)


# --- hardening: from test_io_hardening.py ----------


def _hardening_write(tmp_path, text, name="f.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _rows(t, *cols, sep=",", fmt="{!r}"):
    return "".join(sep.join(fmt.format(float(v)) for v in vals) + "\n"
                   for vals in zip(t, *cols, strict=True))


@pytest.mark.hardening
# ------------------------------------------------------------------ 3. headers
def test_headerless_file_keeps_its_first_sample(tmp_path):
    t = np.arange(5) * 0.5
    p = _hardening_write(tmp_path, _rows(t, 10 + t))
    r = load_motion(p, columns={"time": 0, "heave": 1})
    assert r.n_samples == 5  # the first line is data, not a header
    np.testing.assert_array_equal(r.displacement("heave"), 10 + t)
    r2 = load_motion(p, columns={"time": 0, "heave": 1}, header=None)
    assert r2.fingerprint() == r.fingerprint()


@pytest.mark.hardening
def test_numeric_header_is_refused_when_header_is_forced(tmp_path):
    p = _hardening_write(tmp_path, "0,1\n1,2\n2,3\n")
    with pytest.raises(ValueError, match=r"line 1 .*all numbers") as exc:
        load_motion(p, columns={"time": 0, "heave": 1}, header=True)
    assert "header=None" in str(exc.value)


@pytest.mark.hardening
def test_headerless_file_without_column_map_says_how(tmp_path):
    p = _hardening_write(tmp_path, "0 1\n1 2\n2 3\n")
    with pytest.raises(ValueError, match="no header") as exc:
        load_motion(p)
    assert "column indices" in str(exc.value) and "names=" in str(exc.value)
    with pytest.raises(ValueError, match="no header"):
        load_motion(p, columns={"time": "t", "heave": "z"})


SIM = (
    "Simulation output: run 3, Hs = 4.0 m, heading 180 deg, seed 7\n"
    "  0.00   0.1000   0.5000  -1.2500   0.3000\n"
    "  0.10   0.1100   0.5100  -1.2000   0.3100\n"
    "  0.20   0.1200   0.5200  -1.1500   0.3200\n"
    "  0.30   0.1300   0.5300  -1.1000   0.3300\n"
)


@pytest.mark.hardening
def test_free_text_header_simulation_output(tmp_path):
    p = _hardening_write(tmp_path, SIM, "sim.out")
    r = load_motion(p, skip_rows=1, header=None, columns={"time": 0, "heave": 2, "roll": 3})
    np.testing.assert_allclose(r.time, [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(r.displacement("heave"), [0.5, 0.51, 0.52, 0.53])
    np.testing.assert_array_equal(r.displacement("roll"), [-1.25, -1.2, -1.15, -1.1])
    with pytest.warns(mio.MotionFileWarning, match=r"names=.*\['x'\]"):  # "x" is not loaded
        r2 = load_motion(p, skip_rows=1, names=["time", "surge", "heave", "roll", "x"])
    assert r2.dofs == ("surge", "heave", "roll")
    np.testing.assert_array_equal(r2.displacement("heave"), r.displacement("heave"))
    # without the arguments: an error that says what to pass
    with pytest.raises(ValueError, match="mismatched lengths") as exc:
        load_motion(p, columns={"time": 0, "heave": 2})
    assert "skip_rows=1" in str(exc.value) and "header=None" in str(exc.value)


@pytest.mark.hardening
def test_names_replace_a_header_and_are_checked(tmp_path):
    p = _hardening_write(tmp_path, "a,b\n0,1\n1,2\n2,3\n")
    r = load_motion(p, names=["time", "heave"])
    assert r.n_samples == 3
    with pytest.raises(ValueError, match="names"):
        load_motion(p, names=["time", "heave", "roll"])
    with pytest.raises(ValueError, match="duplicate"):
        load_motion(p, names=["time", "time"])


@pytest.mark.hardening
def test_skip_rows_lines_count_in_messages(tmp_path):
    p = _hardening_write(tmp_path, "junk line\nmore junk\nt,z\n0,1\n1,oops\n2,3\n")
    with pytest.raises(ValueError, match="line 5"):
        load_motion(p, skip_rows=2, columns={"time": "t", "heave": "z"})
    with pytest.raises(ValueError, match="skip_rows"):
        load_motion(p, skip_rows=-1, columns={"time": "t", "heave": "z"})


# ------------------------------------------------------------------ 4. gaps and restarts
def _gap_file(tmp_path, gap_s, fs=10.0):
    """50 samples at ``fs``, an interval of ``gap_s`` seconds, 50 more."""
    t = np.concatenate([np.arange(50) / fs, 4.9 + gap_s + np.arange(50) / fs])
    z = np.sin(t)
    return _hardening_write(tmp_path, "t,z\n" + _rows(t, z)), t


@pytest.mark.hardening
def test_resample_refuses_long_gap_naming_time_and_line(tmp_path):
    p, t = _gap_file(tmp_path, 3600.0)
    with pytest.raises(ValueError, match="gap") as exc:
        load_motion(p, columns={"time": "t", "heave": "z"}, resample=True)
    msg = str(exc.value)
    assert "line 52" in msg  # header is line 1; sample index 50 (after the gap) is line 52
    assert "4.9" in msg and "3600" in msg
    assert "load_motion_segments" in msg


@pytest.mark.hardening
def test_gap_bound_default_and_argument(tmp_path):
    assert mio.MAX_GAP_PERIODS == 3
    cols = {"time": "t", "heave": "z"}
    p, _ = _gap_file(tmp_path, 0.35)  # 3.5 periods: refused by default
    with pytest.raises(ValueError, match="gap"):
        load_motion(p, columns=cols, resample=True)
    r = load_motion(p, columns=cols, resample=True, max_gap_s=0.5)
    assert r.fs == 10.0 and r.metadata.extra["resampled"]["max_gap_s"] == 0.5
    p2, _ = _gap_file(tmp_path, 0.25)  # 2.5 periods: bridged by default
    assert load_motion(p2, columns=cols, resample=True).n_samples == 100 + 1
    with pytest.raises(ValueError, match="max_gap_s"):
        load_motion(p, columns=cols, resample=True, max_gap_s=-1.0)


@pytest.mark.hardening
def test_segments_split_at_gaps(tmp_path):
    p, t = _gap_file(tmp_path, 3600.0)
    segs = load_motion_segments(p, columns={"time": "t", "heave": "z"})
    assert [s.n_samples for s in segs] == [50, 50]
    np.testing.assert_array_equal(segs[1].time, t[50:])
    info = [s.metadata.extra["segment"] for s in segs]
    assert info[0]["first_line"] == 2 and info[0]["last_line"] == 51
    assert info[1]["first_line"] == 52 and info[1]["reason"] == "gap"


@pytest.mark.hardening
def test_concatenated_runs_restarting_at_zero(tmp_path):
    t = np.concatenate([np.arange(30) / 10.0, np.arange(40) / 10.0])
    p = _hardening_write(tmp_path, "t,z\n" + _rows(t, np.cos(t)))
    cols = {"time": "t", "heave": "z"}
    for kw in ({}, {"resample": True}):
        with pytest.raises(ValueError, match="not strictly increasing") as exc:
            load_motion(p, columns=cols, **kw)
        msg = str(exc.value)
        assert "line 32" in msg and "backwards" in msg and "load_motion_segments" in msg
    segs = load_motion_segments(p, columns=cols)
    assert [s.n_samples for s in segs] == [30, 40]
    assert segs[1].metadata.extra["segment"]["reason"] == "time restart"
    np.testing.assert_array_equal(segs[1].displacement("heave"), np.cos(t[30:]))


@pytest.mark.hardening
def test_segments_refuse_single_sample_segment(tmp_path):
    t = np.array([0.0, 0.1, 0.2, 100.0, 200.0, 200.1])
    p = _hardening_write(tmp_path, "t,z\n" + _rows(t, t))
    with pytest.raises(ValueError, match="line 5"):
        load_motion_segments(p, columns={"time": "t", "heave": "z"})


@pytest.mark.hardening
# ------------------------------------------------------------------ 5. timestamp jitter
@pytest.mark.parametrize("decimals", [3, 6])
def test_epoch_timestamps_at_10hz_load_at_10hz(tmp_path, caplog, decimals):
    n = 600
    t = 1.7e9 + np.arange(n) * 0.1
    z = np.sin(0.3 * np.arange(n))
    body = "".join(f"{a:.{decimals}f},{float(b)!r}\n" for a, b in zip(t, z, strict=True))
    p = _hardening_write(tmp_path, "t,z\n" + body)
    with caplog.at_level(logging.INFO, logger="deck_env.motion.io"):
        r = load_motion(p, columns={"time": "t", "heave": "z"})
    assert r.fs == 10.0
    assert r.n_samples == n
    np.testing.assert_array_equal(r.displacement("heave"), z)  # values untouched
    np.testing.assert_allclose(r.time, t, rtol=0, atol=1e-5)
    grid = r.metadata.extra["time_grid"]
    assert grid["nominal_fs"] == 10.0 and grid["action"] == "snapped"
    assert grid["max_jitter_s"] < 1e-5
    assert "10 Hz" in caplog.text


@pytest.mark.hardening
def test_resample_uses_the_nominal_rate(tmp_path):
    rng = np.random.default_rng(3)
    k = np.arange(400)
    t = 1.7e9 + k * 0.1 + rng.uniform(-0.02, 0.02, k.size)  # 20 % jitter: real irregularity
    body = "".join(f"{a:.3f},{float(b)!r}\n" for a, b in zip(t, k, strict=True))
    p = _hardening_write(tmp_path, "t,z\n" + body)
    with pytest.raises(ValueError, match="irregular"):
        load_motion(p, columns={"time": "t", "heave": "z"})
    r = load_motion(p, columns={"time": "t", "heave": "z"}, resample=True)
    assert r.fs == 10.0  # not 1 / median step (10.0000095 Hz)
    assert r.metadata.extra["time_grid"]["nominal_fs"] == 10.0
    assert r.metadata.extra["time_grid"]["action"] == "resampled"


@pytest.mark.hardening
def test_jitter_bound_is_a_fraction_of_the_step(tmp_path):
    assert mio.TIME_JITTER_FRACTION == 0.02
    t = np.arange(100) / 20.0
    ok = t.copy()
    ok[10] += 0.015 / 20.0   # 1.5 % of the step: accepted, snapped
    bad = t.copy()
    bad[10] += 0.03 / 20.0   # 3 %: irregular
    cols = {"time": "t", "heave": "z"}
    r = load_motion(_hardening_write(tmp_path, "t,z\n" + _rows(ok, t), "ok.csv"), columns=cols)
    assert r.fs == 20.0 and r.time[10] == pytest.approx(0.5, abs=1e-12)
    with pytest.raises(ValueError, match=r"irregular.*line 12"):
        load_motion(_hardening_write(tmp_path, "t,z\n" + _rows(bad, t), "bad.csv"), columns=cols)


@pytest.mark.hardening
def test_nominal_rate_of_ms_rounded_60hz(tmp_path):
    t = np.arange(300) / 60.0
    body = "".join(f"{a:.3f},{float(b)!r}\n" for a, b in zip(t, t, strict=True))
    r = load_motion(_hardening_write(tmp_path, "t,z\n" + body), columns={"time": "t", "heave": "z"},
                    resample=True)
    assert r.fs == 60.0


@pytest.mark.hardening
def test_exact_files_are_not_snapped(tmp_path):
    t = 0.3 + np.arange(50) / 7.3  # an odd rate, exactly uniform: kept bit for bit
    p = _hardening_write(tmp_path, "t,z\n" + _rows(t, t))
    r = load_motion(p, columns={"time": "t", "heave": "z"})
    np.testing.assert_array_equal(r.time, t)
    assert "time_grid" not in r.metadata.extra


@pytest.mark.hardening
# ------------------------------------------------------------------ 6. file lines
def test_errors_name_one_based_file_lines(tmp_path):
    cols = {"time": "t", "heave": "z"}
    # comment and blank lines count
    text = "# a comment\nt,z\n0,1\n\n# another\n1,nan\n2,3\n"
    with pytest.raises(ValueError, match=r"'z'.*line 6"):
        load_motion(_hardening_write(tmp_path, text), columns=cols)
    text = "t,z\n0,1\n1,2\n0.5,3\n3,4\n"
    with pytest.raises(ValueError, match=r"not strictly increasing.*line 4"):
        load_motion(_hardening_write(tmp_path, text), columns=cols)
    text = "t,z\n0,1\n1,2\n1,3\n3,4\n"
    with pytest.raises(ValueError, match=r"line 3 and line 4|lines 3 and 4"):
        load_motion(_hardening_write(tmp_path, text), columns=cols)
    text = "t,z\n0,1\n1,2\n2.5,3\n3,4\n4,5\n"
    with pytest.raises(ValueError, match=r"irregular.*line 4"):
        load_motion(_hardening_write(tmp_path, text), columns=cols)
    text = "t,z\n0,1\n1,2\n2,x\n"
    with pytest.raises(ValueError, match=r"'x' at line 4"):
        load_motion(_hardening_write(tmp_path, text), columns=cols)


# ------------------------------------------------------------------ 12. hostile files
@pytest.fixture
def hardening_rec():
    t = np.arange(40) / 10.0
    return MotionRecord(t, {"heave": np.sin(t), "roll": np.cos(t)},
                        metadata={"source": "test", "realization": 2})


def _npz_with(path, **arrays):
    np.savez(path, **arrays)
    return path


def _meta_json(**over):
    d = {"format": mio.FORMAT_NAME, "version": 1, "fs": 10.0, "derived": [],
         "metadata": {"source": "x"}}
    d.update(over)
    return np.array([json.dumps(d)])


@pytest.mark.hardening
def test_empty_truncated_and_renamed_npz(tmp_path, hardening_rec):
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match=r"empty\.npz.*empty"):
        load_motion(empty)
    good = save_motion(hardening_rec, tmp_path / "good.npz")
    data = good.read_bytes()
    for cut in (len(data) // 2, len(data) - 30, 40):
        bad = tmp_path / f"trunc{cut}.npz"
        bad.write_bytes(data[:cut])
        with pytest.raises(ValueError, match=rf"trunc{cut}\.npz"):
            load_motion(bad)
    npy = tmp_path / "arr.npz"
    with open(npy, "wb") as fh:
        np.save(fh, np.arange(5.0))
    with pytest.raises(ValueError, match=r"\.npy"):
        load_motion(npy)


@pytest.mark.hardening
def test_npz_corrupted_member_data(tmp_path, hardening_rec):
    good = save_motion(hardening_rec, tmp_path / "good.npz")
    data = bytearray(good.read_bytes())
    # flip bytes inside the first member's payload: CRC mismatch
    data[200] ^= 0xFF
    data[201] ^= 0xFF
    bad = tmp_path / "crc.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"crc\.npz"):
        load_motion(bad)


@pytest.mark.hardening
@pytest.mark.parametrize(
    "meta, msg",
    [
        (np.array([], dtype="<U5"), "one string"),
        (np.array([1.5]), "one string"),
        (np.array(["{not json"]), "not valid JSON"),
        (_meta_json(metadata=None), "'metadata'"),
        (np.array([json.dumps({"format": mio.FORMAT_NAME, "version": 1})]), "'metadata'"),
        (_meta_json(metadata=["a"]), "'metadata'"),
        (_meta_json(metadata={"realization": "three"}), "'realization'"),
        (_meta_json(metadata={"units": 5}), "'units'"),
        (_meta_json(metadata={"extra": [1]}), "'extra'"),
        (_meta_json(derived="heave.velocity"), "'derived'"),
        (_meta_json(derived=["rudder.velocity"]), "'derived'"),
        (_meta_json(version="two"), "version"),
    ],
)
def test_npz_malformed_metadata(tmp_path, meta, msg):
    p = _npz_with(tmp_path / "m.npz", time=np.arange(5) / 10.0,
                  heave_displacement=np.zeros(5), metadata=meta)
    with pytest.raises(ValueError, match=msg) as exc:
        load_motion(p)
    assert "m.npz" in str(exc.value)


@pytest.mark.hardening
def test_csv_malformed_metadata(tmp_path):
    text = f"{mio._CSV_MAGIC}\n# {{\"format\": \"{mio.FORMAT_NAME}\", \"version\": 1}}\n" \
           "time[s],heave_displacement[m]\n0,1\n0.1,2\n"
    with pytest.raises(ValueError, match=r"f\.csv.*'metadata'"):
        load_motion(_hardening_write(tmp_path, text))


@pytest.mark.hardening
def test_npz_bad_members(tmp_path):
    t = np.arange(5) / 10.0
    meta = _meta_json()
    cases = {
        "complex": dict(time=t, heave_displacement=np.zeros(5, complex), metadata=meta),
        "lengths": dict(time=t, heave_displacement=np.zeros(4), metadata=meta),
        "unknown": dict(time=t, rudder_displacement=np.zeros(5), metadata=meta),
        "strings": dict(time=t, heave_displacement=np.array(["a"] * 5), metadata=meta),
        "twod": dict(time=t, heave_displacement=np.zeros((5, 2)), metadata=meta),
    }
    msgs = {"complex": "complex", "lengths": "mismatched", "unknown": "rudder",
            "strings": "numeric", "twod": "one-dimensional"}
    for name, arrays in cases.items():
        p = _npz_with(tmp_path / f"{name}.npz", **arrays)
        with pytest.raises(ValueError, match=msgs[name]) as exc:
            load_motion(p)
        assert f"{name}.npz" in str(exc.value)


def _npy_header_only(shape, dtype="<f8"):
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": dtype, "fortran_order": False, "shape": shape})
    return buf.getvalue() + b"\0" * 64


@pytest.mark.hardening
def test_npz_declaring_a_huge_array_is_refused_before_loading(tmp_path):
    p = tmp_path / "bomb.npz"
    with zipfile.ZipFile(p, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("time.npy", _npy_header_only((2**40,)))
        zf.writestr("heave_displacement.npy", _npy_header_only((2**40,)))
        zf.writestr("metadata.npy", _npy_header_only((1,), "<U10"))
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=r"bomb\.npz.*elements"):
            load_motion(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20
    assert mio.MAX_NPZ_ELEMENTS == 2**28


@pytest.mark.hardening
def test_npz_object_array_refused_without_unpickling(tmp_path):
    p = tmp_path / "obj.npz"
    np.savez(p, time=np.arange(3.0), heave_displacement=np.zeros(3),
             metadata=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError, match=r"obj\.npz.*pickle"):
        load_motion(p)


@pytest.mark.hardening
def test_text_encodings(tmp_path):
    text = "t,z\n0,1\n1,2\n2,3\n"
    u16 = tmp_path / "u16.csv"
    u16.write_text(text, encoding="utf-16")
    with pytest.raises(ValueError, match=r"u16\.csv.*UTF-16"):
        load_motion(u16, columns={"time": "t", "heave": "z"})
    lat = tmp_path / "lat.csv"
    lat.write_bytes("t,z \xb0\n0,1\n1,2\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"lat\.csv.*line 1.*UTF-8"):
        load_motion(lat, columns={"time": 0, "heave": 1})
    lat2 = tmp_path / "lat2.csv"
    lat2.write_bytes("t,z\n0,1\n1,2\n2,3 \xb5\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"lat2\.csv.*line 4.*UTF-8"):
        load_motion(lat2, columns={"time": 0, "heave": 1})
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"t,z\n0,1\x00\x00\n")
    with pytest.raises(ValueError, match=r"bin\.csv.*NUL"):
        load_motion(binary, columns={"time": 0, "heave": 1})


@pytest.mark.hardening
def test_overflowing_derived_velocity_is_refused(tmp_path):
    p = _hardening_write(tmp_path, "t,z\n0,1e308\n0.1,-1e308\n0.2,1e308\n0.3,-1e308\n")
    with pytest.raises(ValueError, match=r"'z'.*not finite|not finite.*'z'") as exc:
        load_motion(p, columns={"time": "t", "heave": "z"})
    assert "velocity" in str(exc.value)
    with pytest.raises(ValueError, match="heave velocity"):
        MotionRecord([0, 0.1, 0.2], {"heave": [1e308, -1e308, 1e308]})
    q = _hardening_write(tmp_path, "t,phi\n0,1e307\n0.1,1e307\n0.2,1e307\n", "rad.csv")
    with pytest.raises(ValueError, match=r"'phi'.*unit conversion"):
        load_motion(q, columns={"time": "t", "roll": "phi"}, units="rad")


@pytest.mark.hardening
def test_two_dofs_from_one_column_refused(tmp_path):
    p = _hardening_write(tmp_path, "t,z\n0,1\n1,2\n2,3\n")
    with pytest.raises(ValueError, match=r"'z'.*both|both.*'z'"):
        load_motion(p, columns={"time": "t", "heave": "z", "pitch": "z"})
    with pytest.raises(ValueError, match="both"):
        load_motion(p, columns={"time": 0, "heave": 1, "roll": 1})
    with pytest.raises(ValueError, match="both"):
        load_motion(p, columns={"time": "t", "heave": "t"})


@pytest.mark.hardening
def test_complex_values_in_text_refused(tmp_path):
    p = _hardening_write(tmp_path, "t,z\n0,1+2j\n1,2\n2,3\n")
    with pytest.raises(ValueError, match=r"'1\+2j' at line 2"):
        load_motion(p, columns={"time": "t", "heave": "z"})


@pytest.mark.hardening
# ------------------------------------------------------------------ 13. memory
@pytest.mark.slow
def test_csv_parse_memory_is_a_small_multiple_of_the_file(tmp_path):
    n = 100_000
    t = np.arange(n) / 20.0
    rng = np.random.default_rng(0)
    cols = [t] + [rng.standard_normal(n) for _ in range(6)]
    p = tmp_path / "big.csv"
    with open(p, "w") as fh:
        fh.write("time,surge,sway,heave,roll,pitch,yaw\n")
        np.savetxt(fh, np.column_stack(cols), fmt="%.17g", delimiter=",")
    size = p.stat().st_size
    tracemalloc.start()
    try:
        r = load_motion(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert r.n_samples == n and r.dofs == ("surge", "sway", "heave", "roll", "pitch", "yaw")
    np.testing.assert_array_equal(r.displacement("yaw"), cols[6])
    # The record itself (time + 18 float64 arrays) is 1.1x this file; before the one-pass
    # parse the peak was 7.8x (every line a Python string, every field a Python float).
    assert peak < 3.0 * size, (peak / size)


@pytest.mark.hardening
def test_own_format_loads_as_one_segment(tmp_path, hardening_rec):
    for suffix in (".csv", ".npz"):
        p = save_motion(hardening_rec, tmp_path / f"r{suffix}")
        segs = load_motion_segments(p)
        assert len(segs) == 1 and segs[0].n_samples == hardening_rec.n_samples
        np.testing.assert_array_equal(segs[0].displacement("heave"),
                                      hardening_rec.displacement("heave"))


# ------------------------------------------------------------------ fuzzing: ValueError or a record
_fuzz = settings(max_examples=150, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.mark.hardening
@_fuzz
@given(text=st.text(alphabet="0123456789.,;-+e \t\n#nafitxz\"", max_size=120),
       header=st.sampled_from(["auto", True, None]), resample=st.booleans())
def test_fuzz_text_files_raise_only_valueerror(tmp_path, text, header, resample):
    p = tmp_path / "fuzz.csv"
    p.write_text("t,z\n" + text if header is not None else text)
    cols = {"time": 0, "heave": 1}
    for loader in (load_motion, load_motion_segments):
        try:
            out = loader(p, columns=cols, header=header, resample=resample)
        except ValueError:
            continue
        for r in out if isinstance(out, list) else [out]:
            assert r.n_samples >= 2 and np.all(np.isfinite(r.acceleration("heave")))


@pytest.fixture(scope="module")
def npz_bytes(tmp_path_factory):
    t = np.arange(20) / 10.0
    r = MotionRecord(t, {"heave": np.sin(t)}, metadata={"source": "fuzz"})
    return save_motion(r, tmp_path_factory.mktemp("npz") / "r.npz").read_bytes()


@pytest.mark.hardening
@_fuzz
@given(data=st.data())
def test_fuzz_npz_mutations_raise_only_valueerror(tmp_path, npz_bytes, data):
    b = bytearray(npz_bytes)
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(b) - 1))
        b[i] = data.draw(st.integers(0, 255))
    cut = data.draw(st.integers(0, len(b)))
    p = tmp_path / "fuzz.npz"
    p.write_bytes(bytes(b[:cut]))
    try:
        r = load_motion(p)
    except ValueError:
        return
    assert r.n_samples >= 2


# ------------------------------------------------------------------ users' files: header units,
# decimal commas, ignored columns, unit doubts, frames (issue part 4)
def _table(path: Path, header: str, cols, sep=",", comma=False) -> Path:
    """Write ``cols`` (equal-length arrays) under ``header``; ``comma`` writes decimal commas."""
    rows = []
    for vals in zip(*cols, strict=True):
        row = sep.join(repr(float(v)) for v in vals)
        rows.append(row.replace(".", ",") if comma else row)
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize(
    "header, sep",
    [
        ("Time (s), Heave [m], Roll (deg), Pitch rate (deg/s), Pitch [deg]", ","),
        ("time_s;heave_m;roll_deg;pitch_rate_deg_s;pitch_deg", ";"),
        ("TIME [s]\tHEAVE (M)\troll [Degrees]\tpitch velocity [deg/s]\tPitch", "\t"),
        ("t_s heave_m Roll[deg] pitch_rate_deg/s pitch", " "),
    ],
)
def test_header_units_in_every_form(tmp_path, header, sep):
    t = np.arange(20) * 0.5
    cols = [t, np.sin(t), 2 * np.cos(t), 0.3 * np.cos(0.3 * t), np.sin(0.3 * t)]
    r = load_motion(_table(tmp_path / "h.txt", header, cols, sep))
    assert r.dofs == ("heave", "roll", "pitch")
    np.testing.assert_array_equal(r.time, t)
    np.testing.assert_array_equal(r.displacement("heave"), cols[1])
    np.testing.assert_array_equal(r.velocity("pitch"), cols[3])  # the file's rate, not derived
    assert "pitch.velocity" not in r.derived
    assert r.metadata.extra["unit_sources"]["heave"] == "header"


@pytest.mark.parametrize(
    "header, factor",
    [("time,roll_rad,heave_ft", (180 / math.pi, 0.3048)),
     ("Time (ms), Roll [rad], Heave (feet)", (180 / math.pi, 0.3048)),
     ("t [s]; roll (radians); heave [m]", (180 / math.pi, 1.0)),
     ("time_s\tROLL_DEG\theave", (1.0, 1.0))],
)
def test_header_units_convert_the_values(tmp_path, header, factor):
    sep = ";" if ";" in header else ("\t" if "\t" in header else ",")
    t = np.arange(10.0)
    roll, heave = 0.1 * np.sin(t), np.cos(t)
    r = load_motion(_table(tmp_path / "u.csv", header, [t, roll, heave], sep))
    np.testing.assert_allclose(r.displacement("roll"), roll * factor[0], rtol=1e-15)
    np.testing.assert_allclose(r.displacement("heave"), heave * factor[1], rtol=1e-15)
    want_t = t * 1e-3 if "(ms)" in header else t
    np.testing.assert_allclose(r.time, want_t, rtol=1e-15)


def test_roll_rad_column_is_no_longer_ignored(tmp_path):
    # before: only bare DOF names and dof_quantity[unit] were recognised, roll_rad was dropped
    p = _table(tmp_path / "r.csv", "time,heave,roll_rad", [np.arange(5.0), np.ones(5),
                                                           np.full(5, 0.5)])
    r = load_motion(p)
    assert r.dofs == ("heave", "roll")
    np.testing.assert_allclose(r.displacement("roll"), np.degrees(0.5))
    assert r.metadata.extra["header_units"] == {"roll": "rad"}


def test_header_unit_applies_with_a_column_map(tmp_path):
    t = np.arange(6.0)
    p = _table(tmp_path / "m.csv", "secs,z [ft],phi_rad,Rolling", [t, t, t / 10, t])
    r = load_motion(p, columns={"time": "secs", "heave": "z [ft]", "roll": 2})
    np.testing.assert_allclose(r.displacement("heave"), t * 0.3048)
    np.testing.assert_allclose(r.displacement("roll"), np.degrees(t / 10))
    assert r.metadata.extra["unit_sources"] == {"time": "assumed", "heave": "header",
                                                "roll": "header"}
    # a header word that is no unit of the column is part of its name ("Heave_ms")
    q = _table(tmp_path / "n.csv", "t,Heave_ms", [t, t])
    np.testing.assert_array_equal(load_motion(q, columns={"time": "t", "heave": "Heave_ms"})
                                  .displacement("heave"), t)


@pytest.mark.parametrize(
    "header, units, bad",
    [("t,roll_rad", {"roll": "deg"}, ("'roll_rad'", "'rad'", "'deg'")),
     ("t,Roll [deg]", "rad", ("'Roll [deg]'", "'deg'", "'rad'")),
     ("t,Heave (ft)", {"length": "m"}, ("'Heave (ft)'", "'ft'", "'m'")),
     ("Time [ms],heave", {"time": "s"}, ("'Time [ms]'", "'ms'", "'s'"))],
)
def test_header_unit_contradicting_units_is_an_error(tmp_path, header, units, bad):
    p = _table(tmp_path / "c.csv", header, [np.arange(4.0), np.ones(4)])
    with pytest.raises(ValueError, match="its header gives the unit") as exc:
        load_motion(p, units=units)
    msg = str(exc.value)
    assert "c.csv" in msg and all(b in msg for b in bad), msg


def test_header_unit_agreeing_with_units_is_fine(tmp_path):
    p = _table(tmp_path / "a.csv", "t,Heave [ft],roll_deg", [np.arange(4.0), np.ones(4),
                                                             np.ones(4)])
    r = load_motion(p, units={"heave": "feet", "angle": "degrees"})
    np.testing.assert_allclose(r.displacement("heave"), 0.3048)
    assert r.metadata.extra["unit_sources"]["heave"] == "units"


def test_bracketed_text_that_is_no_unit(tmp_path):
    p = _table(tmp_path / "b.csv", "t,Heave [furlong]", [np.arange(4.0), np.ones(4)])
    with pytest.raises(ValueError, match=r"b\.csv.*'Heave \[furlong\]'.*unknown unit 'furlong'"):
        load_motion(p)
    q = _table(tmp_path / "q.csv", "t,Rolling (port up)", [np.arange(4.0), np.ones(4)])
    cols = {"time": "t", "roll": "Rolling (port up)"}
    with pytest.raises(ValueError, match=r"'Rolling \(port up\)'.*units=\{'roll'"):
        load_motion(q, columns=cols)
    np.testing.assert_array_equal(load_motion(q, columns=cols, units={"roll": "deg"})
                                  .displacement("roll"), np.ones(4))
    w = _table(tmp_path / "w.csv", "t,Heave [m/s]", [np.arange(4.0), np.ones(4)])
    with pytest.raises(ValueError, match="velocity unit"):
        load_motion(w)


def test_two_columns_meaning_one_key_is_an_error(tmp_path):
    p = _table(tmp_path / "d.csv", "t,heave,Heave [ft]", [np.arange(4.0)] * 3)
    with pytest.raises(ValueError, match=r"d\.csv.*'heave' and 'Heave \[ft\]' both look like"):
        load_motion(p)


@pytest.mark.parametrize("sep", [";", "\t", " ", "   ", "|"])
def test_decimal_comma_files_load(tmp_path, sep):
    t = np.arange(30) * 0.25
    cols = [t, 1.25 * np.sin(t), -0.37 * np.cos(t)]
    header = sep.join(["time", "heave", "roll"])
    dot = load_motion(_table(tmp_path / "dot.txt", header, cols, sep))
    r = load_motion(_table(tmp_path / "comma.txt", header, cols, sep, comma=True))
    assert r.dofs == ("heave", "roll")
    np.testing.assert_array_equal(r.time, dot.time)
    np.testing.assert_array_equal(r.displacement("heave"), dot.displacement("heave"))
    np.testing.assert_array_equal(r.displacement("roll"), cols[2])
    assert r.metadata.extra["decimal"] == ","
    assert "decimal" not in dot.metadata.extra


def test_decimal_comma_issue_examples(tmp_path):
    p = _write(tmp_path, "Time (s);Heave (m)\n0,0;1,25\n0,5;0,37\n1,0;-0,5e-1\n", "semi.csv")
    r = load_motion(p)  # before: a "mismatched lengths ... skip_rows" error
    np.testing.assert_array_equal(r.time, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(r.displacement("heave"), [1.25, 0.37, -0.05])
    q = _write(tmp_path, "0 1,25\n1 0,37\n2 3\n", "ws.txt")  # headerless, whitespace
    r = load_motion(q, columns={"time": 0, "heave": 1})
    np.testing.assert_array_equal(r.displacement("heave"), [1.25, 0.37, 3.0])


def test_decimal_comma_decided_by_the_first_line_that_has_one(tmp_path):
    p = _write(tmp_path, "t;z\n0;0\n1;0,5\n2;1,5\n", "late.csv")
    r = load_motion(p, columns={"time": "t", "heave": "z"})
    np.testing.assert_array_equal(r.displacement("heave"), [0.0, 0.5, 1.5])
    assert r.metadata.extra["decimal"] == ","


@pytest.mark.parametrize(
    "text, msg",
    [("t;z\n0;0\n1;0,5\n2;1.5\n", r"line 4 has a '\.' but .* decimal comma \(line 3\)"),
     ("t;z\n0;0.5\n1;1,5\n", r"line 3 has a ',' but .* decimal point \(line 2\) and ';'"),
     ("t z\n0 0.5\n1 1,5\n", r"line 3 has a ',' .* whitespace delimits"),
     ("t;z\n0;1.250,5\n", r"line 2 has both ',' and '\.'"),
     ("t;z\n0;1,2,3\n1;2\n", r"'1,2,3' at line 2")],
)
def test_mixed_decimal_separators_are_errors(tmp_path, text, msg):
    with pytest.raises(ValueError, match=msg) as exc:
        load_motion(_write(tmp_path, text, "mix.csv"), columns={"time": "t", "heave": "z"})
    assert "mix.csv" in str(exc.value)


def test_ambiguous_comma_is_an_error_that_says_how(tmp_path):
    p = _write(tmp_path, "0,5\n1,5\n2,5\n", "amb.csv")
    with pytest.raises(ValueError, match=r"amb\.csv: line 1 \('0,5'\) is ambiguous") as exc:
        load_motion(p, columns={"heave": 0}, fs=1.0)
    assert "decimal='.'" in str(exc.value) and "decimal=','" in str(exc.value)
    r = load_motion(p, columns={"heave": 0}, fs=1.0, decimal=",")
    np.testing.assert_array_equal(r.displacement("heave"), [0.5, 1.5, 2.5])
    r = load_motion(p, columns={"heave": 0}, fs=1.0, decimal=".")
    np.testing.assert_array_equal(r.displacement("heave"), [0.0, 1.0, 2.0])
    # settled by the column map, names or the header
    r = load_motion(p, columns={"time": 0, "heave": 1})
    np.testing.assert_array_equal(r.displacement("heave"), [5.0, 5.0, 5.0])
    r = load_motion(p, names=["time", "heave"])
    np.testing.assert_array_equal(r.time, [0.0, 1.0, 2.0])
    h = _write(tmp_path, "heave\n0,5\n1,5\n", "one.csv")
    np.testing.assert_array_equal(load_motion(h, fs=1.0).displacement("heave"), [0.5, 1.5])
    c = _write(tmp_path, "t,heave\n0,5\n1,5\n", "two.csv")
    np.testing.assert_array_equal(load_motion(c).displacement("heave"), [5.0, 5.0])


def test_decimal_option_is_checked(tmp_path, rec):
    p = _write(tmp_path, "t;z\n0;1\n1;2\n", "o.csv")
    with pytest.raises(ValueError, match="decimal must be one of"):
        load_motion(p, decimal=";")
    with pytest.raises(ValueError, match="cannot both"):
        load_motion(p, delimiter=",", decimal=",")
    own = save_motion(rec, tmp_path / "own.csv")
    with pytest.raises(ValueError, match=r"own\.csv.*do not pass decimal"):
        load_motion(own, decimal=",")
    assert load_motion(own, decimal=".").fingerprint() == rec.fingerprint()
    with pytest.raises(ValueError, match=r"\.npz.*decimal"):
        load_motion(save_motion(rec, tmp_path / "own.npz"), decimal=",")


def test_unrecognised_columns_are_one_warning(tmp_path):
    t = np.arange(5.0)
    p = _table(tmp_path / "w.csv", "time,heave,Rudder,YawRate,pitch_s", [t] * 5)
    with pytest.warns(mio.MotionFileWarning) as got:
        r = load_motion(p)
    assert len(got) == 1
    msg = str(got[0].message)
    assert "w.csv" in msg and all(c in msg for c in ("'Rudder'", "'YawRate'", "'pitch_s'"))
    assert got[0].filename == __file__  # points at the caller
    assert r.metadata.extra["ignored_columns"] == ["Rudder", "YawRate", "pitch_s"]
    # a rate without its DOF's displacement is left out and named, not an error
    q = _table(tmp_path / "q.csv", "t,heave,Yaw rate", [t] * 3)
    with pytest.warns(mio.MotionFileWarning, match=r"without their DOF's displacement.*Yaw rate"):
        assert load_motion(q).dofs == ("heave",)


def test_no_warning_when_every_column_is_used_or_mapped(tmp_path):
    t = np.arange(5.0)
    p = _table(tmp_path / "ok.csv", "time,heave,Rudder", [t] * 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = load_motion(p, columns={"time": "time", "heave": "heave"})
        load_motion(_table(tmp_path / "all.csv", "t,heave,roll", [t] * 3))
    assert r.metadata.extra["ignored_columns"] == ["Rudder"]  # recorded, not warned


def _calm(path: Path, header="time,roll,pitch", duration=600.0, scale=1.0, fs=2.0):
    t = np.arange(int(duration * fs)) / fs
    roll = scale * 0.2 * np.sin(2 * np.pi * t / 9.0)
    pitch = scale * 0.05 * np.sin(2 * np.pi * t / 6.0 + 1.0)
    return _table(path, header, [t, roll, pitch]), roll, pitch


def test_radians_read_as_degrees_warns(tmp_path):
    p, roll, _ = _calm(tmp_path / "rad.csv")  # 0.2 rad peaks in a 600 s record
    with pytest.warns(mio.MotionFileWarning, match=r"rad\.csv: .*could be radians") as got:
        r = load_motion(p)
    assert "'roll'" in str(got[0].message) and "600 s" in str(got[0].message)
    np.testing.assert_array_equal(r.displacement("roll"), roll)  # read as written
    assert "could be radians" in r.metadata.extra["unit_warnings"][0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = load_motion(p, units="rad")  # saying the unit: converted, no warning
        np.testing.assert_allclose(r.displacement("roll"), np.degrees(roll))
        load_motion(p, units={"angle": "deg"})  # calm water in degrees, said so
        load_motion(_calm(tmp_path / "short.csv", duration=50.0)[0])  # under 60 s
        load_motion(_calm(tmp_path / "deg.csv", scale=57.3)[0])  # the same sea in degrees
        load_motion(_calm(tmp_path / "hdr.csv", header="time,roll_rad,pitch [rad]")[0])


def test_radians_name_hint_warns(tmp_path):
    t = np.arange(40) * 0.5
    p = _table(tmp_path / "n.csv", "t,RollRad,PitchDeg", [t, 0.3 * np.sin(t), 3 * np.sin(t)])
    with pytest.warns(mio.MotionFileWarning, match=r"'RollRad' \(roll\) .*name says radians"):
        load_motion(p, columns={"time": "t", "roll": "RollRad", "pitch": "PitchDeg"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_motion(p, columns={"time": "t", "roll": "RollRad"}, units={"roll": "rad"})


def test_hakusan_trips_no_unit_warning(tmp_path, hakusan_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = load_motion(hakusan_path, columns=HAKUSAN_COLUMNS, fs=1.0)  # unit assumed
        load_hakusan(hakusan_path)
    assert r.metadata.extra["unit_sources"] == {"roll": "assumed", "pitch": "assumed"}
    assert "unit_warnings" not in r.metadata.extra
    assert r.metadata.extra["ignored_columns"] == ["YawRate", "Rudder"]
    # the same numbers in radians do trip it
    raw = np.genfromtxt(hakusan_path, delimiter=",", names=True)
    p = _table(tmp_path / "hakusan_rad.csv", "roll,pitch",
               [np.radians(raw["Rolling"]), np.radians(raw["Pitching"])])
    with pytest.warns(mio.MotionFileWarning, match="could be radians"):
        load_motion(p, fs=1.0)


@pytest.mark.parametrize(
    "header, disp, rate, mixed",
    [("t,roll,roll_rate", 0.1, 0.1 * 0.6 * 180 / math.pi, True),   # rad with deg/s
     ("t,roll,roll_rate", 5.0, 5.0 * 0.6 * math.pi / 180, True),   # deg with rad/s
     ("t,roll,roll_rate", 5.0, 5.0 * 0.6, False),
     ("t,heave,heave_velocity", 1.0, 0.6 / 0.3048, True),          # m with ft/s
     ("t,heave,heave_velocity", 1.0, 0.6, False)],
)
def test_rate_and_displacement_in_mixed_units_warn(tmp_path, header, disp, rate, mixed):
    t = np.arange(0, 100, 0.1)
    p = _table(tmp_path / "r.csv", header, [t, disp * np.sin(0.6 * t), rate * np.cos(0.6 * t)])
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        load_motion(p, units={"angle": "deg"} if "roll" in header else None)
    msgs = [str(w.message) for w in got if "times the time derivative" in str(w.message)]
    assert bool(msgs) == mixed, msgs


SIX = "t,surge,sway,heave,roll,pitch,yaw,sway_velocity,pitch_rate"


def _six(tmp_path):
    t = np.arange(50) * 0.2
    cols = [t] + [(j + 1) * np.sin(0.5 * t + j) for j in range(6)]
    cols += [0.5 * 2 * np.cos(0.5 * t + 1), 0.5 * 5 * np.cos(0.5 * t + 4)]
    return _table(tmp_path / "six.csv", SIX, cols), cols


def test_frame_ned_flips_sway_heave_pitch_yaw(tmp_path):
    p, cols = _six(tmp_path)
    base = load_motion(p)
    for frame in ("ned", "NED", "frd"):
        r = load_motion(p, frame=frame)
        for dof, sign in zip(("surge", "sway", "heave", "roll", "pitch", "yaw"),
                             (1, -1, -1, 1, -1, -1), strict=True):
            np.testing.assert_array_equal(r.displacement(dof), sign * base.displacement(dof))
            np.testing.assert_array_equal(r.velocity(dof), sign * base.velocity(dof))
            np.testing.assert_array_equal(r.acceleration(dof), sign * base.acceleration(dof))
        np.testing.assert_array_equal(r.velocity("sway"), -cols[7])  # read from the file
        np.testing.assert_array_equal(r.velocity("pitch"), -cols[8])
        assert r.metadata.extra["frame"] == {
            "name": "ned", "signs": {"surge": 1, "sway": -1, "heave": -1, "roll": 1,
                                     "pitch": -1, "yaw": -1}}
    assert base.metadata.extra["frame"]["name"] == "project"
    assert set(base.metadata.extra["frame"]["signs"].values()) == {1}


def test_frame_mapping_and_segments(tmp_path):
    p, cols = _six(tmp_path)
    r = load_motion(p, frame={"Heave": -1, "roll": 1})
    np.testing.assert_array_equal(r.displacement("heave"), -cols[3])
    np.testing.assert_array_equal(r.displacement("roll"), cols[4])
    np.testing.assert_array_equal(r.velocity("sway"), cols[7])
    assert r.metadata.extra["frame"]["name"] == "custom"
    assert r.metadata.extra["frame"]["signs"]["heave"] == -1
    t = np.concatenate([np.arange(30) / 10.0, np.arange(30) / 10.0])
    q = _table(tmp_path / "seg.csv", "t,heave,heave_velocity", [t, np.sin(t), np.cos(t)])
    segs = load_motion_segments(q, frame="ned")
    assert len(segs) == 2
    for s in segs:
        np.testing.assert_array_equal(s.displacement("heave"), -np.sin(s.time))
        np.testing.assert_array_equal(s.velocity("heave"), -np.cos(s.time))
        assert s.metadata.extra["frame"]["name"] == "ned"


@pytest.mark.parametrize(
    "frame, msg",
    [("up", "unknown frame 'up'"), ({"heave": 2}, r"sign for 'heave' must be \+1 or -1"),
     ({"heave": True}, "must be"), ({"heave.velocity": -1}, "signs are per DOF"),
     ({"rudder": -1}, "not a DOF"), ({"heave": -1, "Heave": -1}, "given twice"),
     (5, "frame must be")],
)
def test_bad_frame_is_an_error(tmp_path, frame, msg):
    p, _ = _six(tmp_path)
    with pytest.raises(ValueError, match=msg):
        load_motion(p, frame=frame)
    with pytest.raises(ValueError, match=msg):
        mio.check_loader_options(frame=frame)


def test_own_files_are_in_the_project_frame(tmp_path, rec):
    for suffix in (".csv", ".npz"):
        own = save_motion(rec, tmp_path / f"own{suffix}")
        with pytest.raises(ValueError, match=r"own\.(csv|npz).*do not pass frame"):
            load_motion(own, frame="ned")
        assert load_motion(own, frame="project").fingerprint() == rec.fingerprint()
        assert load_motion(own, frame={"heave": 1}).fingerprint() == rec.fingerprint()


@pytest.mark.parametrize(
    "kw, msg",
    [({"columns": {"heaves": "z"}}, "unknown column-map key"),
     ({"columns": {"roll": "a", "Roll": "b"}}, "given twice"),
     ({"columns": {"roll": 1.5}}, "column name or a 0-based index"),
     ({"columns": {"roll": -1}}, "0 or more"),
     ({"units": {"rudder": "deg"}}, "units given for 'rudder'"),
     ({"units": {"angle": "ft"}}, "unknown unit 'ft'"),
     ({"units": {"roll": "rad", "roll.displacement": "deg"}}, "given twice"),
     ({"decimal": "comma"}, "decimal must be")],
)
def test_check_loader_options(kw, msg):
    with pytest.raises(ValueError, match=msg):
        mio.check_loader_options(**kw)
    mio.check_loader_options(columns={"time": 0, "roll.velocity": "RollRate"},
                             units={"length": "ft", "roll": "rad"}, frame="ned", decimal=",")


@pytest.mark.hardening
@_fuzz
@given(text=st.text(alphabet="0123456789.,;|-e \t\n#", max_size=120),
       decimal=st.sampled_from(mio.DECIMALS), one_column=st.booleans(),
       frame=st.sampled_from(["project", "ned", {"heave": -1}]))
def test_fuzz_decimal_and_frame_raise_only_valueerror(tmp_path, text, decimal, one_column, frame):
    p = tmp_path / "fuzzd.csv"
    p.write_text(text)
    kw = {"columns": {"heave": 0}, "fs": 1.0} if one_column else {"columns": {"time": 0,
                                                                              "heave": 1}}
    for loader in (load_motion, load_motion_segments):
        try:
            out = loader(p, decimal=decimal, frame=frame, header=None, **kw)
        except ValueError:
            continue
        for r in out if isinstance(out, list) else [out]:
            assert r.n_samples >= 2 and np.all(np.isfinite(r.acceleration("heave")))
            assert r.metadata.extra["frame"]["signs"]["heave"] == (1 if frame == "project"
                                                                   else -1)


# ------------------------------------------------------------------ issue 25: loader items
def _odd_text(first: str, sep: str = ",") -> str:
    rows = [first] + [sep.join(f"{v:g}" for v in (0.1 * i, 1.0 + 0.1 * i, -0.5 * i))
                      for i in range(1, 6)]
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize(
    "first, sep, col, field",
    [("0,,0", ",", 1, ""), ("0,NA,0", ",", 1, "NA"), ("-,1,0", ",", 0, "-"),
     ("0,1,\u22120.0", ",", 2, "\u22120.0"), ("0.5,1 000,0", ",", 1, "1 000"),
     ("0x0,1,0", ",", 0, "0x0"), ("0.0 s,1,0", ",", 0, "0.0 s"),
     ("0;N/A;0", ";", 1, "N/A"), ("0\t1\tnull", "\t", 2, "null"),
     ("0  \u22121.5  0", " ", 1, "\u22121.5"), ("0 1 -", " ", 2, "-"),
     ("0 0x1A 0", " ", 1, "0x1A")],
)
def test_first_line_with_an_odd_field_is_data_not_a_header(tmp_path, first, sep, col, field):
    # before: taken as the header, its row silently lost (columns by index still loaded)
    p = _write(tmp_path, _odd_text(first, sep), "odd.txt")
    with pytest.raises(ValueError) as exc:
        load_motion(p, columns={"time": 0, "heave": 1, "roll": 2})
    msg = str(exc.value)
    assert "odd.txt: line 1 is data, not a header" in msg, msg
    assert f"column {col} (0-based) holds {field!r}" in msg, msg
    with pytest.raises(ValueError, match="line 1 is data"):  # names= replace no data row
        load_motion(p, names=["time", "heave", "roll"])


def test_odd_first_line_after_skipped_rows_names_its_file_line(tmp_path):
    p = _write(tmp_path, "run 7 output\n# comment\n" + _odd_text("0;-;0", ";"), "late.txt")
    with pytest.raises(ValueError, match=r"late\.txt: line 3 is data.*column 1 \(0-based\) "
                                         r"holds '-'.*missing value") as exc:
        load_motion(p, skip_rows=1, columns={"time": 0, "heave": 1})
    assert "header=True" in str(exc.value)


@pytest.mark.parametrize(
    "text, kw",
    [("time, heave [m], roll (deg)\n0,1,0\n0.1,1.1,-0.5\n0.2,1.2,-1\n", {}),
     ("t,Heave (ft),roll_rad\n0,1,0\n0.1,1.1,-0.5\n0.2,1.2,-1\n", {}),
     ("Time (s);heave_m;Roll [deg]\n0;1;0\n0,1;1,1;-0,5\n0,2;1,2;-1\n", {}),
     ("time\theave [m]\troll\n0\t1\t0\n0.1\t1.1\t-0.5\n0.2\t1.2\t-1\n", {}),
     (",heave,roll\n0,1,0\n1,1.1,-0.5\n2,1.2,-1\n",
      {"columns": {"heave": "heave", "roll": "roll"}, "fs": 10.0}),
     ("time [s] heave [m] x\n0 1 0\n0.1 1.1 -0.5\n0.2 1.2 -1\n", {"names": ["t", "z", "x"],
      "columns": {"time": "t", "heave": "z"}})],
)
def test_real_headers_still_load_every_row(tmp_path, text, kw):
    r = load_motion(_write(tmp_path, text, "h.csv"), **kw)
    assert r.n_samples == 3  # the header line is the only line not loaded
    np.testing.assert_allclose(r.displacement("heave") / r.displacement("heave")[0],
                               [1.0, 1.1, 1.2])


def test_whitespace_delimiter_reads_mixed_spaces_and_tabs(tmp_path):
    p = _write(tmp_path, "0 \t1.5\t -1\n0.5\t1.75  -2\n1.0  2.0\t\t-3\n1.5 2.25 -4\n", "mix.dat")
    r = load_motion(p, columns={"time": 0, "heave": 1, "roll": 2}, delimiter="whitespace")
    np.testing.assert_array_equal(r.time, [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(r.displacement("roll"), [-1.0, -2.0, -3.0, -4.0])
    with pytest.raises(ValueError, match=r"mix\.dat"):  # sniffed: the tab, and fields fail
        load_motion(p, columns={"time": 0, "heave": 1, "roll": 2})
    q = _write(tmp_path, "t  z\n0\t1,5\n1 \t2,5\n", "wsc.dat")  # decimal comma, whitespace
    r = load_motion(q, columns={"time": "t", "heave": "z"}, delimiter="whitespace")
    np.testing.assert_array_equal(r.displacement("heave"), [1.5, 2.5])


@pytest.mark.parametrize(
    "kw, msg",
    [({"delimiter": "ws"}, "delimiter must be one character, 'whitespace'"),
     ({"delimiter": '"'}, "cannot delimit"),
     ({"delimiter": ",", "decimal": ","}, "cannot both hold"),
     ({"header": "yes"}, "header must be"), ({"skip_rows": -2}, "skip_rows must be"),
     ({"skip_rows": 1.5}, "skip_rows must be"), ({"resample": "yes"}, "resample must be"),
     ({"max_gap_s": 0.0}, "max_gap_s"), ({"max_gap_s": float("nan")}, "max_gap_s")],
)
def test_check_loader_options_checks_the_text_options(kw, msg):
    # before: check_loader_options took only columns, units, frame and decimal
    with pytest.raises(ValueError, match=msg):
        mio.check_loader_options(**kw)
    mio.check_loader_options(delimiter="whitespace", header=None, skip_rows=3, resample=True,
                             max_gap_s=2.5)


@pytest.mark.parametrize("where", ["header", "data"])
def test_a_field_over_the_csv_limit_names_its_line(tmp_path, where):
    big = "x" * 140_000  # csv.field_size_limit() is 131072 characters
    if where == "header":
        text = f'time,"{big}"\n0,1\n1,2\n'
        line = 1
    else:
        text = f"time,heave\n0,1\n1,2\n2,{big}\n3,4\n"
        line = 4
    p = _write(tmp_path, text, "long.csv")
    with pytest.raises(ValueError, match=rf"long\.csv: line {line} has a field longer than "
                                         r"131072 characters"):
        load_motion(p, columns={"time": 0, "heave": 1})


def test_decimal_commas_in_a_comma_delimited_file_are_named(tmp_path):
    p = _write(tmp_path, "time,heave\n0,0,1,25\n0,5,1,5\n", "eu.csv")
    with pytest.raises(ValueError, match=r"eu\.csv: mismatched lengths.*decimal comma in a "
                                         r"comma-delimited file.*';'"):
        load_motion(p)
    q = _write(tmp_path, "time,heave\n0,0,1,25,7\n", "other.csv")  # not pairs: no such hint
    with pytest.raises(ValueError, match="mismatched lengths") as exc:
        load_motion(q)
    assert "decimal comma" not in str(exc.value)


@pytest.mark.parametrize("condition", ["../../../../outside/escaped", "..", "a\\\\b"])
def test_metadata_naming_a_path_is_refused_at_load(tmp_path, condition):
    """A project file whose metadata condition names a path (the cache labels files with it)
    is refused when it loads, naming the file; nothing is written."""
    import json as _json

    t = np.arange(0.0, 10.0, 0.1)
    rec = MotionRecord(t, {"heave": np.sin(t)}, metadata={"condition": "cond0"})
    path = save_motion(rec, tmp_path / "rec.csv")
    text = path.read_text().replace('"cond0"', _json.dumps(condition))
    path.write_text(text)
    with pytest.raises(ValueError, match=r"rec\.csv.*names a path"):
        load_motion(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec.csv"]


def test_the_nominal_rate_leaves_bridged_gaps_out(tmp_path):
    # 10 Hz with a 3 s gap, bridged by max_gap_s: the rate is the samples' 10 Hz, not the mean
    # interval with the gap in it (0.129 s)
    p, t = _gap_file(tmp_path, 3.0)
    r = load_motion(p, columns={"time": "t", "heave": "z"}, resample=True, max_gap_s=5.0)
    assert r.fs == 10.0 and r.metadata.extra["time_grid"]["nominal_fs"] == 10.0
    assert r.n_samples == int(round((t[-1] - t[0]) * 10.0)) + 1 == 129
    np.testing.assert_allclose(r.time, np.arange(129) / 10.0, rtol=0, atol=1e-9)


def test_a_jittered_first_timestamp_is_snapped_onto_the_grid_of_the_others(tmp_path):
    # 20 Hz exactly, but the first time written 1.6 % of a step late: the grid is anchored at
    # the samples' median offset (0), not at the one late sample
    t = np.arange(100) / 20.0
    t[0] += 0.016 / 20.0
    p = _hardening_write(tmp_path, "t,z\n" + _rows(t, np.arange(100.0)))
    r = load_motion(p, columns={"time": "t", "heave": "z"})
    assert r.metadata.extra["time_grid"]["action"] == "snapped" and r.fs == 20.0
    np.testing.assert_allclose(r.time, np.arange(100) / 20.0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r.displacement("heave"), np.arange(100.0))
