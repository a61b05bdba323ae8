"""The touchdown solver against hand-computed cases, and the outcome classification.

Also here (the aspects marked `pinned` or `hardening`):

* Pins of the touchdown classification and the solver's sink rate (issue 13). Each test here kills a
  mutation that the rest of the suite let survive: the classification's precedence and its limits at
  equality, and the pitch-rate term of the touchdown sink rate. ``scripts/mutation_test.py`` plants
  them (and more) in a copy of the repository.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from deck_env.approach import ApproachModel, LandingGeometry, LandingLimits
from deck_env.touchdown import (
    BOLTER_OUTCOMES,
    OUTCOMES,
    SAFE_LANDING_OUTCOMES,
    UNSAFE_OUTCOMES,
    TouchdownBatch,
    classify,
    solve_on_samples,
    solve_touchdown,
)

AP = ApproachModel()


V = AP.closure_speed


TAN = math.tan(math.radians(3.5))


RAMP_DX = -10.0


D = np.arange(-18.0, 2.0 + 1e-9, 0.05)  # 20 Hz row from the groove start


def solve(z=0.0, vz=0.0, roll=0.0, pitch=0.0, prate=0.0, d=D, **kw):
    return solve_touchdown(d, z, vz, roll, pitch, prate, approach=AP, ramp_dx=RAMP_DX, **kw)


def test_approach_numbers_from_the_facts_file():
    assert V == pytest.approx(105 * 0.514444)  # 130 kn - 25 kn
    assert AP.sink_rate == pytest.approx(V * TAN)
    assert 3.0 < AP.sink_rate < 3.7  # facts: touchdown sink rate around 12 ft/s


def test_flat_deck_touches_down_at_the_target_on_time():
    td = solve()
    assert td.contact[0]
    assert td.d[0] == pytest.approx(0.0, abs=1e-9)
    assert td.touchdown_x[0] == pytest.approx(0.0, abs=1e-7)
    assert td.sink_rate[0] == pytest.approx(V * TAN)
    assert td.ramp_clearance[0] == pytest.approx(-RAMP_DX * TAN)


@pytest.mark.parametrize("z0", [-1.5, -0.4, 0.3, 0.55])
def test_heave_offset_shifts_touchdown_by_offset_over_tan_glideslope(z0):
    td = solve(z=z0)
    # linear rows: the interpolation is exact (measured errors 0 to 1e-17)
    assert td.touchdown_x[0] == pytest.approx(-z0 / TAN, abs=1e-9)
    assert td.d[0] == pytest.approx(-z0 / (V * TAN), abs=1e-12)
    assert td.ramp_clearance[0] == pytest.approx(-RAMP_DX * TAN - z0, rel=1e-12)


@pytest.mark.parametrize("rate", [-1.0, 0.5, 2.0])
def test_deck_rising_at_a_known_rate(rate):
    z0 = 0.2
    z = z0 + rate * D
    td = solve(z=z, vz=rate)
    d_expect = -z0 / (V * TAN + rate)  # -s d = z0 + rate d
    assert td.d[0] == pytest.approx(d_expect, abs=1e-12)
    assert td.touchdown_x[0] == pytest.approx(V * d_expect, abs=1e-9)
    assert td.sink_rate[0] == pytest.approx(V * TAN + rate, rel=1e-12)


def test_pitched_deck_and_point_velocity():
    # constant pitch p (bow down): the deck at x is z0 - x sin p; -s d = z0 - V d sin p
    p = 1.5
    z0 = 0.3
    td = solve(z=z0, pitch=p)
    sp = math.sin(math.radians(p))
    assert td.touchdown_x[0] == pytest.approx(-z0 / (TAN - sp), abs=1e-9)
    assert td.pitch[0] == pytest.approx(p, rel=1e-12)
    # clearance: deck at the ramp is z0 - ramp_dx sin p
    assert td.ramp_clearance[0] == pytest.approx(-RAMP_DX * TAN - (z0 - RAMP_DX * sp),
                                                 rel=1e-12)
    # pitch rate q: the deck point at x moves up at vz - x cos(p) q
    q = 2.0
    td2 = solve(z=-0.5, pitch=0.0, prate=q)
    x = td2.touchdown_x[0]
    assert td2.sink_rate[0] == pytest.approx(V * TAN - x * math.radians(q), rel=1e-12)


def test_interpolation_between_coarse_samples_is_exact_for_linear_motion():
    d = np.arange(-18.0, 2.01, 0.5)  # contact falls between samples
    z0, rate = 0.37, 0.8
    td = solve(z=z0 + rate * d, vz=rate, d=d)
    assert td.d[0] == pytest.approx(-z0 / (V * TAN + rate), abs=1e-12)


def test_no_contact_and_search_end():
    td = solve(z=-20.0, d_max=2.0)
    assert not td.contact[0]
    assert td.d[0] == pytest.approx(2.0)
    # contact beyond d_max is ignored
    td = solve(z=-1.5 * V * TAN, d_max=1.0)  # would touch at d = 1.5
    assert not td.contact[0]
    td = solve(z=-1.5 * V * TAN, d_max=2.0)
    assert td.contact[0] and td.d[0] == pytest.approx(1.5)


def test_no_contact_aft_of_the_ramp():
    # deck 2 m high: the hook is below the ramp when passing it -> it meets the deck right at
    # the ramp, never on the (non-existent) deck plane aft of it
    td = solve(z=2.0)
    assert td.touchdown_x[0] == pytest.approx(RAMP_DX, abs=V * 0.05)
    assert td.ramp_clearance[0] == pytest.approx(-RAMP_DX * TAN - 2.0)
    # a strongly pitched deck rises far aft, but contact is only counted on the deck
    td = solve(z=0.0, pitch=-3.0)
    assert td.touchdown_x[0] >= RAMP_DX - 1e-9


def test_ramp_not_in_row_gives_nan_clearance():
    d = np.arange(0.0, 2.0, 0.1)  # row starts after the ramp pass (d_r = -0.185 s)
    td = solve(z=0.0, d=d)
    assert math.isnan(td.ramp_clearance[0])


def test_batched_rows_match_single_rows():
    z0 = np.array([[-0.5], [0.0], [0.4]])
    td = solve(z=z0 + 0 * D[None, :], d=np.broadcast_to(D, (3, D.size)))
    for i in range(3):
        single = solve(z=float(z0[i, 0]))
        assert td.touchdown_x[i] == pytest.approx(single.touchdown_x[0])


def _batch(**kw):
    base = dict(d=0.0, touchdown_x=0.0, sink_rate=3.3, roll=0.0, pitch=0.0, ramp_clearance=4.3,
                contact=True, min_clearance=0.0)
    base.update(kw)
    return TouchdownBatch(**{k: np.array([v]) for k, v in base.items()})


LIM = LandingLimits(zone_x_max=10.0)


@pytest.mark.parametrize(
    "kw,outcome",
    [
        ({}, "trap"),
        ({"touchdown_x": 12.0}, "bolter"),
        ({"contact": False, "touchdown_x": 100.0}, "bolter"),
        ({"sink_rate": 7.5}, "hard_landing"),
        ({"ramp_clearance": -0.1}, "ramp_strike"),
        # short of the first wire with the hook above the ramp: a low (1-wire) trap
        ({"touchdown_x": -9.0}, "trap"),
        ({"touchdown_x": -60.0, "ramp_clearance": 3.1}, "trap"),
        # the 10 ft rule: over the ramp by less than 3.05 m is unsafe, but not a strike
        ({"ramp_clearance": 3.0}, "low_ramp_clearance"),
        ({"ramp_clearance": 0.05, "touchdown_x": -60.0}, "low_ramp_clearance"),
        ({"ramp_clearance": 1.0, "contact": False, "touchdown_x": 100.0}, "low_ramp_clearance"),
        ({"roll": 10.5}, "attitude_exceeded"),
        ({"pitch": -10.2}, "attitude_exceeded"),
        ({"touchdown_x": 12.0, "sink_rate": 8.0}, "hard_landing"),  # unsafe beats bolter
        ({"ramp_clearance": float("nan")}, "trap"),
    ],
)
def test_classify(kw, outcome):
    assert OUTCOMES[int(classify(_batch(**kw), LIM)[0])] == outcome


def test_classify_of_one_equals_the_batch_rule():
    """A batch of one (the env's path) and a larger batch classify every row alike, limits
    exactly met, NaN clearances and no-contact rows included."""
    rng = np.random.default_rng(3)
    n = 4000
    cols = dict(
        d=rng.normal(0, 1, n), touchdown_x=rng.choice([-60.0, -9.0, 0.0, 10.0, 12.0], n),
        sink_rate=rng.choice([3.0, LIM.max_sink_rate, 7.5, np.nan], n),
        roll=rng.choice([0.0, LIM.max_roll, -10.5], n),
        pitch=rng.choice([0.0, -LIM.max_pitch, 10.2], n),
        ramp_clearance=rng.choice([4.3, LIM.min_ramp_clearance, 1.0, -0.1, np.nan], n),
        contact=rng.random(n) < 0.8, min_clearance=np.zeros(n))
    batch = TouchdownBatch(**cols)
    codes = classify(batch, LIM)
    # every class occurs (wave_off and touch_and_go are not a pass's)
    assert len(set(codes.tolist())) == 6
    assert [int(classify(batch.row(i), LIM)[0]) for i in range(n)] == codes.tolist()


def test_outcome_sets():
    assert set(OUTCOMES) == SAFE_LANDING_OUTCOMES | UNSAFE_OUTCOMES | {"wave_off",
                                                                      "touch_and_go"}
    assert not SAFE_LANDING_OUTCOMES & UNSAFE_OUTCOMES
    assert BOLTER_OUTCOMES == {"bolter", "touch_and_go"}
    assert "low_ramp_clearance" in UNSAFE_OUTCOMES and "touch_and_go" not in UNSAFE_OUTCOMES


def test_solve_on_samples_matches_direct_solve():
    fs = 20.0
    t = np.arange(0, 100.0, 1 / fs)
    z = 0.4 * np.sin(0.7 * t)
    vz = 0.4 * 0.7 * np.cos(0.7 * t)
    deck = np.stack([z, vz, 0 * t, 0 * t, 0 * t])
    tn = np.array([40.0, 55.5])
    td = solve_on_samples(deck, 0.0, fs, tn, 18.0, 2.0, AP, RAMP_DX)
    for i, tnom in enumerate(tn):
        dd = t - tnom
        m = (dd >= -18.0 - 1e-9) & (dd <= 2.0 + 0.05)
        single = solve(z=z[m], vz=vz[m], d=dd[m], d_max=2.0)
        assert td.d[i] == pytest.approx(single.d[0], abs=1e-9)
    with pytest.raises(ValueError, match="does not fit"):
        solve_on_samples(deck, 0.0, fs, np.array([99.0]), 18.0, 2.0, AP, RAMP_DX)


def test_geometry_validation():
    with pytest.raises(ValueError, match="before the ramp"):
        LandingGeometry(target_x=-60, target_y=0, ramp_x=-50, zone_x_min=-5, zone_x_max=5)
    with pytest.raises(ValueError, match="ramp"):
        LandingGeometry(target_x=-60, target_y=0, ramp_x=-70, zone_x_min=-12, zone_x_max=5)
    with pytest.raises(ValueError, match="span the target"):
        LandingGeometry(target_x=-60, target_y=0, ramp_x=-70, zone_x_min=1, zone_x_max=5)
    with pytest.raises(ValueError, match="finite"):
        LandingGeometry(target_x=float("nan"), target_y=0, ramp_x=-70, zone_x_min=-1,
                        zone_x_max=5)
    g = LandingGeometry.preset("ddg51")
    assert (g.target_x, g.ramp_x, g.zone_x_min, g.zone_x_max) == (-60.0, -70.0, -8.0, 10.0)
    with pytest.raises(ValueError, match="unknown geometry"):
        LandingGeometry.preset("frigate")
    with pytest.raises(ValueError, match="wind_over_deck"):
        ApproachModel(wind_over_deck_kn=140.0)


def test_carrier_geometry_from_the_facts_file():
    g = LandingGeometry.preset("carrier")
    assert g.target_x - g.ramp_x == pytest.approx(70.0)  # facts: about 230 ft past the ramp
    assert g.nominal_ramp_clearance(AP) == pytest.approx(4.3, abs=0.05)  # facts: about 14 ft
    # four wires about 40 ft apart with the target between the 2nd and 3rd
    assert g.zone_x_min == pytest.approx(-1.5 * 12.192) and g.zone_x_max == pytest.approx(18.288)


@pytest.mark.parametrize("seed", range(12))
def test_one_row_path_equals_the_batch_path(seed):
    """The env's single-approach fast path and the batch path give the same touchdown."""
    rng = np.random.default_rng(seed)
    start = rng.choice([-18.0, -0.5, 0.3])  # from the groove, just before or after the ramp
    d = np.arange(start, 2.0 + 0.25, 0.05)
    z = rng.normal(0, 1.0) + rng.uniform(0.2, 1.5) * np.sin(rng.uniform(0.4, 1.2) * d + 1.0)
    vz, roll = np.cos(0.8 * d), rng.normal(0, 3, d.size)
    pitch, prate = 1.5 * np.sin(0.6 * d + rng.uniform(0, 6)), 0.9 * np.cos(0.6 * d)
    height = -AP.sink_rate * d + rng.normal(0, 0.5) + 0.3 * np.sin(0.7 * d)
    sink = AP.sink_rate - 0.21 * np.cos(0.7 * d)
    d_max = [None, 2.0, 0.4][seed % 3]
    one = solve_touchdown(d, z, vz, roll, pitch, prate, approach=AP, ramp_dx=RAMP_DX,
                          d_max=d_max, height=height, sink=sink)
    two = solve_touchdown(np.stack([d, d]), np.stack([z, z]), vz, roll, pitch, prate,
                          approach=AP, ramp_dx=RAMP_DX, d_max=d_max,
                          height=np.stack([height, height]), sink=sink)
    for f in ("d", "touchdown_x", "sink_rate", "roll", "pitch", "ramp_clearance",
              "min_clearance"):  # the same arithmetic: equal to the last bit
        np.testing.assert_array_equal(getattr(one, f), getattr(two, f)[:1], err_msg=f)
    assert one.contact[0] == two.contact[0]
    assert classify(one, LIM)[0] == classify(two, LIM)[0]
    # the default glideslope too
    a = solve_touchdown(d, z, vz, roll, pitch, prate, approach=AP, ramp_dx=RAMP_DX, d_max=2.0)
    b = solve_touchdown(np.stack([d, d]), z, vz, roll, pitch, prate, approach=AP,
                        ramp_dx=RAMP_DX, d_max=2.0)
    np.testing.assert_allclose(a.sink_rate, b.sink_rate[:1], rtol=1e-12)
    np.testing.assert_allclose(a.touchdown_x, b.touchdown_x[:1], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("call", [-17.0, -5.0, -1.7, -0.9, 0.5])
def test_one_row_wave_off_path_equals_the_batch_path(call):
    from deck_env.approach import WaveOffManoeuvre
    from deck_env.touchdown import wave_off_path

    d = np.arange(-18.0, 2.0 + 1e-9, 0.05)
    height = -AP.sink_rate * d + 0.4 * np.sin(0.8 * d)
    sink = AP.sink_rate - 0.32 * np.cos(0.8 * d)
    for mano in (WaveOffManoeuvre(), WaveOffManoeuvre(delay_s=0.0, accel=3.0, max_climb=2.0)):
        h1, s1 = wave_off_path(d, call, height, sink, mano)
        h2, s2 = wave_off_path(np.stack([d, d]), np.array([call, call]), np.stack([height] * 2),
                               np.stack([sink] * 2), mano)
        np.testing.assert_array_equal(h1, h2[0])  # the same arithmetic, to the last bit
        np.testing.assert_array_equal(s1, s2[0])


@pytest.mark.parametrize("seed", range(8))
def test_one_row_path_equals_the_batch_path_exactly_on_the_glideslope(seed):
    """The default path (no ``height``/``sink``): the one-row solve equals the batch's row to
    the last bit, on varied rows, steps and search ends."""
    rng = np.random.default_rng(100 + seed)
    d = np.arange(rng.choice([-18.0, -0.4, 0.2]), 2.25, rng.choice([0.05, 0.1, 1 / 30]))
    z = rng.normal(0, 1.0) + rng.uniform(0.2, 2.0) * np.sin(rng.uniform(0.3, 1.5) * d + 2.0)
    vz, roll = rng.uniform(0, 3) * np.cos(0.8 * d), rng.normal(0, 3, d.size)
    pitch, prate = 2.0 * np.sin(0.5 * d + rng.uniform(0, 6)), np.cos(0.5 * d)
    d_max = [None, 2.0, 0.4, -0.1][seed % 4]
    one = solve_touchdown(d, z, vz, roll, pitch, prate, approach=AP, ramp_dx=RAMP_DX,
                          d_max=d_max)
    two = solve_touchdown(np.stack([d, d]), np.stack([z, z]), vz, roll, pitch, prate,
                          approach=AP, ramp_dx=RAMP_DX, d_max=d_max)
    for f in ("d", "touchdown_x", "sink_rate", "roll", "pitch", "ramp_clearance",
              "min_clearance", "contact"):
        np.testing.assert_array_equal(getattr(one, f), getattr(two, f)[:1], err_msg=f)


@pytest.mark.parametrize("call", [-17.0, -2.0, 0.5, 1.9])
def test_one_row_wave_off_path_from_a_given_start_equals_the_batch_path(call):
    from deck_env.approach import WaveOffManoeuvre
    from deck_env.touchdown import wave_off_path

    d = np.arange(-18.0, 2.0 + 1e-9, 0.05)
    height, sink = -AP.sink_rate * d, np.full(d.size, AP.sink_rate)
    for start in ((np.array([1.3]), np.array([-0.4])), (np.array([-0.2]), np.array([6.0]))):
        mano = WaveOffManoeuvre(delay_s=0.7, accel=1.5, max_climb=5.0)
        h1, s1 = wave_off_path(d, call, height, sink, mano, start=start)
        h2, s2 = wave_off_path(np.stack([d, d]), np.array([call, call]), height, sink, mano,
                               start=tuple(np.repeat(a, 2) for a in start))
        np.testing.assert_array_equal(h1, h2[0])
        np.testing.assert_array_equal(s1, s2[0])


def test_the_gap_and_sink_formulas():
    """The one home of the formulas: the deck under the hook ``x`` m forward of the target is
    ``z - x sin(pitch)``; the relative sink adds the deck point's ``vz - x cos(pitch) pitch'``
    (without ``x``: the point's own height and velocity, the rotorcraft's spot)."""
    from deck_env.touchdown import touchdown_gap, touchdown_sink

    p = math.radians(2.0)
    assert touchdown_gap(1.0, 0.5, 10.0, 2.0) == pytest.approx(1.0 - 0.5 + 10.0 * math.sin(p))
    assert touchdown_gap(1.0, 0.25) == 0.75
    assert touchdown_sink(3.0, 1.0, 10.0, 2.0, 3.0) == pytest.approx(
        3.0 + 1.0 - 10.0 * math.cos(p) * math.radians(3.0))
    assert touchdown_sink(3.0, -0.5) == 2.5
    # one row and the batch path read the same formulas: a pitched, rising deck
    d = np.arange(-1.0, 2.0 + 1e-9, 0.05)
    td = solve_touchdown(d, 0.2, 1.0, 0.0, 2.0, 3.0, approach=AP, ramp_dx=RAMP_DX)
    x = td.touchdown_x[0]
    assert td.sink_rate[0] == pytest.approx(touchdown_sink(AP.sink_rate, 1.0, x, 2.0, 3.0))
    assert td.ramp_clearance[0] == pytest.approx(
        touchdown_gap(-AP.sink_rate * RAMP_DX / V, 0.2, RAMP_DX, 2.0))


# --- pinned: from test_touchdown_pinned.py ----------


PINNED_TAN = AP.tan_glideslope


PINNED_LIM = LandingLimits()  # defaults: sink 7.3 m/s, roll and pitch 10 deg, 10 ft, 4th wire


def _pinned_batch(**kw) -> TouchdownBatch:
    base = dict(d=0.0, touchdown_x=0.0, sink_rate=3.3, roll=0.0, pitch=0.0, ramp_clearance=4.3,
                contact=True, min_clearance=0.0)
    base.update(kw)
    return TouchdownBatch(**{k: np.array([v]) for k, v in base.items()})


def _outcome(**kw) -> str:
    return OUTCOMES[int(classify(_pinned_batch(**kw), PINNED_LIM)[0])]


@pytest.mark.pinned
@pytest.mark.parametrize(
    "kw",
    [
        {"touchdown_x": 0.0},  # the last sample lies inside the zone: still no touchdown
        {"touchdown_x": 3.0, "sink_rate": 9.0},  # no touchdown, so no hard landing
        {"touchdown_x": 3.0, "roll": 12.0, "pitch": -11.0},  # nor an attitude exceedance
        {"touchdown_x": -9.0, "sink_rate": 8.0},  # nor a short hard landing
    ],
)
def test_no_contact_is_a_bolter(kw):
    assert _outcome(contact=False, **kw) == "bolter"
    # the same quantities with contact are not a bolter (the rule, not rule 6, decides)
    assert _outcome(contact=True, **kw) != "bolter"


@pytest.mark.pinned
def test_low_ramp_clearance_beats_no_contact():
    assert _outcome(contact=False, touchdown_x=30.0, ramp_clearance=-0.2) == "ramp_strike"


@pytest.mark.pinned
@pytest.mark.parametrize(
    ("kw", "outcome"),
    [
        # a short touchdown with the hook above the ramp is a 1-wire trap, so the limits
        # decide: rule 3 (hard landing), rule 4 (attitude)
        ({"touchdown_x": -30.0, "sink_rate": 8.0}, "hard_landing"),
        ({"touchdown_x": -30.0, "roll": 11.0}, "attitude_exceeded"),
        ({"touchdown_x": -30.0}, "trap"),
        # rule 3 before rule 4
        ({"sink_rate": 8.0, "pitch": 10.5}, "hard_landing"),
        # rule 4 before rule 5 (long)
        ({"touchdown_x": 19.0, "roll": -11.0}, "attitude_exceeded"),
        # rule 1 before everything, rule 2 before the rest
        ({"ramp_clearance": -0.5, "sink_rate": 8.0, "roll": 11.0}, "ramp_strike"),
        ({"ramp_clearance": 2.5, "sink_rate": 8.0, "roll": 11.0}, "low_ramp_clearance"),
    ],
)
def test_classify_precedence(kw, outcome):
    assert _outcome(**kw) == outcome


@pytest.mark.pinned
def test_precedence_is_per_row_in_a_batch():
    # the same rows in one batch (vectorised masks must not leak between rows)
    rows = [
        dict(ramp_clearance=-0.1, sink_rate=8.0),
        dict(sink_rate=8.0, roll=11.0),
        dict(contact=False, sink_rate=9.0),
        dict(touchdown_x=-30.0),
        dict(ramp_clearance=2.0, sink_rate=8.0),
    ]
    base = dict(d=0.0, touchdown_x=0.0, sink_rate=3.3, roll=0.0, pitch=0.0, ramp_clearance=4.3,
                contact=True, min_clearance=0.0)
    cols = {k: np.array([dict(base, **r)[k] for r in rows]) for k in base}
    codes = classify(TouchdownBatch(**cols), PINNED_LIM)
    assert [OUTCOMES[c] for c in codes] == ["ramp_strike", "hard_landing", "bolter", "trap",
                                            "low_ramp_clearance"]


@pytest.mark.pinned
@pytest.mark.parametrize(
    "kw",
    [
        {"sink_rate": PINNED_LIM.max_sink_rate},
        {"roll": PINNED_LIM.max_roll},
        {"roll": -PINNED_LIM.max_roll},
        {"pitch": PINNED_LIM.max_pitch},
        {"pitch": -PINNED_LIM.max_pitch},
        {"touchdown_x": PINNED_LIM.zone_x_max},
        {"ramp_clearance": PINNED_LIM.min_ramp_clearance},
    ],
)
def test_values_exactly_at_a_limit_are_safe(kw):
    assert _outcome(**kw) == "trap"


@pytest.mark.pinned
@pytest.mark.parametrize(
    ("kw", "outcome"),
    [
        ({"sink_rate": math.nextafter(PINNED_LIM.max_sink_rate, math.inf)}, "hard_landing"),
        ({"roll": math.nextafter(PINNED_LIM.max_roll, math.inf)}, "attitude_exceeded"),
        ({"pitch": -math.nextafter(PINNED_LIM.max_pitch, math.inf)}, "attitude_exceeded"),
        ({"touchdown_x": math.nextafter(PINNED_LIM.zone_x_max, math.inf)}, "bolter"),
        ({"ramp_clearance": math.nextafter(PINNED_LIM.min_ramp_clearance, -math.inf)},
         "low_ramp_clearance"),
        ({"ramp_clearance": math.nextafter(0.0, -math.inf)}, "ramp_strike"),
    ],
)
def test_values_just_past_a_limit_are_not(kw, outcome):
    assert _outcome(**kw) == outcome


@pytest.mark.pinned
@pytest.mark.parametrize(("z0", "p", "q"), [(0.3, 1.2, 2.0), (-0.4, -1.0, -3.0),
                                            (-0.3, 2.0, 1.5)])
def test_sink_rate_includes_the_pitch_rate_term_by_hand(z0, p, q):
    # constant height z0, pitch p and pitch rate q (a frozen snapshot, as a forecast row may
    # be): touchdown where -V tan(gs) d = z0 - V d sin(p), i.e. x = -z0 / (tan(gs) - sin(p)),
    # and the deck point there rises at vz - x cos(p) q (module docstring)
    d = np.arange(-18.0, 2.0 + 1e-9, 0.05)  # the whole groove: the ramp pass inside
    ones = np.ones_like(d)
    args = (d, z0 * ones, 0.0 * ones, 0.0 * ones, p * ones, q * ones)
    b = solve_touchdown(*args, approach=AP, ramp_dx=RAMP_DX, d_max=2.0)
    sink, x, clearance = b.sink_rate[0], b.touchdown_x[0], b.ramp_clearance[0]
    pitch, contact = b.pitch[0], bool(b.contact[0])
    sp = math.sin(math.radians(p))
    x_hand = -z0 / (PINNED_TAN - sp)
    assert contact
    assert x == pytest.approx(x_hand, abs=1e-9)
    assert pitch == pytest.approx(p, rel=1e-12)
    assert sink == pytest.approx(
        V * PINNED_TAN - x_hand * math.cos(math.radians(p)) * math.radians(q), rel=1e-9)
    assert clearance == pytest.approx(-RAMP_DX * PINNED_TAN - (z0 - RAMP_DX * sp), rel=1e-12)


@pytest.mark.pinned
@pytest.mark.parametrize("batch", [False, True], ids=["one-row", "batch"])
def test_min_clearance_includes_the_ramp_pass(batch):
    # a still deck and a hook path lowest over the ramp (0.5 m above it there), then climbing
    # steeply away (a wave-off that clears): no contact, and the ramp pass is the closest point
    d = np.arange(-18.0, 2.0 + 1e-9, 0.05)
    d_r = RAMP_DX / V
    assert np.min(np.abs(d - d_r)) > 0.01  # the ramp pass lies between two samples
    height = 0.5 + 3.0 * np.maximum(d_r - d, 0.0) + 20.0 * np.maximum(d - d_r, 0.0)
    sink = np.where(d < d_r, 3.0, -20.0)
    zero = np.zeros_like(d)
    rows = (d, zero, zero, zero, zero, zero)
    if batch:
        rows = tuple(np.stack([a, a]) for a in rows)
        height, sink = np.stack([height, height]), np.stack([sink, sink])
    b = solve_touchdown(*rows, approach=AP, ramp_dx=RAMP_DX, d_max=2.0, height=height,
                        sink=sink)
    h = height[0] if batch else height
    after = d >= d_r
    assert not b.contact[0]
    assert 0.5 < b.ramp_clearance[0] < h[after].min()  # interpolated at the ramp pass
    assert b.min_clearance[0] == pytest.approx(b.ramp_clearance[0], rel=1e-12)


@pytest.mark.pinned
@pytest.mark.parametrize("batch", [False, True], ids=["one-row", "batch"])
def test_min_clearance_ignores_the_path_aft_of_the_ramp_and_past_the_search(batch):
    # the hook is low (0.2 m) long before the ramp, where there is no deck, and after the end
    # of the search; between, over the deck, it stays at least 1 m up
    d = np.arange(-18.0, 3.0 + 1e-9, 0.05)
    d_r = RAMP_DX / V
    height = np.where(d < d_r - 1.0, 0.2, np.where(d > 2.2, 0.2, 1.0 + (d - d_r) ** 2))
    zero = np.zeros_like(d)
    rows = (d, zero, zero, zero, zero, zero)
    if batch:
        rows = tuple(np.stack([a, a]) for a in rows)
        height = np.stack([height, height])
    b = solve_touchdown(*rows, approach=AP, ramp_dx=RAMP_DX, d_max=2.0, height=height,
                        sink=np.ones_like(height))
    assert not b.contact[0]
    assert b.min_clearance[0] == pytest.approx(1.0, abs=0.01)
