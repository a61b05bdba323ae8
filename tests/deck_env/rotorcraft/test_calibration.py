"""Calibration of DeckLandingRotorcraft-v0's defaults on the test split (issue 15): in the default
condition a land-now call at the first hover moment is unsafe on 10-40 % of attempts, the oracle
(landing exactly when the true future says the landing will be secured) is unsafe on at most 2 %
of its landings, low seas are benign, and every unsafe outcome class occurs. The parameters are
the facts' illustrative ones, not tuned to these bands (the env docstring's "Calibration").

They were calibrated on the long-crested sea with the facts' illustrative recovery (a fixed
4.5 m hover, 0.9 m/s descent, 120 s budget, no cost of time: :data:`FACTS`), so these bands are
pinned there (``sea="long-crested"``, noise-free); the short-crested sea's rates vary with each
record's drawn sea (docs/benchmarks/rotorcraft/decisions.md), and its test checks that they rise
with the condition. The env's defaults differ (the ``high`` sea, the hover set by the sea,
1.2 m/s, 60 s, a cost of time): their own test is the last one here."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from deck_env.rotorcraft import OUTCOMES, UNSAFE_OUTCOMES

SEEDS = range(1_000_000, 1_000_300)  # agents.evaluation.TEST_SEEDS[:300]
#: The facts' illustrative recovery the bands were calibrated with (not the env's defaults).
FACTS = dict(hover_height_m=4.5, descent_rate=0.9, hover_budget_s=120.0, reward_per_second=0.0)


@pytest.fixture(scope="module")
def envs():
    return {c: gym.make("DeckLandingRotorcraft-v0", split="test", conditions=(c,),
                        predictor="none", use_cache=False, sea="long-crested", sensor_noise=0,
                        **FACTS)
            for c in ("low", "moderate", "high")}


def first_hover_outcomes(env):
    out = []
    for seed in SEEDS:
        _, info = env.reset(seed=seed)
        while True:
            _, _, term, trunc, info = env.step(int(info["phase"] == "hover"))
            if term or trunc:
                out.append(info["outcome"])
                break
    return out


def unsafe_share(outcomes):
    return float(np.mean([o in UNSAFE_OUTCOMES for o in outcomes]))


@pytest.mark.slow
def test_landing_at_the_first_hover_moment_is_unsafe_on_10_to_40_percent(envs):
    out = first_hover_outcomes(envs["moderate"])
    assert all(o in OUTCOMES for o in out) and "timeout" not in out
    assert 0.10 <= unsafe_share(out) <= 0.40, {o: out.count(o) for o in set(out)}
    assert unsafe_share(first_hover_outcomes(envs["low"])) < 0.02


@pytest.mark.slow
def test_short_crested_default_first_hover_unsafe_share_rises_with_the_condition():
    share = {c: unsafe_share(first_hover_outcomes(gym.make(
        "DeckLandingRotorcraft-v0", split="test", conditions=(c,), predictor="none",
        use_cache=False, **FACTS))) for c in ("low", "moderate", "high")}
    assert share["low"] <= share["moderate"] < share["high"], share
    assert share["high"] > 0.05, share


@pytest.mark.slow
def test_the_oracle_is_unsafe_on_at_most_2_percent_of_its_landings(envs):
    env = envs["moderate"]
    u = env.unwrapped
    landings = unsafe = 0
    for seed in SEEDS:
        env.reset(seed=seed)
        while True:
            a = int(u.land_allowed() and u.oracle_outcome() == "secured")
            _, _, term, trunc, info = env.step(a)
            out = info["outcome"]
            if out is not None and out not in ("aborted", "timeout"):
                landings += 1
                unsafe += out in UNSAFE_OUTCOMES
            if term or trunc:
                break
    assert landings >= 290  # it lands (no timeouts to speak of)
    assert unsafe / landings <= 0.02, (landings, unsafe)


@pytest.mark.slow
def test_every_unsafe_outcome_occurs_in_some_condition(envs):
    codes = {c: np.concatenate([e.unwrapped.land_now_outcomes(i)[1]
                                for i in range(len(e.unwrapped.records))])
             for c, e in envs.items()}
    landing_unsafe = UNSAFE_OUTCOMES - {"hover_contact"}  # the deck rising to the hover: no call
    for name in landing_unsafe:
        code = OUTCOMES.index(name)
        assert max(np.mean(v == code) for v in codes.values()) >= 0.005, name
    # land-now calls at every decision time: safe in low seas, worse as the sea grows
    share = {c: np.mean(np.isin(v, [OUTCOMES.index(o) for o in landing_unsafe]))
             for c, v in codes.items()}
    assert share["low"] < share["moderate"] < share["high"]
