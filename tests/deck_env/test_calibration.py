"""Calibration of the default physics on the test split (issue 11): in the default condition an
always-land policy is unsafe on 10-40 % of approaches, every outcome class occurs on at least
0.5 % of approaches in some condition, the oracle (the true future of deck and aircraft) is
unsafe on at most 2 % of its landings, and the median realised hook-to-ramp clearance in low
seas is at least 3 m. The limits are the facts file's, not tuned to these bands.

The approach and touchdown physics were calibrated on the long-crested sea (issue 11), so these
bands are pinned there (``sea="long-crested"``, noise-free). The short-crested default draws
each record's own sea, and its rates vary from record to record (docs/benchmarks/env.md has
them); its test below checks what holds whatever the draw: unsafe rates rise with the
condition."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import deck_env
from deck_env.touchdown import OUTCOMES


@pytest.fixture(scope="module")
def envs():
    return {c: gym.make("DeckLanding-v0", split="test", conditions=(c,), predictor="none",
                        use_cache=False, sea="long-crested", sensor_noise=0)
            for c in ("low", "moderate", "high")}


def always_land_rates(env):
    u = env.unwrapped
    codes = np.concatenate([u.approach_outcomes(i, seed=i)[1] for i in range(len(u.records))])
    return {o: float(np.mean(codes == i)) for i, o in enumerate(OUTCOMES)}


def test_always_land_is_unsafe_on_10_to_40_percent_in_the_default_condition(envs):
    default = deck_env.DeckLandingConfig().conditions
    assert default == ("moderate",)
    rates = always_land_rates(envs["moderate"])
    unsafe = sum(rates[o] for o in deck_env.UNSAFE_OUTCOMES)
    assert 0.10 <= unsafe <= 0.40, rates
    assert rates["wave_off"] == 0.0


def test_short_crested_default_unsafe_rates_rise_with_the_condition():
    rates = {}
    for c in ("low", "moderate", "high"):
        env = gym.make("DeckLanding-v0", split="test", conditions=(c,), predictor="none",
                       use_cache=False)
        r = always_land_rates(env)
        rates[c] = sum(r[o] for o in deck_env.UNSAFE_OUTCOMES)
    assert rates["low"] < 0.02 < rates["moderate"] < rates["high"] < 0.6, rates


def test_every_outcome_class_occurs_in_some_condition(envs):
    rates = {c: always_land_rates(e) for c, e in envs.items()}
    for outcome in ("trap", "bolter", "hard_landing", "ramp_strike", "attitude_exceeded"):
        assert max(r[outcome] for r in rates.values()) >= 0.005, (outcome, rates)


def test_median_realised_ramp_clearance_in_low_seas_is_at_least_3_m(envs):
    u = envs["low"].unwrapped
    clearance = np.concatenate([u.scenario(i).truth.ramp_clearance
                                for i in range(len(u.records))])
    assert np.median(clearance) >= 3.0


def test_oracle_is_unsafe_on_at_most_2_percent_of_its_landings(envs):
    from deck_env.benchmark.calibration import oracle_episodes

    o = oracle_episodes(envs["moderate"], 200)
    assert o["landings"] > 150
    assert o["unsafe"] <= 0.02, o
    assert o["wave_offs"] > 0.1 * o["landings"]  # it does need to wave off in this condition
