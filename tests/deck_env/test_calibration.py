"""Calibration of the default fixed-wing physics on the test split (the carrier recovery issue):
the ``cvn`` hull under the carrier geometry in its long-period "moderate" sea. Always land is
unsafe on 10-40 % of approaches, 5-35 % of passes are under the 10 ft minimum, the deck at the
ramp moves 0.5-2.5 m RMS, and the oracle (the true future of deck and aircraft) is unsafe on at
most 1 % of its landings. The limits are the facts file's or marked assumed, not tuned to these
bands. The DDG-51 proxy on the same geometry is the labelled stress test: its ramp moves more.
"""

from __future__ import annotations

import gymnasium as gym
import pytest

import deck_env
from deck_env.benchmark.calibration import always_land, oracle_episodes
from deck_env.motion import conditions_for


@pytest.fixture(scope="module")
def envs():
    return {c: gym.make("DeckLanding-v0", split="test", conditions=(c,), predictor="none",
                        use_cache=False)
            for c in ("low", "moderate", "high")}


@pytest.fixture(scope="module")
def stats(envs):
    """``always_land`` of each condition, computed once for the module."""
    return {c: always_land(e.unwrapped) for c, e in envs.items()}


@pytest.fixture(scope="module")
def default_stats(stats):
    return stats["moderate"]


def test_the_default_is_the_carrier_hull_in_its_moderate_sea():
    cfg = deck_env.DeckLandingConfig()
    assert (cfg.hull, cfg.geometry, cfg.conditions) == ("cvn", "carrier", ("moderate",))
    assert conditions_for("cvn")["moderate"].tp_range_s == (12.0, 16.0)


@pytest.mark.slow
def test_always_land_is_unsafe_on_10_to_40_percent_in_the_default_condition(default_stats):
    assert 0.10 <= default_stats["unsafe"] <= 0.40, default_stats["rates"]
    assert default_stats["rates"]["wave_off"] == 0.0
    assert default_stats["rates"]["touch_and_go"] == 0.0  # only a wave-off can touch and go


@pytest.mark.slow
def test_5_to_35_percent_of_default_passes_are_under_10_ft(default_stats):
    assert 0.05 <= default_stats["below_10ft"] <= 0.35, default_stats["rates"]
    # the 10 ft rule is its own outcome, distinct from a strike, and the commoner of the two
    assert default_stats["rates"]["low_ramp_clearance"] > default_stats["rates"]["ramp_strike"]


@pytest.mark.slow
def test_default_ramp_motion_is_fleet_like_and_the_ddg_proxy_moves_more(default_stats):
    assert 0.5 <= default_stats["ramp_rms_m"] <= 2.5
    ddg = gym.make("DeckLanding-v0", split="test", hull="ddg51", predictor="none",
                   use_cache=False)
    assert always_land(ddg.unwrapped)["ramp_rms_m"] > default_stats["ramp_rms_m"]


@pytest.mark.slow
def test_unsafe_rates_rise_with_the_condition(stats):
    rates = {c: s["unsafe"] for c, s in stats.items()}
    assert rates["low"] < rates["moderate"] < rates["high"] < 0.6, rates


@pytest.mark.slow
def test_every_deck_contact_class_occurs_in_some_condition(stats):
    rates = {c: s["rates"] for c, s in stats.items()}
    for outcome in ("trap", "bolter", "ramp_strike", "low_ramp_clearance"):
        assert max(r[outcome] for r in rates.values()) >= 0.005, (outcome, rates)


@pytest.mark.slow
def test_median_realised_ramp_clearance_in_low_seas_is_the_nominal_4_3_m(stats):
    assert 3.9 <= stats["low"]["median_ramp_clearance_m"] <= 4.6


@pytest.mark.slow
def test_oracle_is_unsafe_on_at_most_1_percent_of_its_landings(envs):
    o = oracle_episodes(envs["moderate"], 200)
    assert o["landings"] > 150
    assert o["unsafe"] <= 0.01, o
    assert o["wave_offs"] > 0.1 * o["landings"]  # it does need to wave off in this condition
