"""The short-crested sea model (``sea="short-crested"``, the default): each realization's own
sea (deck_env.motion.seas), Mitsuyasu spreading, swell, heading/speed wander and the
stochastically linearised roll damping (deck_env.motion.synthesis, response, hulls)."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.signal import welch

from deck_env.motion import CONDITIONS, synthesize
from deck_env.motion.hulls import get_hull
from deck_env.motion.response import KNOT, G, equivalent_roll_damping, transfer_functions
from deck_env.motion.seas import SeaRanges, draw_sea, mitsuyasu_s
from deck_env.motion.spectrum import get_sea_state, sample_cos2s_directions_each
from deck_env.motion.synthesis import OMEGA_E_MIN, record_components

STILL = SeaRanges(wander_heading_sd_deg=0.0, wander_speed_sd_kn=0.0)


def _nu(x, fs):
    f, p = welch(x - x.mean(), fs=fs, nperseg=int(256 * fs))
    m0, m1, m2 = (np.trapezoid(f**i * p, f) for i in range(3))
    return math.sqrt(m0 * m2 / m1**2 - 1.0)


def test_realizations_draw_their_own_sea_within_the_bales_ranges():
    for cond in ("low", "moderate", "high"):
        ss = get_sea_state(CONDITIONS[cond].sea_state)
        metas = [synthesize(cond, r, duration=20.0, fs=2.0).metadata for r in range(7)]
        hs = [m.extra["hs_m"] for m in metas]
        tp = [m.extra["tp_s"] for m in metas]
        assert len(set(hs)) == 7 and len(set(tp)) == 7
        assert all(ss.hs_range_m[0] <= h <= ss.hs_range_m[1] for h in hs)
        assert all(ss.tp_range_s[0] <= t <= ss.tp_range_s[1] for t in tp)
        for m in metas:
            e = m.extra
            assert e["sea"] == "short-crested"
            assert abs(m.heading_deg - CONDITIONS[cond].heading_deg) <= 20.0
            assert m.heading_deg == e["heading_deg"]
            assert 5.0 <= e["spreading_s_max"] <= 20.0 and 1.0 <= e["gamma"] <= 3.3
            assert e["swell_tp_s"] >= 1.2 * e["tp_s"] and e["swell_hs_m"] > 0
            assert 30.0 <= abs(e["swell_heading_deg"] - e["heading_deg"]) <= 90.0


def test_no_two_realizations_share_a_frequency_grid():
    comps = [record_components("moderate", r) for r in range(7)]
    for i in range(7):
        for j in range(i + 1, 7):
            assert np.intersect1d(comps[i].omega, comps[j].omega).size == 0


def test_deterministic_and_overrides_fix_the_draw():
    a = synthesize("high", 3, duration=120.0)
    b = synthesize("high", 3, duration=120.0)
    assert a.fingerprint() == b.fingerprint()
    c = synthesize("high", 3, duration=120.0, hs=4.2, tp=11.0, gamma=2.0, heading_deg=150.0)
    e = c.metadata.extra
    assert (e["hs_m"], e["tp_s"], e["gamma"], c.metadata.heading_deg) == (4.2, 11.0, 2.0, 150.0)
    # fixing the wind sea leaves the other draws as they were
    assert e["spreading_s_max"] == a.metadata.extra["spreading_s_max"]
    assert synthesize("high", 3, duration=20.0, spreading_s=7.5).metadata.extra[
        "spreading_s_max"] == 7.5


def test_mitsuyasu_spreading_narrowest_at_the_peak():
    wp = 0.6
    s = mitsuyasu_s(np.array([0.5 * wp, wp, 2 * wp]), wp, 20.0)
    assert s[1] == 20.0 and s[0] == pytest.approx(20.0 / 32) and s[2] == pytest.approx(
        20.0 * 2**-2.5)
    rng = np.random.default_rng(0)
    narrow = sample_cos2s_directions_each(rng, np.full(4000, 20.0))
    broad = sample_cos2s_directions_each(rng, np.full(4000, 2.0))
    # cos^(2s)(theta/2) ~ exp(-s theta^2 / 4) for large s: a normal law of variance 2 / s
    assert np.std(narrow) == pytest.approx(math.sqrt(2.0 / 20.0), rel=0.05)
    assert np.std(broad) > 2.0 * np.std(narrow)
    with pytest.raises(ValueError, match="positive"):
        sample_cos2s_directions_each(rng, np.array([1.0, -1.0]))
    # in a record, the components near the peak are closer to the mean heading than the tail
    c = record_components("moderate", 2)
    meta = synthesize("moderate", 2, duration=10.0, fs=2.0).metadata.extra
    n_wind = meta["n_components"]
    w, off = c.omega[:n_wind], np.angle(np.exp(1j * (c.beta[:n_wind] - math.radians(
        meta["heading_deg"]))))
    wpk = 2 * math.pi / meta["tp_s"]
    near = np.abs(w / wpk - 1) < 0.2
    tail = w / wpk > 2.5
    assert np.std(off[near]) < 0.7 * np.std(off[tail])


def test_engine_without_wander_is_the_exact_component_sum():
    r, el = synthesize("moderate", 1, duration=60.0, sea_ranges=STILL, return_elevation=True)
    c = record_components("moderate", 1, sea_ranges=STILL)
    hull, u = get_hull("ddg51"), 15 * KNOT
    keep = c.omega - c.omega**2 / G * u * np.cos(c.beta) > OMEGA_E_MIN
    H = transfer_functions(c.omega[keep], c.beta[keep], u, hull,
                           r.metadata.extra["roll_damping_equivalent"])
    e = np.exp(1j * np.outer(r.time, H["omega_e"]))
    a = c.amplitude[keep] * np.exp(1j * c.phase[keep])
    for dof, scale in (("heave", 1.0), ("roll", 180 / math.pi), ("pitch", 180 / math.pi)):
        want = (e @ (scale * H[dof] * a)).real
        assert np.max(np.abs(r.displacement(dof) - want)) < 1e-10 * np.std(want)
        want_v = (e @ (scale * 1j * H["omega_e"] * H[dof] * a)).real
        assert np.max(np.abs(r.velocity(dof) - want_v)) < 1e-10 * np.std(want_v)
    assert np.max(np.abs(el - (e @ a).real)) < 1e-10


def test_wander_moves_the_encounter_frequencies_and_stays_continuous():
    r = synthesize("moderate", 0, duration=300.0)
    still = synthesize("moderate", 0, duration=300.0, sea_ranges=STILL)
    h, hs = r.displacement("heave"), still.displacement("heave")
    # same sea, same start: the records agree at first and drift apart as the ship wanders
    assert np.corrcoef(h[:200], hs[:200])[0, 1] > 0.95
    assert np.corrcoef(h[-1000:], hs[-1000:])[0, 1] < 0.8
    # continuous through the chunk edges: second differences at the edges (every 128 samples)
    # are no larger than elsewhere, and the velocity is the displacement's derivative
    for dof in ("heave", "pitch", "roll"):
        x, v = r.displacement(dof), r.velocity(dof)
        d2 = np.abs(np.diff(x, 2))
        edge = d2[np.arange(127, d2.size, 128)]
        assert edge.max() < 1.5 * np.percentile(d2, 99.9), dof
        num = (x[2:] - x[:-2]) * r.fs / 2
        assert np.percentile(np.abs(num - v[1:-1]), 99) < 0.02 * np.std(v), dof
    e = r.metadata.extra
    assert (e["wander_heading_sd_deg"], e["wander_speed_sd_kn"]) == (5.0, 1.5)


def test_short_crested_is_less_narrow_than_long_crested():
    short = synthesize("moderate", 3, fs=5.0)
    long = synthesize("moderate", 3, fs=5.0, sea="long-crested")
    for point in ((-60.0, 0.0),):
        z_s, z_l = short.point_motion(*point).z, long.point_motion(*point).z
        assert _nu(z_s, 5.0) > _nu(z_l, 5.0) + 0.05
    assert short.metadata.extra["n_components_used"] > 400  # wind sea and swell


def test_swell_optional():
    r = synthesize("low", 0, duration=20.0, fs=2.0, sea_ranges=SeaRanges(swell=False))
    assert r.metadata.extra["swell_hs_m"] == 0.0 and r.metadata.extra["n_swell_components"] == 0
    c = record_components("low", 0, sea_ranges=SeaRanges(swell=False))
    assert c.omega.size == 400


def test_equivalent_roll_damping():
    # Gaussian linearisation: zeta = z1 + sqrt(8/pi) sigma b2 / (2 w4)
    assert equivalent_roll_damping(0.05, 2.0, 0.03, 0.6) == pytest.approx(
        0.05 + math.sqrt(8 / math.pi) * 0.03 * 2.0 / 1.2)
    assert equivalent_roll_damping(0.05, 0.0, 1.0, 0.6) == 0.05
    # in a record: above the linear ratio, larger in high seas than in low, in 0.1-0.2 in
    # moderate and high (facts file), and linear when the quadratic term is off
    z = {c: synthesize(c, 3, duration=20.0, fs=2.0).metadata.extra["roll_damping_equivalent"]
         for c in ("low", "moderate", "high")}
    assert 0.07 < z["low"] < z["high"]
    assert 0.08 <= z["moderate"] <= 0.25 and 0.1 <= z["high"] <= 0.25
    lin = dataclasses.replace(get_hull("ddg51"), roll_damping_quadratic=0.0)
    assert synthesize("high", 3, duration=20.0, fs=2.0, hull=lin).metadata.extra[
        "roll_damping_equivalent"] == lin.roll_damping
    # more damping, less roll
    r_lin = synthesize("high", 3, duration=600.0, fs=2.0, hull=lin)
    r_nl = synthesize("high", 3, duration=600.0, fs=2.0)
    assert np.std(r_nl.displacement("roll")) < 0.95 * np.std(r_lin.displacement("roll"))
    with pytest.raises(ValueError, match="quadratic roll damping"):
        dataclasses.replace(get_hull("ddg51"), roll_damping_quadratic=-1.0)


def test_transfer_functions_roll_damping_only_changes_the_response():
    hull = get_hull("ddg51")
    w, b = np.array([0.4, hull.roll_omega, 1.2]), np.radians([90.0, 120.0, 150.0])
    a = transfer_functions(w, b, 7.0, hull)
    c = transfer_functions(w, b, 7.0, hull, hull.roll_damping)
    d = transfer_functions(w, b, 7.0, hull, 0.2)
    assert np.array_equal(a["roll"], c["roll"]) and np.array_equal(a["heave"], d["heave"])
    assert np.all(np.abs(d["roll"]) < np.abs(a["roll"]))


@pytest.mark.parametrize("field, value, msg", [
    ("gamma", (0.5, 2.0), "SeaRanges.gamma"),
    ("tp_ratio", (1.3, 0.8), "SeaRanges.tp_ratio"),
    ("wander_speed_sd_kn", -1.0, "SeaRanges.wander_speed_sd_kn"),
    ("wander_timescale_s", 0.0, "SeaRanges.wander_timescale_s"),
    ("swell", "yes", "SeaRanges.swell"),
    ("swell_gamma", 0.5, "SeaRanges.swell_gamma"),
])
def test_sea_ranges_validation_names_the_field(field, value, msg):
    with pytest.raises(ValueError, match=msg):
        SeaRanges(**{field: value})
    with pytest.raises(ValueError, match="sea_ranges must be a SeaRanges"):
        synthesize(duration=10.0, sea_ranges={"gamma": (1.0, 2.0)})


def test_draw_sea_uses_its_generator_only():
    ss = get_sea_state(5)
    a = draw_sea(np.random.default_rng(1), ss, 135.0, SeaRanges())
    b = draw_sea(np.random.default_rng(1), ss, 135.0, SeaRanges())
    c = draw_sea(np.random.default_rng(2), ss, 135.0, SeaRanges())
    assert a == b and a != c
    fixed = draw_sea(np.random.default_rng(1), ss, 135.0, SeaRanges(), heading_fixed=True)
    assert fixed.heading_deg == 135.0 and fixed.hs_m == a.hs_m
