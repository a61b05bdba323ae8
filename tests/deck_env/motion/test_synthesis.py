"""The long-crested sea model (``sea="long-crested"``, the project's first synthesis, kept bit
for bit) and what both models share; ``test_seas.py`` tests the short-crested default."""

import functools
import json
import pathlib

import numpy as np
import pytest

from deck_env.motion import CONDITIONS, HULLS
from deck_env.motion import scone_like_set as _scone_like_set
from deck_env.motion import synthesize as _synthesize
from deck_env.motion import wave_elevation as _wave_elevation
from deck_env.motion.spectrum import get_sea_state
from deck_env.motion.synthesis import SEA_MODELS, clear_cache, wave_components
from deck_env.motion.synthesis import record_components as _record_components

# every call in this file is of the long-crested model unless it says otherwise
synthesize = functools.partial(_synthesize, sea="long-crested")
wave_elevation = functools.partial(_wave_elevation, sea="long-crested")
record_components = functools.partial(_record_components, sea="long-crested")
scone_like_set = functools.partial(_scone_like_set, sea="long-crested")

_REFERENCE = pathlib.Path(__file__).with_name("long_crested_reference.json")


@pytest.fixture(scope="module")
def moderate():
    return synthesize("moderate", 0)


def test_defaults_shape_and_metadata(moderate):
    r = moderate
    assert r.fs == 20.0
    assert r.n_samples == 36001
    assert r.duration == pytest.approx(1800.0)
    assert r.dofs == ("surge", "sway", "heave", "roll", "pitch", "yaw")
    assert r.derived == ()
    m = r.metadata
    assert m.source == "synthetic-scone-like"
    assert (m.condition, m.realization, m.sea_state, m.hull) == ("moderate", 0, 5, "ddg51")
    assert m.heading_deg == 135.0 and m.speed_kn == 15.0
    assert m.extra["hs_m"] == 3.25 and m.extra["tp_s"] == 9.7


def test_hs_recovered_from_elevation():
    # Long record at head seas (nothing excluded): 4 std(elevation) ~ Hs within a few per cent.
    for cond, hs in (("low", 1.88), ("high", 5.0)):
        e = wave_elevation(cond, 1, duration=3 * 3600.0, fs=2.0, heading_deg=180.0)
        assert 4 * np.std(e) == pytest.approx(hs, rel=0.04)


def test_rates_ordered_low_moderate_high():
    recs = {c: synthesize(c, 0, fs=5.0) for c in ("low", "moderate", "high")}
    for dof in ("heave", "roll"):
        rms = [np.std(recs[c].velocity(dof)) for c in ("low", "moderate", "high")]
        assert rms[0] * 1.5 < rms[1] and rms[1] * 1.5 < rms[2], (dof, rms)


def test_rough_magnitudes_sea_state_5(moderate):
    # facts file: SS5, 135 deg, 15 kn: heave ~0.5 m, pitch ~1.1 deg, roll ~0.8 deg RMS;
    # deck point 60 m aft ~1.2 m RMS at ~1.0 m/s RMS (loose bounds: the facts are rough).
    r = moderate
    assert 0.3 < np.std(r.displacement("heave")) < 0.8
    assert 0.7 < np.std(r.displacement("pitch")) < 1.7
    assert 0.4 < np.std(r.displacement("roll")) < 1.3
    pm = r.point_motion(-60.0, 0.0)
    assert 0.8 < np.std(pm.z) < 1.8
    assert 0.6 < np.std(pm.vz) < 1.6


def test_rough_magnitudes_pierson_moskowitz_match_facts():
    # The facts file's figures are reproduced closely with a Pierson-Moskowitz sea (gamma = 1);
    # the JONSWAP default (gamma = 3.3) gives 10-20 % more heave/pitch/deck motion.
    r = synthesize("moderate", 0, fs=5.0, gamma=1.0)
    assert np.std(r.displacement("heave")) == pytest.approx(0.5, rel=0.25)
    assert np.std(r.displacement("pitch")) == pytest.approx(1.1, rel=0.25)
    assert np.std(r.displacement("roll")) == pytest.approx(0.8, rel=0.35)
    pm = r.point_motion(-60.0, 0.0)
    assert np.std(pm.z) == pytest.approx(1.2, rel=0.25)
    assert np.std(pm.vz) == pytest.approx(1.0, rel=0.25)
    # "sea state 6 roughly doubles the deck-point figures"
    r6 = synthesize("moderate", 0, fs=5.0, gamma=1.0, hs=5.0, tp=12.4)
    ratio = np.std(r6.point_motion(-60.0, 0.0).z) / np.std(pm.z)
    assert 1.3 < ratio < 2.5


def test_velocity_and_acceleration_are_derivatives():
    r = synthesize("high", 2, duration=120.0, fs=50.0)
    dt = r.dt
    for dof in r.dofs:
        for q0, q1 in (("displacement", "velocity"), ("velocity", "acceleration")):
            x, v = r.get(dof, q0), r.get(dof, q1)
            num = (x[2:] - x[:-2]) / (2 * dt)  # central difference, error O(dt^2 w^3)
            scale = np.std(v)
            assert np.max(np.abs(num - v[1:-1])) < 2e-3 * scale, (dof, q1)
    pm = r.point_motion(-60.0, 3.0)
    num = (pm.z[2:] - pm.z[:-2]) / (2 * dt)
    assert np.max(np.abs(num - pm.vz[1:-1])) < 2e-3 * np.std(pm.vz)
    num = (pm.vz[2:] - pm.vz[:-2]) / (2 * dt)
    assert np.max(np.abs(num - pm.az[1:-1])) < 2e-3 * np.std(pm.az)


def test_deterministic_bit_identical():
    a = synthesize("low", 3, duration=300.0)
    b = synthesize("low", 3, duration=300.0)
    for dof in a.dofs:
        for q in ("displacement", "velocity", "acceleration"):
            assert np.array_equal(a.get(dof, q), b.get(dof, q))
    assert a.fingerprint() == b.fingerprint()
    c = synthesize("low", 0, duration=300.0, seed=1234)
    d = synthesize("low", 0, duration=300.0, seed=1234)
    assert c.fingerprint() == d.fingerprint()
    assert not np.array_equal(c.displacement("heave"), a.displacement("heave"))



@pytest.mark.parametrize("sea", ["long-crested", "short-crested"])
def test_same_bits_under_any_blas_thread_count(sea):
    # the sums are numpy's own loop, not BLAS: one and two BLAS threads give the same record
    # (a BLAS product changed the fingerprint, so a process's cache missed another's tables)
    from threadpoolctl import threadpool_limits
    fingerprints = set()
    for threads in (1, 2):
        with threadpool_limits(threads):
            fingerprints.add(_synthesize("moderate", 3, duration=120.0, sea=sea).fingerprint())
    assert len(fingerprints) == 1


# -- per-realization line spectra: a model fitted on train must not know the test frequencies --

_LONG = dict(duration=3 * 3600.0, fs=2.0, heading_deg=180.0, speed_kn=0.0)  # omega_e = omega


def _peak_frequencies(x, fs, k=20):
    """The ``k`` strongest local maxima of the periodogram [rad/s], sorted, and the bin width."""
    p = np.abs(np.fft.rfft(x - x.mean())) ** 2
    w = 2 * np.pi * np.fft.rfftfreq(x.size, 1.0 / fs)
    loc = np.flatnonzero((p[1:-1] > p[:-2]) & (p[1:-1] >= p[2:])) + 1
    top = loc[np.argsort(p[loc])[::-1][:k]]
    return np.sort(w[top]), w[1] - w[0]


def _matched_fraction(a, b, dw):
    """Fraction of the peaks ``a`` with a peak of ``b`` within 1.5 periodogram bins."""
    return float(np.mean([np.min(np.abs(b - x)) <= 1.5 * dw for x in a]))


def test_periodogram_peaks_differ_between_realizations():
    # 3 h at 2 Hz resolves the lines (bin 0.6 mrad/s, component spacing 5.7 mrad/s)
    peaks = {r: _peak_frequencies(wave_elevation("moderate", r, **_LONG), 2.0) for r in (0, 3, 5)}
    dw = peaks[0][1]
    for i, j in ((0, 3), (0, 5), (3, 5)):  # train vs test, train vs validation, test vs validation
        assert _matched_fraction(peaks[i][0], peaks[j][0], dw) < 0.5, (i, j)
    # control, so the test can fail: realization 3's phases on realization 0's frequencies put
    # the periodogram peaks where realization 0 has them
    c0 = record_components("moderate", 0, heading_deg=180.0)
    c3 = record_components("moderate", 3, heading_deg=180.0)
    t = np.arange(3 * 3600 * 2 + 1) / 2.0
    shared = (c0.amplitude[:, None] * np.cos(np.outer(c0.omega, t) + c3.phase[:, None])).sum(0)
    assert _matched_fraction(peaks[0][0], _peak_frequencies(shared, 2.0)[0], dw) > 0.85


def test_component_frequencies_and_directions_per_realization():
    a = record_components("high", 0, spreading_s=10.0)
    b = record_components("high", 1, spreading_s=10.0)
    assert not np.any(a.omega == b.omega) and not np.any(a.beta == b.beta)
    assert not np.any(a.phase == b.phase)
    # same band and bins (only the jitter inside each bin moves): spectrum and count unchanged
    n = a.omega.size
    assert n == b.omega.size == 400
    wp = 2 * np.pi / get_sea_state(CONDITIONS["high"].sea_state).tp_s
    edges = np.linspace(0.5 * wp, 4.0 * wp, n + 1)
    for c in (a, b):
        assert np.all((c.omega > edges[:-1]) & (c.omega < edges[1:]))
    # the same realization twice (or the same seed twice) is bit-identical
    for x, y in ((a, record_components("high", 0, spreading_s=10.0)),
                 (record_components("high", 0, seed=7), record_components("high", 4, seed=7))):
        for f in ("omega", "amplitude", "beta", "phase"):
            assert np.array_equal(getattr(x, f), getattr(y, f)), f
    # `seed` replaces (condition, realization) for frequencies too
    assert not np.any(record_components("high", 0, seed=7).omega == a.omega)


def test_streams_are_independent_of_each_other():
    # turning spreading on draws directions from their own stream: frequencies and phases stay
    long = record_components("moderate", 2)
    short = record_components("moderate", 2, spreading_s=5.0)
    assert np.array_equal(long.omega, short.omega) and np.array_equal(long.phase, short.phase)
    assert np.all(long.beta == np.radians(135.0)) and np.std(short.beta) > 0.1
    # and the frequency jitter is not the phase stream rescaled
    u_phase = long.phase / (2 * np.pi)
    n = long.omega.size
    wp = 2 * np.pi / get_sea_state(CONDITIONS["moderate"].sea_state).tp_s
    d = 3.5 * wp / n
    u_jitter = (long.omega - 0.5 * wp) / d - np.arange(n)
    assert abs(np.corrcoef(u_phase, u_jitter)[0, 1]) < 0.2
    assert not np.allclose(u_phase, u_jitter)


def test_synthesize_uses_record_components():
    # the elevation of a record is the sum of record_components' waves (head seas, 0 kn)
    r, e = synthesize("low", 5, duration=60.0, fs=2.0, heading_deg=180.0, speed_kn=0.0,
                      return_elevation=True)
    c = record_components("low", 5, heading_deg=180.0)
    expect = (c.amplitude[:, None] * np.cos(np.outer(c.omega, r.time) + c.phase[:, None])).sum(0)
    assert np.allclose(e, expect, atol=1e-9 * np.std(e))


def test_wave_components_seed_validation():
    with pytest.raises(ValueError, match="seed must be"):
        wave_components(3.25, 9.7, 135.0, seed=-1)
    a = wave_components(3.25, 9.7, 135.0, seed=3)
    b = wave_components(3.25, 9.7, 135.0, seed=np.random.SeedSequence(3))
    assert np.array_equal(a.omega, b.omega) and np.array_equal(a.phase, b.phase)


def _autocorr(x):
    x = x - x.mean()
    n = x.shape[0]
    f = np.fft.rfft(x, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n]
    return ac / ac[0]


def _bartlett_sigma(x, y):
    """Std of the sample correlation of two independent series (Bartlett's formula)."""
    n = x.shape[0]
    w = 1.0 - np.arange(n) / n
    prod = _autocorr(x) * _autocorr(y) * w
    return float(np.sqrt((prod[0] + 2.0 * prod[1:].sum()) / n))


def test_realizations_independent():
    # Independent phases -> zero ensemble correlation; a 30-min sample correlation scatters with
    # Bartlett's std (about 0.1 for heave, 0.15-0.2 for the narrow-band roll), so test against it.
    recs = [synthesize("moderate", r, fs=2.0) for r in range(5)]
    for dof in ("heave", "roll", "pitch"):
        for i in range(5):
            for j in range(i + 1, 5):
                x, y = recs[i].displacement(dof), recs[j].displacement(dof)
                rho = np.corrcoef(x, y)[0, 1]
                sigma = _bartlett_sigma(x, y)
                assert sigma < 0.25
                assert abs(rho) < 4.5 * sigma, (dof, i, j, rho, sigma)
    # a record against a shifted copy of itself is *not* independent: the test can fail
    h = recs[0].displacement("heave")
    assert abs(np.corrcoef(h[:-1], h[1:])[0, 1]) > 4.5 * _bartlett_sigma(h[:-1], h[1:])
    # same spectrum: RMS of different realizations agree to within sampling variability
    rms = [np.std(r.displacement("heave")) for r in recs]
    assert max(rms) / min(rms) < 1.4
    # each realization has its own seed (phases, frequencies and directions)
    assert recs[0].metadata.extra["phase_seed_entropy"] != recs[1].metadata.extra[
        "phase_seed_entropy"]


def test_record_does_not_repeat():
    r = synthesize("moderate", 0, fs=2.0)
    h = r.displacement("heave")
    n = h.shape[0]
    seg = h[: n // 4]
    # no lag in the record makes the first quarter reappear
    for lag in range(200, n - seg.shape[0], 7):
        other = h[lag : lag + seg.shape[0]]
        assert np.corrcoef(seg, other)[0, 1] < 0.5


def test_coherent_phases_long_waves():
    # Very long head-sea waves: heave ~ elevation, pitch ~ -slope -> deck point follows surface.
    r, e = synthesize(
        "moderate", 0, duration=600.0, fs=5.0, hs=2.0, tp=30.0, heading_deg=180.0,
        speed_kn=0.0, return_elevation=True,
    )
    h = r.displacement("heave")
    assert np.corrcoef(h, e)[0, 1] > 0.98
    assert np.std(h) == pytest.approx(np.std(e), rel=0.1)
    assert np.max(np.abs(r.displacement("roll"))) < 1e-9  # head seas: no roll excitation


def test_signs_of_roll_pitch_quasistatic():
    # Long beam waves from starboard (beta = 90 deg) travelling to port; roll follows slope d/dy.
    r, e = synthesize(
        "moderate", 0, duration=600.0, fs=5.0, hs=2.0, tp=40.0, heading_deg=90.0,
        speed_kn=0.0, return_elevation=True,
    )
    # For waves travelling +y, d zeta/dy has the
    # sign of -d zeta/dt; positive roll raises port, so roll correlates with -elevation rate.
    rate = np.gradient(e, r.dt)
    assert np.corrcoef(r.displacement("roll"), -rate)[0, 1] > 0.9
    # water under a crest moves with the wave (+y here), and the hull sways with it
    assert np.corrcoef(r.velocity("sway"), e)[0, 1] > 0.95
    assert np.std(r.displacement("surge")) < 1e-9 * np.std(r.displacement("sway"))
    # head seas (waves travelling -x): d zeta/dx has the sign of +d zeta/dt; pitch = -slope
    r, e = synthesize(
        "moderate", 0, duration=600.0, fs=5.0, hs=2.0, tp=40.0, heading_deg=180.0,
        speed_kn=0.0, return_elevation=True,
    )
    rate = np.gradient(e, r.dt)
    assert np.corrcoef(r.displacement("pitch"), -rate)[0, 1] > 0.9
    # head seas travel aft (-x): under a crest the water, and the hull, surge aft
    assert np.corrcoef(r.velocity("surge"), e)[0, 1] < -0.95


def test_speed_and_heading_overrides_and_hulls():
    r = synthesize("moderate", 0, duration=60.0, speed_kn=0.0, heading_deg=90.0, hull="cvn")
    assert r.metadata.speed_kn == 0.0 and r.metadata.heading_deg == 90.0
    assert r.metadata.hull == "cvn"
    r2 = synthesize("moderate", 0, duration=60.0, hull=HULLS["cvn"])
    assert r2.metadata.hull == "cvn"


def test_following_seas_excluded_and_recorded():
    r = synthesize("moderate", 0, duration=60.0, heading_deg=0.0, speed_kn=20.0)
    frac = r.metadata.extra["excluded_energy_fraction"]
    assert 0.0 < frac < 1.0
    assert r.metadata.extra["n_components_used"] < r.metadata.extra["n_components"]
    for dof in r.dofs:
        assert np.all(np.isfinite(r.displacement(dof)))


def test_spreading_gives_roll_in_head_seas():
    r = synthesize("moderate", 0, duration=600.0, fs=5.0, heading_deg=180.0, spreading_s=10.0)
    assert np.std(r.displacement("roll")) > 0.01
    assert r.metadata.extra["spreading_s"] == 10.0


@pytest.mark.parametrize(
    "kw, msg",
    [
        ({"condition": "stormy"}, "unknown condition"),
        ({"hull": "frigate"}, "unknown hull"),
        ({"fs": 0.0}, "sample rate"),
        ({"duration": -1.0}, "duration"),
        ({"speed_kn": -3.0}, "speed_kn"),
        ({"realization": -1}, "realization"),
        ({"n_components": 3}, "n_components"),
        ({"hs": -1.0}, "wave height"),
        ({"seed": -1}, "seed must be a non-negative integer"),
        ({"heading_deg": 0.0, "speed_kn": 60.0, "hs": 1.0, "tp": 4.0}, "following seas"),
    ],
)
@pytest.mark.parametrize("sea", SEA_MODELS)
def test_bad_arguments(kw, msg, sea):
    if sea == "short-crested" and msg == "following seas":
        # a spread sea sends some energy from ahead: it synthesises (the excluded share is
        # recorded), and only a sea with nothing left is refused
        r = _synthesize(duration=10.0, sea=sea, **kw)
        assert 0.5 < r.metadata.extra["excluded_energy_fraction"] < 1.0
        from deck_env.motion.seas import SeaRanges

        kw = {**kw, "spreading_s": 5000.0, "sea_ranges": SeaRanges(swell=False)}
    with pytest.raises(ValueError, match=msg):
        _synthesize(**{"duration": 10.0, "sea": sea, **kw})


def test_unknown_sea_and_ranges_only_short_crested():
    with pytest.raises(ValueError, match="unknown sea 'choppy'"):
        _synthesize(duration=10.0, sea="choppy")
    from deck_env.motion.seas import SeaRanges

    with pytest.raises(ValueError, match="sea_ranges applies"):
        synthesize(duration=10.0, sea_ranges=SeaRanges())


def test_long_crested_reproduces_the_first_model():
    # Values of the first synthesis (before the short-crested default), recorded at its last
    # revision (4ac27e4), every 97th sample. The sums are matrix products and another BLAS
    # kernel may round differently, so they are compared to 1e-12 (on the machine that
    # recorded them they are equal bit for bit: the file's sha256 of every channel's bytes).
    for case in json.loads(_REFERENCE.read_text()):
        kw = dict(case["kwargs"])
        if kw.get("hull") == "cvn":  # the carrier then met the DDG's conditions
            kw["condition"] = CONDITIONS[kw["condition"]]
        rec, el = synthesize(**kw, return_elevation=True)
        idx = case["idx"]
        for name, got in (("heave", rec.displacement("heave")), ("roll", rec.displacement("roll")),
                          ("pitch_velocity", rec.velocity("pitch")), ("elevation", el)):
            want = np.array(case[name])
            np.testing.assert_allclose(got[idx], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        assert rec.metadata.extra["sea"] == "long-crested"
        assert rec.metadata.extra["hs_m"] == get_sea_state(
            CONDITIONS[case["kwargs"]["condition"]].sea_state).hs_m


def test_scone_like_set_memoised_and_ordered():
    clear_cache()
    short = _scone_like_set(("low",), range(1), duration=30.0)
    assert short[0].metadata.extra["sea"] == "short-crested"  # the default, memoised apart
    a = scone_like_set(("low", "high"), range(2), duration=30.0)
    b = scone_like_set(("low", "high"), range(2), duration=30.0)
    assert [(r.metadata.condition, r.metadata.realization) for r in a] == [
        ("low", 0), ("low", 1), ("high", 0), ("high", 1)
    ]
    assert all(x is y for x, y in zip(a, b, strict=True))
    assert set(CONDITIONS) == {"low", "moderate", "high"}
    with pytest.raises(ValueError, match="unknown condition"):
        scone_like_set(("calm",))
