"""The forecast spec's cache key (:meth:`deck_env.grid.ForecastSpec.key_dict`) and a record's
table key (:meth:`deck_env.forecasts.ForecastCache.key`): every setting the tables depend on is
in the key, so two settings never share a cache file."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers the envs)
from deck_env.forecasts import ForecastCache, forecast_source
from deck_env.grid import make_grid
from deck_env.motion.record import MotionRecord


def _record(duration=120.0, heave=0.0):
    t = np.arange(int(duration * 20) + 1) / 20.0
    return MotionRecord(t, {"heave": heave + 0.1 * np.sin(0.5 * t), "roll": np.zeros_like(t),
                            "pitch": np.zeros_like(t)},
                        metadata={"source": "test", "condition": "moderate"})


@pytest.fixture(scope="module")
def spec():
    env = gym.make("DeckLanding-v0", records=[_record()], predictor="none", use_cache=False,
                   history_s=50.0).unwrapped
    return env.forecast_spec


def _changed(spec, setting):
    """``spec`` with ``setting`` (a key of its key dict) changed."""
    r = dataclasses.replace
    a, m, g = spec.approach, spec.manoeuvre, spec.geometry
    change = {
        "window_s": lambda: r(spec, window_s=spec.window_s - 10.0),
        "history_s": lambda: r(spec, history_s=spec.history + 10.0),
        "channels": lambda: r(spec, channels="heave"),
        "forecast_dt": lambda: r(spec, forecast_dt=spec.forecast_dt / 2),
        "lead_times_s": lambda: r(spec, lead_times_s=(*spec.lead_times_s, 20.0)),
        "decision_dt": lambda: r(spec, decision_dt=spec.decision_dt * 2),
        "groove_time_s": lambda: r(spec, groove_time_s=spec.groove_time_s + 1.0),
        "late_s": lambda: r(spec, late_s=spec.late_s + 1.0),
        "approach": lambda: r(spec, approach=r(a, glideslope_deg=a.glideslope_deg + 0.5)),
        "wave_off": lambda: r(spec, manoeuvre=r(m, delay_s=m.delay_s + 0.5)),
        "target": lambda: r(spec, geometry=r(g, target_x=g.target_x + 1.0)),
        "update_every": lambda: r(spec, update_every=spec.update_every + 1),
    }
    return change[setting]()


@pytest.mark.parametrize("setting", sorted(
    ["window_s", "history_s", "channels", "forecast_dt", "lead_times_s", "decision_dt",
     "groove_time_s", "late_s", "approach", "wave_off", "target", "update_every"]))
def test_every_setting_of_the_spec_is_in_its_key(spec, setting):
    base = spec.key_dict()
    other = _changed(spec, setting).key_dict()
    assert other != base
    assert other[setting] != base[setting]  # under its own name
    assert {k for k in base if base[k] != other[k]} == {setting}


def test_a_records_table_key_holds_the_record_the_grid_and_the_source(spec, tmp_path):
    cache = ForecastCache(tmp_path)
    rec = _record()
    grid = make_grid(rec, spec)
    src = forecast_source("persistence")
    path, key = cache.key(rec, src, spec, grid)
    assert cache.key(rec, src, spec, grid) == (path, key)  # stable
    other_rec = _record(heave=0.5)  # the same grid, another record
    assert make_grid(other_rec, spec) == grid
    other_grid = dataclasses.replace(grid, last_start=grid.last_start - 1)
    others = [cache.key(other_rec, src, spec, grid), cache.key(rec, src, spec, other_grid),
              cache.key(rec, forecast_source("none"), spec, grid)]
    for p, k in others:
        assert p != path and k != key
