"""The house's shape, tested on public objects: one read-only scenario per record, forecast
sources, dict observations in the layout's order, the env docstring's table from the layout,
rendering from a snapshot."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import FlattenObservation

import deck_env
from deck_env.env import DeckLandingEnv
from deck_env.forecasts import (
    NoForecasts,
    OracleForecasts,
    PredictorForecasts,
    forecast_source,
)
from deck_env.motion.record import MotionRecord
from predictor import ARPredictor

FS = 20.0


def sea_record(duration=240.0, seed=0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    ph = rng.uniform(0, 2 * np.pi, 3)
    return MotionRecord(
        t, {"heave": 0.6 * np.sin(0.6 * t + ph[0]) + 0.3 * np.sin(0.9 * t),
            "roll": 1.2 * np.sin(0.5 * t + ph[1]), "pitch": 0.9 * np.sin(0.7 * t + ph[2])},
        metadata={"source": "test", "condition": "moderate", "realization": seed},
    )


@pytest.fixture(scope="module")
def recs():
    return [sea_record(seed=0), sea_record(seed=1)]


@pytest.mark.parametrize("predictor", ["persistence", "oracle", "none"])
def test_flattened_dict_observations_equal_the_flat_ones(recs, predictor):
    kw = dict(records=recs, predictor=predictor, use_cache=False)
    flat = gym.make("DeckLanding-v0", **kw)
    wrapped = FlattenObservation(gym.make("DeckLanding-v0", obs_mode="dict", **kw))
    assert wrapped.observation_space == flat.observation_space
    lay = flat.unwrapped.layout
    # the Dict space keeps the layout's order (a plain dict would be sorted by Gymnasium)
    assert tuple(wrapped.unwrapped.observation_space.spaces) == lay.names
    for seed in (0, 5):
        o1, _ = flat.reset(seed=seed)
        o2, _ = wrapped.reset(seed=seed)
        for _ in range(20):
            np.testing.assert_array_equal(o1, o2)
            d1, d2 = lay.decode(o1), lay.decode(o2)
            for name in lay.names:
                np.testing.assert_array_equal(d1[name], d2[name])
            o1, _, t1, tr1, _ = flat.step(0)
            o2, _, t2, tr2, _ = wrapped.step(0)
            if t1 or tr1:
                break


def test_env_docstring_table_is_the_layout(recs):
    env = gym.make("DeckLanding-v0", records=recs, predictor="none", use_cache=False)
    table = env.unwrapped.layout.markdown_table()
    doc_lines = [line.strip() for line in DeckLandingEnv.__doc__.splitlines()]
    start = doc_lines.index(table.splitlines()[0])
    assert doc_lines[start : start + len(table.splitlines())] == table.splitlines()
    assert "CONTRACTS.md" not in DeckLandingEnv.__doc__


def test_scenario_is_built_once_and_read_only(recs):
    env = gym.make("DeckLanding-v0", records=recs, predictor="persistence", use_cache=False)
    u = env.unwrapped
    s = u.scenario(1)
    assert u.scenario(1) is s and s.index == 1 and s.record is u.records[1]
    for a in (s.deck, s.codes, s.current, s.truth.d, s.forecasts.pred, s.observed.fc_lead):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[(0,) * a.ndim] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.record = None
    # the filled clearance: no NaN left in the physical tables the scenario hands out
    assert np.isfinite(s.forecasts.pred).all()
    # reset only picks a start: the same scenario object serves every episode on the record
    env.reset(seed=0, options={"record": 1})
    assert env.unwrapped.snapshot().scenario is s


def test_snapshot_follows_the_episode(recs):
    env = gym.make("DeckLanding-v0", records=recs, predictor="oracle", use_cache=False)
    obs, info = env.reset(seed=3)
    snap = env.unwrapped.snapshot()
    assert snap.time_s == info["time_s"] and snap.step == 0 and snap.approach == 1
    assert snap.observation["deck_z"] == pytest.approx(env.unwrapped.layout.decode(obs)["deck_z"])
    _, _, _, _, info = env.step(0)
    snap2 = env.unwrapped.snapshot()
    assert snap2.step == 1 and snap2.time_s == info["time_s"]
    assert snap.step == 0  # snapshots are values, not views
    with pytest.raises(dataclasses.FrozenInstanceError):
        snap2.step = 5


def test_forecast_sources_from_settings():
    assert isinstance(forecast_source("oracle"), OracleForecasts)
    assert isinstance(forecast_source("none"), NoForecasts)
    s = forecast_source("sine")
    assert isinstance(s, PredictorForecasts) and s.name == "sine" and s.live and s.cached
    assert s.predictor.mode == "fast"
    assert forecast_source("sine-paper").predictor.mode == "paper"
    custom = forecast_source(ARPredictor(order=30))
    assert custom.name == "custom" and custom.identity()["params"]["order"] == 30
    assert forecast_source(custom) is custom
    assert not OracleForecasts().live and not OracleForecasts().cached
    with pytest.raises(ValueError, match="unknown predictor"):
        forecast_source("crystal-ball")
    with pytest.raises(ValueError, match="instantiate it"):
        forecast_source(ARPredictor)


def test_forecast_sources_say_what_they_are_and_are_immutable(monkeypatch):
    oracle, none, ar = (forecast_source(n) for n in ("oracle", "none", "ar"))
    assert oracle.sees_truth and oracle.exact and oracle.has_forecast
    assert not none.has_forecast and not none.sees_truth and not none.exact
    assert not (ar.sees_truth or ar.exact) and ar.has_forecast and ar.shrink
    assert ar.history_s == 600.0 and ar.code_class is ARPredictor
    assert not forecast_source("ar-raw").shrink
    with pytest.raises(AttributeError, match="immutable"):
        ar.shrinkage = object()
    shrunk = ar.with_shrinkage("weights")
    assert shrunk is not ar and shrunk.shrinkage == "weights" and ar.shrinkage is None
    assert forecast_source("mean").with_shrinkage("weights").shrinkage is None  # not shrunk
    # a config builds its source once; the built-ins' history needs no predictor instance
    cfg = deck_env.DeckLandingConfig(predictor="ar")
    assert cfg.forecast_source() is cfg.forecast_source()
    import functools

    from deck_env.forecasts import sources

    built, init = [], ARPredictor.__init__

    @functools.wraps(init)
    def counting(self, *args, **kwargs):
        built.append(self)
        init(self, *args, **kwargs)

    monkeypatch.setattr(ARPredictor, "__init__", counting)
    sources._named_history_s.cache_clear()
    assert sources.builtin_history_s(50.0) == 600.0 and not built


@pytest.mark.parametrize("predictor", ["oracle", "none"])
def test_live_mode_needs_a_real_time_predictor(recs, predictor):
    with pytest.raises(ValueError, match="forecast_mode='live' needs a predictor"):
        gym.make("DeckLanding-v0", records=recs, predictor=predictor, forecast_mode="live")


def test_renderer_draws_the_snapshot(recs):
    env = gym.make("DeckLanding-v0", records=recs, predictor="persistence", use_cache=False,
                   render_mode="ansi")
    env.reset(seed=1)
    line = env.render()
    snap = env.unwrapped.snapshot()
    assert f"t={snap.time_s:7.1f}s" in line and "approach 1/5" in line
    env.close()


def test_package_exports_are_lazy_but_complete():
    for name in deck_env.__all__:
        assert getattr(deck_env, name) is not None
    with pytest.raises(AttributeError):
        deck_env.not_a_name  # noqa: B018
