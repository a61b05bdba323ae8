"""deck_env.rotorcraft.config: the recovery's settings refused before the env allocates what they
ask for (issue 25: ``descent_rate=1e-8`` allocated a 108 GiB lead grid before any check)."""

from __future__ import annotations

import re
import tracemalloc

import gymnasium as gym
import numpy as np
import pytest

from deck_env.motion.record import MotionRecord
from deck_env.rotorcraft.config import RotorcraftConfig

FS = 20.0
ID = "DeckLandingRotorcraft-v0"


def _record(duration=300.0) -> MotionRecord:
    t = np.arange(int(duration * FS) + 1) / FS
    return MotionRecord(t, {"heave": 0.4 * np.sin(0.6 * t), "roll": np.sin(0.5 * t),
                            "pitch": 0.5 * np.sin(0.7 * t)},
                        metadata={"source": "test", "condition": "moderate", "realization": 0})


@pytest.fixture(scope="module")
def records():
    return [_record()]


def kwargs(recs, **kw):
    return dict(dict(records=recs, predictor="none", use_cache=False, history_s=50.0), **kw)


@pytest.mark.parametrize("rate", [1e-8, 1e-5, 1e-12, 1e-300, 5e-324])
def test_a_descent_too_slow_to_hold_in_memory_is_refused_naming_descent_rate(records, rate):
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=re.escape(f"descent_rate={rate:g} m/s")) as err:
            RotorcraftConfig(**kwargs(records, descent_rate=rate))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 16 * 2**20  # before anything is allocated (it asked for up to 1e300 GiB)
    if rate == 5e-324:  # the descent time overflows to inf: no episode at all
        assert str(err.value).startswith("these settings give no finite episode: ")
    else:
        assert "before any table is computed, more than the limit of 4 GiB " \
               "(deck_env.grid.MAX_MEMORY_BYTES)" in str(err.value)
    with pytest.raises(ValueError, match="descent_rate"):
        gym.make(ID, **kwargs(records, descent_rate=rate))


@pytest.mark.parametrize("kw,name", [
    (dict(descent_floor_m=1e10), "descent_floor_m 1e+10 m"),
    (dict(hover_height_m=1e12), "hover_height_m 1e+12 m"),
    (dict(reaction_latency_s=1e9), "reaction_latency_s 1e+09 s"),
    (dict(hover_budget_s=1e11), "hover_budget_s=1e+11 s"),
    (dict(approach_time_s=1e308), "approach_time_s=1e+308 s"),
])
def test_other_recovery_lengths_are_bounded_naming_the_setting(records, kw, name):
    with pytest.raises(ValueError, match=re.escape(name)):
        RotorcraftConfig(**kwargs(records, **kw))


def test_a_slow_descent_is_refused_before_the_env_builds_its_lead_grid(records, monkeypatch):
    # below the limit the old order built the lead grid and then refused the record as too
    # short, naming no setting; the floor names the descent first
    import deck_env.grid as grid

    monkeypatch.setattr(grid, "MAX_MEMORY_BYTES", 8 * 2**20)
    with pytest.raises(ValueError, match=r"GiB.*descent_rate=0\.05 m/s"):
        gym.make(ID, **kwargs(records, descent_rate=0.05))


def test_the_defaults_pass_the_settings_floor_with_room(records):
    from deck_env.grid import MAX_MEMORY_BYTES

    cfg = RotorcraftConfig()
    assert 0 < cfg.check_recovery_memory(cfg.model(), cfg.limits()) < MAX_MEMORY_BYTES / 20
    env = gym.make(ID, **kwargs(records))
    assert env.unwrapped.config.descent_rate == 1.2
    env.close()
