"""The observer's own fields of an approach (:class:`deck_env.observer.TableObserver.view`) and
the layout's scaling (:mod:`deck_env.observation`), on a hand-made flight."""

from __future__ import annotations

import types

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers the envs)
from deck_env.motion.record import MotionRecord
from deck_env.observer import TableObserver


@pytest.fixture(scope="module")
def env():
    t = np.arange(0, 120.0 * 20 + 1) / 20.0
    rec = MotionRecord(t, {d: np.zeros_like(t) for d in ("heave", "roll", "pitch")},
                       metadata={"source": "test", "condition": "moderate"})
    return gym.make("DeckLanding-v0", records=[rec], predictor="none", use_cache=False,
                    history_s=50.0).unwrapped


def flight(clearance=3.0):
    """A flight whose deviation is 0.01 d [m] and rate 0.02 d + 0.1 [m/s] at time d [s]
    relative to the nominal touchdown (negative before it)."""
    d = np.linspace(-30.0, 10.0, 801)
    return types.SimpleNamespace(
        d=d, deviation=0.01 * d, deviation_rate=0.02 * d + 0.1,
        touchdown=types.SimpleNamespace(ramp_clearance=np.array([clearance])))


def test_the_view_reads_the_flight_at_each_decision_time(env):
    lay = env.layout
    obs = TableObserver(lay, env.forecast_spec)
    view = obs.view(flight())
    ttg = np.asarray(env.forecast_spec.ttg, dtype=np.float64)
    assert ttg[0] == 18.0 and ttg[-1] < 0.0  # decision steps run from the groove's start on
    d = -ttg  # time relative to the nominal touchdown: before it while ttg > 0
    block = lay.block("glidepath_dev", "glidepath_dev_rate")
    dev_scale, rate_scale = lay.scales[block]
    np.testing.assert_allclose(view.aircraft[:, 0] * dev_scale, 0.01 * d, atol=1e-6)
    np.testing.assert_allclose(view.aircraft[:, 1] * rate_scale, 0.02 * d + 0.1, atol=1e-6)
    np.testing.assert_allclose(view.deviation, 0.01 * d, atol=1e-12)
    # the realised clearance, scaled like the field it replaces
    sl = lay.slices["pred_ramp_clearance"]
    scale = float(lay.scales[sl][0])
    assert scale != 1.0
    assert view.clearance == np.float32(3.0 / scale)
    assert lay.decode(_with(lay, sl, view.clearance))["pred_ramp_clearance"] == pytest.approx(
        3.0, abs=1e-6)


def _with(lay, sl, value):
    obs = np.zeros(lay.size, dtype=np.float32)
    obs[sl] = value
    return obs


def test_scale_clip_clips_to_the_physical_range_then_scales(env):
    lay = env.layout
    sl = lay.slices["pred_ramp_clearance"]
    low, high, scale = float(lay.low[sl][0]), float(lay.high[sl][0]), float(lay.scales[sl][0])
    out = lay.scale_clip(np.array([high + 100.0, low - 100.0, 0.5 * (low + high)])[:, None], sl)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out[:, 0], np.float32(
        [high / scale, low / scale, 0.5 * (low + high) / scale]))
    # an out-of-range clearance patched in by the view is clipped the same way
    view = TableObserver(lay, env.forecast_spec).view(flight(clearance=high + 50.0))
    assert view.clearance == np.float32(high / scale)


def test_the_head_fields_at_every_step_and_approach_count(env):
    # time to go down to the end of the touchdown search (-2 s), and every count up to the
    # budget (the observation after the last approach shows it), unclipped
    lay = env.layout
    obs = TableObserver(lay, env.forecast_spec)
    ttg = np.asarray(env.forecast_spec.ttg, dtype=np.float64)
    budget = env.config.approach_budget
    assert ttg[-1] == pytest.approx(-2.0)
    block = lay.block("time_to_go", "approaches_used")
    for j in (0, 1, len(ttg) - 2, len(ttg) - 1):
        for used in range(budget + 1):
            np.testing.assert_allclose(obs.head(j, used) * lay.scales[block], [ttg[j], used],
                                       atol=1e-6)


def test_each_observation_is_a_new_array_the_caller_may_keep_or_write(env):
    # cached mode assembles an approach's observations once and hands out a copy of a row:
    # an observation owns its memory, and writing into one (or keeping it) changes no other
    def run(scribble):
        e = gym.make("DeckLanding-v0", records=env.records, predictor="none", use_cache=False,
                     history_s=50.0)
        obs, _ = e.reset(seed=3)
        kept, seen = [obs], [obs.copy()]
        for n in range(90):
            if scribble:
                obs[:] = 99.0
            obs, _, term, trunc, _ = e.step(int(n % 30 == 29))  # a wave-off now and then
            kept.append(obs)
            seen.append(obs.copy())
            if term or trunc:
                obs, _ = e.reset()
                kept.append(obs)
                seen.append(obs.copy())
        return kept, seen

    kept, seen = run(scribble=False)
    assert all(o.flags.owndata for o in kept)
    assert all(np.array_equal(a, b) for a, b in zip(kept, seen, strict=True))
    _, seen_scribbled = run(scribble=True)
    assert all(np.array_equal(a, b) for a, b in zip(seen, seen_scribbled, strict=True))
