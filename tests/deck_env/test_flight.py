"""Pins of the approach as flown (issue 13): the aircraft's tracking error (a stationary damped
oscillator from its first sample), the dispersed path it gives, and the wave-off flown from that
path. Each test kills a bug ``scripts/mutation_test.py`` plants that the rest of the suite let
survive."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers DeckLanding-v0)
from deck_env.approach import (
    Aircraft,
    AircraftDispersion,
    ApproachModel,
    LandingLimits,
    WaveOffManoeuvre,
)
from deck_env.flight import ApproachFlight, fly_approach, wave_off
from deck_env.motion.record import MotionRecord
from deck_env.touchdown import OUTCOMES, WAVE_OFF, classify, solve_touchdown

AP = ApproachModel()
W0 = AP.sink_rate
LIM = LandingLimits()
MANOEUVRE = WaveOffManoeuvre()  # 1 s delay, 2 m/s^2, 5 m/s (facts, "Wave-off manoeuvre")
RAMP_DX = -70.0  # the carrier preset: the ramp 70 m aft of the target
LATE_S = 2.0


# -- the tracking error: AircraftDispersion.sample ---------------------------------------------


def _oscillator_correlation(tau: float, period_s: float, zeta: float) -> float:
    """Autocorrelation of a damped oscillator driven by white noise at lag ``tau`` [s]."""
    w = 2.0 * math.pi / period_s
    wd = w * math.sqrt(1.0 - zeta * zeta)
    return math.exp(-zeta * w * tau) * (math.cos(wd * tau)
                                        + zeta / math.sqrt(1.0 - zeta * zeta) * math.sin(wd * tau))


@pytest.fixture(scope="module")
def tracking_error():
    fs = 20.0
    e, rate = AircraftDispersion().sample(np.random.default_rng(0), 8000, 200, fs)
    return e, rate, fs


def test_tracking_error_has_its_standard_deviation_from_the_first_sample_on(tracking_error):
    e, _, _ = tracking_error
    sd = e.std(axis=0)
    # 8000 realisations: the sample sd is within about 0.8 % of the true one (1 sigma)
    for i in (0, 1, 2, 3, 10, 199):
        assert sd[i] == pytest.approx(0.5, rel=0.04), i


def test_tracking_error_is_correlated_like_the_damped_oscillator_from_its_start(tracking_error):
    e, _, fs = tracking_error
    for start in (0, 100):  # the start is drawn stationary: its correlations are the same
        for lag in (1, 20, 40):
            c = np.corrcoef(e[:, start], e[:, start + lag])[0, 1]
            assert c == pytest.approx(_oscillator_correlation(lag / fs, 4.0, 0.7), abs=0.03), (
                start, lag)


def test_tracking_error_rate_is_per_second(tracking_error):
    e, rate, fs = tracking_error
    # the docstring's figure: sd of the rate about omega * sd = 2 pi / 4 * 0.5 = 0.79 m/s
    assert rate.std() == pytest.approx(2.0 * math.pi / 4.0 * 0.5, rel=0.05)
    np.testing.assert_allclose(rate[:, 1:], np.diff(e, axis=1) * fs, rtol=1e-9, atol=1e-12)


# -- the dispersed path: fly_approach ----------------------------------------------------------


def _still_env(**kw):
    t = np.arange(int(400.0 * 20.0) + 1) / 20.0
    zero = np.zeros_like(t)
    rec = MotionRecord(t, {"heave": zero, "roll": zero, "pitch": zero},
                       metadata={"source": "test", "condition": "moderate"})
    return gym.make("DeckLanding-v0", records=[rec], predictor="none", use_cache=False,
                    pattern_time_s=60.0, history_s=50.0, **kw).unwrapped


def test_the_flown_path_is_the_glideslope_plus_the_tracking_error():
    u = _still_env(glidepath_sd_m=0.5)
    s = u.scenario(0)
    f = fly_approach(s, s.start_at(60.0), u.aircraft, np.random.default_rng(3))
    fs = s.grid.fs
    w0 = u.approach.sink_rate
    assert f.deviation.std() > 0.05  # the error is there
    # height: the glideslope plus the error (+ high); sink rate: the glideslope's minus the
    # error's rate of climb, i.e. the backward derivative of the height (+ down)
    np.testing.assert_allclose(f.height, -w0 * f.d + f.deviation, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.sink[1:], -np.diff(f.height) * fs, rtol=1e-9, atol=1e-9)
    # on a still deck the hook touches down where its height crosses 0
    i = int(np.argmax(f.height <= 0.0))
    assert f.d[i - 1] <= f.touchdown.d[0] <= f.d[i]


# -- the wave-off from the dispersed path: flight.wave_off -------------------------------------


def _still_flight(offset_m: float) -> ApproachFlight:
    """An approach over a still deck flown ``offset_m`` above the glideslope all the way."""
    d = np.arange(-18.0, LATE_S + 1e-9, 0.05)
    rows = tuple(np.zeros_like(d) for _ in range(5))
    height = -W0 * d + offset_m
    sink = np.full_like(d, W0)
    td = solve_touchdown(d, *rows, approach=AP, ramp_dx=RAMP_DX, d_max=LATE_S, height=height,
                         sink=sink)
    return ApproachFlight(k_start=0, t_nominal=0.0, d=d, rows=rows, height=height, sink=sink,
                          deviation=np.full_like(d, offset_m), deviation_rate=np.zeros_like(d),
                          touchdown=td, code=int(classify(td, LIM)[0]))


def _wave_off(flight: ApproachFlight, d_call: float):
    return wave_off(flight, d_call, Aircraft(AP, RAMP_DX, LIM, MANOEUVRE, AircraftDispersion(),
                                             LATE_S))


@pytest.mark.parametrize(
    ("offset_m", "d_call", "outcome"),
    [
        # on the glideslope (test_env.py by hand): the lowest point is h0 - w0^2 / (2 a) with
        # h0 = w0 (-d_call - 1) + offset; the wave-off clears only above the 1 m margin
        (0.0, -2.5, "wave_off"),  # lowest 2.23 m
        (1.5, -2.0, "wave_off"),  # 1.5 m high: lowest 2.08 m
        (0.0, -2.0, "near"),  # lowest 0.58 m: no contact, inside the margin: a touch-and-go
        (1.5, -1.5, "near"),  # h0 = 3.15 m, lowest 0.43 m
        (0.0, -1.5, "contact"),
        (-1.0, -2.0, "contact"),  # 1 m low: h0 = 2.30 m, lowest -0.42 m: it touches
    ],
)
def test_the_wave_off_is_flown_from_the_aircraft_path(offset_m, d_call, outcome):
    res = _wave_off(_still_flight(offset_m), d_call)
    h0 = W0 * (-d_call - MANOEUVRE.delay_s) + offset_m
    lowest = h0 - W0 * W0 / (2.0 * MANOEUVRE.accel)  # the hand computation
    assert {"wave_off": lowest > MANOEUVRE.margin_m, "near": 0 < lowest < MANOEUVRE.margin_m,
            "contact": lowest < 0}[outcome]
    if outcome == "wave_off":
        assert res.code == WAVE_OFF and not res.touched and res.d_resolved == d_call
        return
    # never a trap: a wave-off that meets the deck in the wires, or comes within the margin of
    # it, is a touch-and-go (costed as a bolter)
    assert OUTCOMES[res.code] == "touch_and_go"
    assert res.touched == (outcome == "contact")
    assert res.d_resolved == pytest.approx(float(res.touchdown.d[0]))
    if outcome == "contact":
        assert res.touchdown.min_clearance[0] <= 0.0
        assert res.d_resolved > d_call + MANOEUVRE.delay_s
    else:
        assert res.touchdown.min_clearance[0] == pytest.approx(lowest, abs=0.02)


def test_the_aircraft_carries_the_envs_approach_parameters():
    u = _still_env()
    a = u.aircraft
    assert (a.approach, a.limits, a.manoeuvre, a.dispersion) == (
        u.approach, u.limits, u.manoeuvre, u.dispersion)
    assert a.ramp_dx == u.geometry.ramp_dx and a.late_s == u.config.touchdown_search_s
    assert a.approach.groove_time_s == u.config.groove_time_s
    assert a.ramp_time == -u.ramp_time_to_go
