"""Hardening of DeckLanding-v0's inputs (issue 12): actions, every setting's type, typo'd
keywords, memory bounds at make, and ``render_mode="human"``."""

from __future__ import annotations

import math
import re
import time

import gymnasium as gym
import numpy as np
import pytest

import deck_env
from deck_env.motion import SensorNoise, get_sensor_noise
from deck_env.motion.record import MotionRecord

FS = 20.0


def sea_record(duration=300.0, seed=0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    ph = rng.uniform(0, 2 * np.pi, 3)
    return MotionRecord(
        t, {"heave": 0.5 * np.sin(0.6 * t + ph[0]), "roll": np.sin(0.5 * t + ph[1]),
            "pitch": 0.5 * np.sin(0.7 * t + ph[2])},
        metadata={"source": "test", "condition": "moderate", "realization": seed},
    )


@pytest.fixture(scope="module")
def records():
    return [sea_record()]


def kwargs(records, **kw):
    return dict(dict(records=records, predictor="oracle", use_cache=False), **kw)


# ------------------------------------------------------------------------------- actions
@pytest.fixture()
def env(records):
    e = gym.make("DeckLanding-v0", **kwargs(records))
    e.reset(seed=0)
    yield e
    e.close()


@pytest.mark.parametrize("action", [0, 1, np.int64(1), np.int32(0), np.uint8(1), np.array(1),
                                    np.array([0]), np.array([1], dtype=np.int32)],
                         ids=["int0", "int1", "int64", "int32", "uint8", "0d", "shape1",
                              "shape1-int32"])
def test_integer_actions_are_accepted(env, action):
    env.step(action)


@pytest.mark.parametrize("action", [0.7, 1.5, 1.0, "1", True, np.bool_(False), np.float64(1.0),
                                    np.array([0.5]), np.array([[0]]), np.array([0, 1]), None,
                                    2, -1, np.array([3])],
                         ids=["0.7", "1.5", "float1", "str", "True", "np.bool", "np.float",
                              "float-array", "shape11", "shape2", "None", "2", "-1", "arr3"])
def test_other_actions_are_a_clear_error(env, action):
    with pytest.raises(ValueError, match="action must be 0"):
        env.unwrapped.step(action)


def test_sb3_predict_output_is_an_action(env):
    # what model.predict returns for one observation of a Discrete space
    env.step(np.array([0], dtype=np.int64))
    env.step(np.array(0, dtype=np.int64))


# ------------------------------------------------------------------------------- settings
BAD_TYPES = [
    ("use_cache", "no"), ("use_cache", 1), ("progress", "yes"),
    ("pattern_time_s", "66"), ("pattern_time_s", ("60", "90")), ("pattern_time_s", [60.0]),
    ("approach_speed_kn", math.inf), ("approach_speed_kn", math.nan),
    ("wind_over_deck_kn", math.nan), ("glideslope_deg", "3.5"), ("decision_dt", "0.5"),
    ("decision_dt", True), ("max_roll", None), ("max_sink_rate", math.inf),
    ("reward_trap", "1"), ("reward_unsafe", math.nan), ("zone_x_min", "0"),
    ("lead_times_s", "5"), ("lead_times_s", 5.0), ("lead_times_s", ("5",)),
    ("forecast_update_s", "1"), ("approach_budget", 5.0), ("obs_mode", 1),
    ("forecast_mode", None), ("forecast_channels", 0), ("cache_dir", 5),
    ("min_ramp_clearance", math.nan), ("wave_off_cutoff_s", "1.5"),
    ("sensor_noise", 0.5), ("sensor_noise", True), ("sensor_noise", [0.02]),
    ("sensor_seed", 1.5), ("sensor_seed", "0"), ("sensor_seed", None), ("sea", 2),
]


@pytest.mark.parametrize("name,value", BAD_TYPES, ids=[f"{n}={v!r}" for n, v in BAD_TYPES])
def test_every_setting_is_type_checked_naming_it(records, name, value):
    with pytest.raises(ValueError, match=name):
        deck_env.DeckLandingEnv(**kwargs(records, **{name: value}))


@pytest.mark.parametrize("name,value", [("pattern_time_s", 66), ("pattern_time_s", [60, 90]),
                                        ("decision_dt", 1), ("lead_times_s", [5, 8]),
                                        ("progress", None), ("use_cache", np.bool_(False)),
                                        ("approach_speed_kn", np.float32(120.0)),
                                        ("approach_budget", np.int64(3)),
                                        ("cache_dir", None)])
def test_numbers_of_any_real_type_are_fine(records, name, value, tmp_path):
    deck_env.DeckLandingEnv(**kwargs(records, **{name: value}))


BAD_MEASUREMENT = [
    (dict(sensor_noise="loud"), r"sensor_noise.*unknown sensor_noise preset 'loud'"),
    (dict(sensor_noise={"angle_sd": 0.1}), r"sensor_noise.*unknown sensor_noise field"),
    (dict(sensor_noise={"angle_sd_deg": -0.1}), r"sensor_noise.*angle_sd_deg"),
    (dict(sensor_noise={"correlation_time_s": math.inf}), r"sensor_noise.*correlation_time_s"),
    (dict(sensor_seed=-1), r"sensor_seed must be an integer >= 0"),
    (dict(sea="choppy"), r"unknown sea 'choppy'"),
]


@pytest.mark.parametrize("env_id", ["DeckLanding-v0", "DeckLandingRotorcraft-v0"])
@pytest.mark.parametrize("kw,match", BAD_MEASUREMENT, ids=[m for _, m in BAD_MEASUREMENT])
def test_bad_measurement_and_sea_settings_are_refused_naming_them(records, env_id, kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs(records, **kw))


@pytest.mark.parametrize("value", ["mru", "none", 0, 0.0, None, {"angle_sd_deg": 0.05},
                                   SensorNoise(correlation_time_s=1.0)])
def test_every_form_of_the_sensor_noise_setting_is_accepted(records, value):
    env = deck_env.DeckLandingEnv(**kwargs(records, sensor_noise=value, sensor_seed=np.int64(2)))
    assert env.sensor_noise == get_sensor_noise(value)
    assert env.config.sensor_seed == 2 and type(env.config.sensor_seed) is int


def test_pattern_time_string_is_not_split_into_characters(records):
    with pytest.raises(ValueError, match="pattern_time_s"):
        deck_env.DeckLandingConfig(records=records, pattern_time_s="66")


@pytest.mark.parametrize("make", ["class", "gym.make"])
def test_a_typo_names_the_closest_setting(records, make):
    kw = dict(kwargs(records), predictr="sine")
    with pytest.raises(ValueError, match=r"unknown setting 'predictr'.*did you mean 'predictor'"):
        if make == "class":
            deck_env.DeckLandingEnv(**kw)
        else:
            gym.make("DeckLanding-v0", **kw)


def test_an_unrelated_unknown_setting_lists_the_valid_ones(records):
    with pytest.raises(ValueError, match="unknown setting 'colour'.*valid settings:.*split"):
        deck_env.DeckLandingEnv(records=records, colour="red")


# ------------------------------------------------------------------------------- memory
@pytest.mark.parametrize("kw", [dict(decision_dt=1e-3), dict(lead_times_s=[3600.0])],
                         ids=["decision_dt=1e-3", "lead_times_s=3600"])
def test_settings_that_need_too_much_memory_are_refused_at_make(kw):
    rec = sea_record(duration=3600.0)  # leads stop at MAX_LEAD_S now: a longer record
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"GiB.*(decision_dt|lead_times_s)") as err:
        deck_env.DeckLandingEnv(records=[rec], predictor="sine", use_cache=False, **kw)
    assert time.perf_counter() - t0 < 20  # at make, not after the precompute
    assert re.search(r"more than the limit of 4\.0 GiB \(deck_env\.grid\.MAX_MEMORY_BYTES\); "
                     r"the tables grow with 1/decision_dt", str(err.value))


@pytest.mark.parametrize("leads", [[6000.0], [1.0, 3600.5], [1e300]])
def test_lead_times_beyond_every_predictors_longest_lead_are_refused(records, leads):
    # the predictors' one lead rule (predictor.base.MAX_LEAD_S): refused at make, not mid-way
    # through the precompute by the predictor
    with pytest.raises(ValueError, match=r"lead_times_s must be .*MAX_LEAD_S=3600 s"):
        deck_env.DeckLandingConfig(**kwargs(records, lead_times_s=leads))
    deck_env.DeckLandingConfig(**kwargs(records, lead_times_s=[0.0, 3600.0]))


def _peak_bytes(fn):
    """``(exception raised by fn(), peak bytes traced while it ran)``."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
    except ValueError as exc:
        return exc, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    raise AssertionError("no ValueError")


@pytest.mark.parametrize("budget", [10**7, 3 * 10**6, 10**26, 10**300])
def test_an_approach_budget_that_needs_too_much_memory_is_refused_naming_it(records, budget):
    # the observer's (decision step x approach count) table took 3 GiB at 10**7 after every
    # check; 10**26 failed in numpy naming no setting
    exc, peak = _peak_bytes(lambda: deck_env.DeckLandingConfig(
        **kwargs(records, approach_budget=budget)))
    msg = str(exc)
    assert f"approach_budget={budget}" in msg and "MAX_MEMORY_BYTES" in msg and "GiB" in msg
    assert peak < 16 * 2**20  # refused before anything is allocated (it asked for GiB)
    deck_env.DeckLandingConfig(**kwargs(records, approach_budget=1000))  # large, still fine


@pytest.mark.parametrize("duration", [1e7, 2.5e6, 1e12, 1e300])
def test_a_record_duration_that_needs_too_much_memory_is_refused_naming_it(duration):
    # 1e7 s synthesised 28 GiB of records before the grid's memory check ran
    exc, peak = _peak_bytes(lambda: deck_env.DeckLandingConfig(record_duration_s=duration))
    assert f"record_duration_s={duration:g} s" in str(exc) and "MAX_MEMORY_BYTES" in str(exc)
    assert peak < 16 * 2**20
    with pytest.raises(ValueError, match="record_duration_s"):
        gym.make("DeckLanding-v0", record_duration_s=duration, split="test")


def test_the_settings_floor_is_checked_before_any_record_is_made(monkeypatch):
    # with a lower limit, a modest record length is refused before synthesis (which the old
    # order ran first, then refused in the grid's check naming no record_duration_s)
    import deck_env.grid as grid
    from deck_env.motion import synthesis

    monkeypatch.setattr(grid, "MAX_MEMORY_BYTES", 8 * 2**20)

    def no_synthesis(*args, **kw):
        raise AssertionError("a record was synthesised before the memory check")

    monkeypatch.setattr(synthesis, "synthesize", no_synthesis)
    with pytest.raises(ValueError, match=r"synthesised records of record_duration_s=3000 s"):
        gym.make("DeckLanding-v0", record_duration_s=3000.0, use_cache=False, predictor="none",
                 conditions=("high",))


@pytest.mark.parametrize("kw,names", [
    (dict(groove_time_s=1e308), "groove_time_s=1e+308"),
    (dict(decision_dt=1e-300), "decision_dt=1e-300"),
    (dict(forecast_dt=1e-320), "forecast_dt=9.99989e-321"),
])
def test_settings_that_make_an_episode_infinite_are_named_not_an_overflow(records, kw, names):
    with pytest.raises(ValueError, match=re.escape(names)):
        deck_env.DeckLandingConfig(**kwargs(records, **kw))


def test_the_defaults_pass_the_settings_floor_with_room():
    from deck_env.grid import MAX_MEMORY_BYTES

    cfg = deck_env.DeckLandingConfig()
    floor = cfg.check_approach_memory(cfg.approach_model(), cfg.landing_geometry())
    assert 0 < floor < MAX_MEMORY_BYTES / 20
    live = deck_env.DeckLandingConfig(predictor="ar", forecast_mode="live")
    assert 0 < live.check_approach_memory(live.approach_model(), live.landing_geometry()) < floor


def test_memory_estimate_of_the_default_settings_is_modest(records):
    from deck_env.grid import MAX_MEMORY_BYTES, memory_estimate

    env = deck_env.DeckLandingEnv(**kwargs(records))
    est = memory_estimate(env.forecast_spec, [env.scenario(0).grid], live=False)
    assert 0 < est < MAX_MEMORY_BYTES / 100
    # and it grows with what the tables hold: halving decision_dt doubles the grid and more
    env2 = deck_env.DeckLandingEnv(**kwargs(records, decision_dt=0.25))
    est2 = memory_estimate(env2.forecast_spec, [env2.scenario(0).grid], live=False)
    assert est2 > 1.8 * est


# ------------------------------------------------------------------------------- rendering
def test_human_render_mode_is_refused_clearly(records):
    with pytest.raises(ValueError, match="render_mode='human' is not supported.*rgb_array"):
        gym.make("DeckLanding-v0", **kwargs(records, render_mode="human"))
    with pytest.raises(ValueError, match="render_mode='human' is not supported"):
        deck_env.DeckLandingEnv(**kwargs(records, render_mode="human"))


def test_rgb_array_list_still_works_through_gymnasium(records):
    env = gym.make("DeckLanding-v0", **kwargs(records, render_mode="rgb_array_list"))
    env.reset(seed=0)
    env.step(0)
    frames = env.render()
    assert isinstance(frames, list) and frames[0].ndim == 3
    env.close()


def test_setting_types_are_read_from_the_annotations():
    """One list of types, the dataclass's own annotations (no second type language)."""
    import dataclasses
    from typing import Any

    from deck_env.config import SETTING_TYPES, DeckLandingConfig, setting_types

    assert DeckLandingConfig.SETTING_TYPES is SETTING_TYPES
    assert SETTING_TYPES["approach_budget"] == "int"
    assert SETTING_TYPES["zone_x_max"] == "real or None"
    assert SETTING_TYPES["pattern_time_s"] == "real or (low, high)"
    assert SETTING_TYPES["sensor_noise"] == "sensor noise"  # from the field's metadata
    assert "predictor" not in SETTING_TYPES  # checked where it is resolved

    @dataclasses.dataclass
    class Gusty(DeckLandingConfig):  # a user's subclass: its new setting is typed too
        gust_kn: float = 0.0

    @dataclasses.dataclass
    class Tagged(DeckLandingConfig):
        tags: Any = None

    assert setting_types(Gusty)["gust_kn"] == "real"
    with pytest.raises(TypeError, match="setting tags of Tagged: no type check"):
        setting_types(Tagged)
