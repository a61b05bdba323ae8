"""The motion reference unit's measurement model (deck_env.motion.sensor): determinism, the
noise's level, bias and colour, zero noise, and the settings' validation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from deck_env.motion import SENSOR_NOISE_PRESETS, SensorNoise, get_sensor_noise, measure
from deck_env.motion.record import DOFS, MotionRecord

FS = 20.0


def six_dof(duration=600.0, seed=0, heave_amp=1.0, **meta) -> MotionRecord:
    """A few sines per DOF (cheap; independent of the synthesis)."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    disp = {}
    for i, dof in enumerate(DOFS):
        w = rng.uniform(0.3, 1.2, 3)
        ph = rng.uniform(0, 2 * np.pi, 3)
        amp = heave_amp if dof == "heave" else 0.5 + 0.2 * i
        disp[dof] = sum(amp / 3 * np.sin(wi * t + p) for wi, p in zip(w, ph, strict=True))
    metadata = {"source": "test", "condition": "moderate", "realization": seed, **meta}
    return MotionRecord(t, disp, metadata=metadata)


@pytest.fixture(scope="module")
def long_record():
    return six_dof(duration=3600.0, heave_amp=1.0)


def errors(meas, truth, quantity="displacement"):
    return {d: meas.get(d, quantity) - truth.get(d, quantity) for d in truth.dofs}


def test_the_noise_does_not_move_with_the_last_bits_of_the_truth():
    # another BLAS kernel or thread count rounds the synthesis' last bits differently: the same
    # record must still get the same noise (an exact content digest would draw another one)
    r = six_dof()
    bits = MotionRecord(r.time, {d: np.nextafter(r.displacement(d), np.inf) for d in r.dofs},
                        metadata=r.metadata)
    assert not np.array_equal(bits.displacement("heave"), r.displacement("heave"))
    a, b = measure(r, "mru", seed=3), measure(bits, "mru", seed=3)
    for d in r.dofs:
        np.testing.assert_allclose(errors(a, r)[d], errors(b, bits)[d], rtol=0, atol=1e-12)
    # while a change a sensor could see (1e-4 of the RMS in one sample) draws another noise
    x = r.displacement("pitch").copy()
    x[100] += 1e-4 * np.std(x)
    moved = MotionRecord(r.time, {**{d: r.displacement(d) for d in r.dofs}, "pitch": x},
                         metadata=r.metadata)
    assert not np.allclose(errors(measure(moved, "mru", seed=3), moved)["heave"],
                           errors(a, r)["heave"])


def test_same_seed_same_noise_bit_for_bit_other_seed_or_record_other_noise():
    r = six_dof()
    a, b = measure(r, "mru", seed=3), measure(r, "mru", seed=3)
    twin = six_dof()  # equal content, another object: the noise follows the content
    c = measure(twin, "mru", seed=3)
    for d in r.dofs:
        for q in ("displacement", "velocity"):
            assert np.array_equal(a.get(d, q), b.get(d, q))
            assert np.array_equal(a.get(d, q), c.get(d, q))
    assert a.fingerprint() == b.fingerprint() == c.fingerprint()
    other_seed = measure(r, "mru", seed=4)
    other_record = measure(six_dof(seed=1), "mru", seed=3)
    other_meta = measure(six_dof(realization=9), "mru", seed=3)
    for m in (other_seed, other_record, other_meta):
        e_a = errors(a, r)["pitch"]
        base = six_dof(seed=1) if m is other_record else r
        assert not np.array_equal(errors(m, base)["pitch"], e_a)
        assert m.fingerprint() != a.fingerprint()


def test_channels_get_independent_errors():
    r = six_dof(duration=1200.0)
    m = measure(r, {"correlation_time_s": 0.0}, seed=0)  # white: a sharp correlation test
    e = {d: m.displacement(d) - r.displacement(d) for d in r.dofs}
    v = {d: m.velocity(d) - r.velocity(d) for d in r.dofs}
    for a, b in (("roll", "pitch"), ("heave", "pitch"), ("surge", "sway")):
        assert abs(np.corrcoef(e[a], e[b])[0, 1]) < 0.05
    assert abs(np.corrcoef(e["pitch"], v["pitch"])[0, 1]) < 0.05  # displacement vs rate


def test_noise_level_bias_and_colour_match_the_settings_on_a_long_record(long_record):
    r = long_record
    noise = SensorNoise()
    m = measure(r, noise, seed=0)
    info = m.metadata.extra["sensor_noise"]
    tau = noise.correlation_time_s
    lag = int(round(tau * FS))
    for d in r.dofs:
        e = m.displacement(d) - r.displacement(d)
        ch = info["channels"][d]
        sd = noise.angle_sd_deg if d in ("roll", "pitch", "yaw") else max(
            0.05, 0.05 * float(np.std(r.displacement(d))))
        assert ch["sd"] == pytest.approx(sd)
        # a long record: the error's spread and mean (the bias) are near the settings
        assert np.std(e) == pytest.approx(sd, rel=0.1)
        assert np.mean(e) == pytest.approx(ch["bias"], abs=4 * sd * math.sqrt(2 * tau / 3600))
        # coloured: the autocorrelation at one correlation time is about 1/e, white it is 0
        x = e - e.mean()
        rho = float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x))
        assert rho == pytest.approx(math.exp(-1.0), abs=0.1)
        ev = m.velocity(d) - r.velocity(d)
        rate = noise.angle_rate_sd_deg_s if d in ("roll", "pitch", "yaw") else \
            noise.linear_rate_sd_m_s
        assert np.std(ev) == pytest.approx(rate, rel=0.1)
        assert abs(np.mean(ev)) < 4 * rate * math.sqrt(2 * tau / 3600)  # no rate bias
        # accelerations are the truth's
        assert np.array_equal(m.acceleration(d), r.acceleration(d))
    # heave has no bias by default; angles have one
    assert info["channels"]["heave"]["bias"] == 0.0
    assert info["channels"]["pitch"]["bias"] != 0.0


def test_heave_noise_is_5_cm_or_5_percent_whichever_is_larger():
    small, big = six_dof(heave_amp=0.3), six_dof(heave_amp=6.0)
    for r in (small, big):
        rms = float(np.std(r.displacement("heave")))
        sd = measure(r).metadata.extra["sensor_noise"]["channels"]["heave"]["sd"]
        assert sd == pytest.approx(max(0.05, 0.05 * rms))
    assert measure(small).metadata.extra["sensor_noise"]["channels"]["heave"]["sd"] == 0.05
    assert measure(big).metadata.extra["sensor_noise"]["channels"]["heave"]["sd"] > 0.05


@pytest.mark.slow
def test_the_angle_bias_spread_matches_its_setting_across_records():
    r = six_dof(duration=5.0)
    noise = SensorNoise(angle_bias_sd_deg=0.01)
    biases = [measure(r, noise, seed=s).metadata.extra["sensor_noise"]["channels"]["roll"]["bias"]
              for s in range(400)]
    assert np.std(biases) == pytest.approx(0.01, rel=0.15)
    assert abs(np.mean(biases)) < 0.0025


def test_white_noise_with_a_zero_correlation_time():
    r = six_dof(duration=1200.0)
    m = measure(r, {"correlation_time_s": 0.0}, seed=1)
    e = m.displacement("roll") - r.displacement("roll")
    x = e - e.mean()
    assert abs(float(np.dot(x[:-1], x[1:]) / np.dot(x, x))) < 0.05
    assert np.std(x) == pytest.approx(0.02, rel=0.05)


def test_measured_record_is_new_arrays_same_time_and_described_metadata():
    r = six_dof()
    before = r.fingerprint()
    m = measure(r, seed=2)
    assert m is not r and np.array_equal(m.time, r.time) and m.fs == r.fs
    assert m.dofs == r.dofs and m.derived == r.derived
    for d in r.dofs:
        assert not np.shares_memory(m.displacement(d), r.displacement(d))
        assert not np.array_equal(m.displacement(d), r.displacement(d))
        assert not np.array_equal(m.velocity(d), r.velocity(d))
    assert r.fingerprint() == before  # the truth is untouched
    info = m.metadata.extra["sensor_noise"]
    assert info["seed"] == 2 and info["truth_fingerprint"] == before
    assert info["angle_sd_deg"] == 0.02
    assert dataclasses.replace(m.metadata, extra={}) == dataclasses.replace(r.metadata, extra={})


@pytest.mark.parametrize("off", [0, 0.0, None, "none", SensorNoise.zero(),
                                 np.float64(0.0), dict.fromkeys(
                                     [f.name for f in dataclasses.fields(SensorNoise)], 0.0)],
                         ids=["0", "0.0", "None", "none", "zero", "np0", "mapping"])
def test_zero_noise_returns_the_record_itself(off):
    r = six_dof(duration=30.0)
    assert measure(r, off) is r
    assert get_sensor_noise(off).is_zero


def test_presets_and_mappings():
    assert get_sensor_noise("mru") == SensorNoise() == SENSOR_NOISE_PRESETS["mru"]
    assert get_sensor_noise("none") == SensorNoise.zero()
    n = get_sensor_noise({"angle_sd_deg": 0.03})
    assert n.angle_sd_deg == 0.03 and n.linear_sd_m == 0.05  # the others keep the defaults
    same = SensorNoise(angle_sd_deg=0.05)
    assert get_sensor_noise(same) is same


@pytest.mark.parametrize("value,match", [
    ("loud", "unknown sensor_noise preset"),
    ({"angle_sd": 0.1}, "unknown sensor_noise field"),
    ({"angle_sd_deg": -0.1}, "angle_sd_deg"),
    ({"linear_sd_m": float("nan")}, "linear_sd_m"),
    ({"correlation_time_s": float("inf")}, "correlation_time_s"),
    ({"angle_rate_sd_deg_s": "0.1"}, "angle_rate_sd_deg_s"),
    ({"linear_bias_sd_m": True}, "linear_bias_sd_m"),
    (0.5, "sensor_noise must be"),
    (True, "sensor_noise must be"),
    ([0.02], "sensor_noise must be"),
])
def test_bad_noise_settings_name_the_field(value, match):
    with pytest.raises(ValueError, match=match):
        get_sensor_noise(value)


@pytest.mark.parametrize("seed", [-1, 1.5, True, "0"])
def test_bad_seeds_are_refused(seed):
    with pytest.raises(ValueError, match="seed"):
        measure(six_dof(duration=5.0), "mru", seed=seed)
