"""DeckLandingRotorcraft-v0 and the Gymnasium / SB3 conventions: registration, both env checkers,
the docstring's table, determinism, dict observations, vector envs, live mode, the shared cache,
pickling, rendering and configuration errors."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import deck_env
from deck_env.motion.record import MotionRecord
from deck_env.rotorcraft.env import DeckLandingRotorcraftEnv

FS = 20.0
ID = "DeckLandingRotorcraft-v0"


def sea_record(duration=300.0, seed=0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    w = np.array([0.55, 0.7, 0.9, 1.1])
    ph = rng.uniform(0, 2 * np.pi, w.size)
    heave = sum(a * np.sin(wi * t + p) for a, wi, p in zip([0.3, 0.5, 0.3, 0.1], w, ph,
                                                           strict=True))
    pitch = sum(a * np.sin(wi * t + p + 1.0) for a, wi, p in zip([0.4, 0.8, 0.5, 0.2], w, ph,
                                                                 strict=True))
    roll = 3.0 * np.sin(0.6 * t + ph[0])
    return MotionRecord(t, {"heave": heave, "roll": roll, "pitch": pitch},
                        metadata={"source": "test", "condition": "moderate",
                                  "realization": seed})


@pytest.fixture(scope="module")
def records():
    return [sea_record(seed=0), sea_record(seed=1)]


def kwargs(recs, **kw):
    return dict(dict(records=recs, predictor="oracle", use_cache=False, history_s=50.0), **kw)


def test_registration_and_exports(records):
    assert ID in gym.registry and deck_env.ROTORCRAFT_ENV_ID == ID
    env = gym.make(f"deck_env:{ID}", **kwargs(records))
    u = env.unwrapped
    assert isinstance(u, deck_env.DeckLandingRotorcraftEnv) and u.kind == "rotorcraft"
    assert gym.make("DeckLanding-v0", records=records, predictor="none",
                    use_cache=False).unwrapped.kind == "fixed-wing"
    assert deck_env.config_class(ID) is deck_env.RotorcraftConfig
    assert deck_env.config_class("deck_env:DeckLanding-v0") is deck_env.DeckLandingConfig
    with pytest.raises(ValueError, match="unknown env id"):
        deck_env.config_class("CartPole-v1")
    assert deck_env.rotorcraft.OUTCOMES == ("secured", "hard_landing", "attitude_exceeded",
                                            "not_secured", "aborted", "timeout")
    assert deck_env.rotorcraft.UNSAFE_OUTCOMES == {"hard_landing", "attitude_exceeded",
                                                   "not_secured"}
    lim = u.limits
    assert (lim.max_sink_rate, lim.max_roll, lim.max_pitch) == (3.0, 5.0, 3.0)
    m = u.model
    assert (m.hover_height_m, m.descent_rate, m.reaction_latency_s, m.securing_s) == (
        4.5, 0.9, 0.7, 2.0)
    assert u.geometry.name == "ddg51" and u.geometry.target_x == -60.0
    assert deck_env.RotorcraftConfig().conditions == ("moderate",)
    assert max(u.layout.lead_times_s) >= 10.0


@pytest.mark.parametrize("obs_mode,predictor", [("flat", "oracle"), ("dict", "none"),
                                                ("flat", "persistence")])
def test_env_checkers_pass_without_warnings(records, obs_mode, predictor):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ID, **kwargs(records, obs_mode=obs_mode, predictor=predictor))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def test_env_docstring_table_is_the_layout(records):
    env = gym.make(ID, **kwargs(records, predictor="none"))
    table = env.unwrapped.layout.markdown_table().splitlines()
    doc = [line.strip() for line in DeckLandingRotorcraftEnv.__doc__.splitlines()]
    start = doc.index(table[0])
    assert doc[start:start + len(table)] == table
    assert f"shape `({env.unwrapped.layout.size},)`" in DeckLandingRotorcraftEnv.__doc__


def rollout(env, seed, n=400):
    rng = np.random.default_rng(seed)
    out = []
    obs, info = env.reset(seed=seed)
    out.append((obs.copy(), info))
    for _ in range(n):
        obs, r, term, trunc, info = env.step(int(rng.random() < 0.1))
        out.append((obs.copy(), r, term, trunc, info))
        assert env.observation_space.contains(obs)
        if term or trunc:
            break
    return out


def test_determinism_and_spaces(records):
    a, b = (gym.make(ID, **kwargs(records)) for _ in range(2))
    for seed in (0, 3):
        ra, rb = rollout(a, seed), rollout(b, seed)
        assert len(ra) == len(rb)
        for x, y in zip(ra, rb, strict=True):
            np.testing.assert_array_equal(x[0], y[0])
            assert x[1:] == y[1:]
    obs, _ = a.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == a.observation_space.shape
    assert np.all(np.isfinite(a.observation_space.low))


def test_dict_observations_flatten_to_the_flat_ones(records):
    from gymnasium.wrappers import FlattenObservation

    flat = gym.make(ID, **kwargs(records))
    wrapped = FlattenObservation(gym.make(ID, **kwargs(records, obs_mode="dict")))
    assert tuple(wrapped.unwrapped.observation_space.spaces) == flat.unwrapped.layout.names
    o1, _ = flat.reset(seed=2)
    o2, _ = wrapped.reset(seed=2)
    for i in range(40):
        np.testing.assert_array_equal(o1, o2)
        a = int(i % 7 == 0)
        o1, _, t1, tr1, _ = flat.step(a)
        o2, _, t2, tr2, _ = wrapped.step(a)
        if t1 or tr1:
            break


def test_gymnasium_vector_envs(records):
    for mode in ("sync", "async"):
        envs = gym.make_vec(f"deck_env:{ID}", num_envs=2, vectorization_mode=mode,
                            **kwargs(records))
        obs, infos = envs.reset(seed=0)
        assert obs.shape == (2, envs.single_observation_space.shape[0])
        for _ in range(40):
            obs, rew, term, trunc, infos = envs.step(np.array([1, 0]))
        assert rew.dtype == np.float64 and "phase" in infos
        envs.close()


def test_sb3_vec_envs(records):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    for cls, extra in ((DummyVecEnv, {}), (SubprocVecEnv, {"vec_env_kwargs":
                                                           {"start_method": "spawn"}})):
        venv = make_vec_env(f"deck_env:{ID}", n_envs=2, vec_env_cls=cls,
                            env_kwargs=kwargs(records), seed=0, **extra)
        venv.reset()
        for _ in range(30):
            obs, rew, done, infos = venv.step(np.array([1, 1]))
        assert obs.shape[0] == 2 and len(infos) == 2
        venv.close()


@pytest.mark.parametrize("predictor,noise", [("persistence", "mru"), ("ar", "mru"),
                                             ("ar", {"angle_sd_deg": 0.2, "linear_sd_m": 0.2})])
def test_live_observations_equal_cached_ones(predictor, noise):
    rec = sea_record(duration=240.0, seed=4)
    kw = dict(records=[rec], predictor=predictor, use_cache=False, history_s=50.0,
              hover_budget_s=30.0, sensor_noise=noise, sensor_seed=3)
    envs = [gym.make(ID, forecast_mode=m, **kw) for m in ("cached", "live")]
    rng = np.random.default_rng(0)
    n = 0
    for seed in (5, 1):
        obs = [e.reset(seed=seed)[0] for e in envs]
        while True:
            np.testing.assert_array_equal(obs[0], obs[1])
            n += 1
            a = int(rng.random() < 0.15)
            out = [e.step(a) for e in envs]
            obs = [o[0] for o in out]
            assert out[0][1:4] == out[1][1:4]
            if out[0][2] or out[0][3]:
                break
    assert n > 30
    sc = envs[1].unwrapped.scenario(0)
    assert sc.measured is not sc.record  # the live predictor ran on the measured record


def test_tables_go_through_the_shared_cache(tmp_path):
    from deck_env.forecasts import ForecastCache
    from deck_env.forecasts.cache import source_closure

    rec = sea_record(duration=240.0, seed=2)
    kw = dict(records=[rec], predictor="persistence", cache_dir=tmp_path, history_s=50.0)
    t1 = gym.make(ID, **kw).unwrapped.prepare().scenario(0).forecasts.arrays()
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    t2 = gym.make(ID, **kw).unwrapped.prepare().scenario(0).forecasts.arrays()
    for k in t1:
        np.testing.assert_array_equal(t1[k], t2[k])
    fixed = gym.make("DeckLanding-v0", **kw).unwrapped
    fixed.prepare()
    assert len(list(tmp_path.glob("*.npz"))) == 2  # one file per table kind, same cache
    rotor = gym.make(ID, **kw).unwrapped
    cache = ForecastCache(tmp_path)
    p_rot, k_rot = cache.key(rec, rotor.forecast_source, rotor.forecast_spec,
                             rotor.scenario(0).grid)
    assert '"kind": "rotorcraft"' in k_rot
    roots = {f.name for f in source_closure(rotor.forecast_spec.code_roots)}
    assert {"tables.py", "physics.py"} <= roots
    closure = {f.relative_to(f.parents[2]).as_posix()
               for f in source_closure(rotor.forecast_spec.code_roots)}
    assert not {"rotorcraft/env.py", "rotorcraft/config.py"} & closure


def test_pickles_and_renders(records):
    env = gym.make(ID, **kwargs(records, render_mode="rgb_array"))
    env.reset(seed=0)
    for _ in range(25):
        env.step(1)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    env.close()
    ansi = gym.make(ID, **kwargs(records, render_mode="ansi"))
    ansi.reset(seed=0)
    assert "approach" in ansi.render()
    clone = pickle.loads(pickle.dumps(gym.make(ID, **kwargs(records)).unwrapped))
    obs, _ = clone.reset(seed=0)
    assert obs.shape == clone.observation_space.shape


@pytest.mark.parametrize("kw,match", [
    (dict(hover_height_m=-1.0), "hover_height_m"),
    (dict(descent_rate="0.9"), "descent_rate"),
    (dict(descent_rate=3.5), "descent_rate .* must be below max_sink_rate"),
    (dict(reaction_latency_s=-0.1), "reaction_latency_s"),
    (dict(securing_s=float("nan")), "securing_s"),
    (dict(abort_accel=0.0), "abort_accel"),
    (dict(abort_climb_rate=-2.0), "abort_climb_rate"),
    (dict(abort_delay_s=-1.0), "abort_delay_s"),
    (dict(max_roll=0.0), "max_roll"),
    (dict(secure_max_pitch=-1.0), "secure_max_pitch"),
    (dict(hover_budget_s=0.0), "hover_budget_s"),
    (dict(approach_glideslope_deg=60.0), "approach_glideslope_deg"),
    (dict(reward_unsafe=float("inf")), "reward_unsafe"),
    (dict(geometry="frigate"), "unknown geometry"),
    (dict(hover_hight_m=4.0), "unknown setting 'hover_hight_m' of DeckLandingRotorcraft-v0.*"
                              "did you mean 'hover_height_m'"),
    (dict(groove_time_s=18.0), "unknown setting 'groove_time_s' of DeckLandingRotorcraft-v0"),
    (dict(render_mode="human"), "render_mode='human' is not supported"),
    (dict(decision_dt=1e-3), "GiB"),
])
def test_bad_settings_are_refused_at_make(records, kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ID, **kwargs(records, **kw))


def test_a_record_too_short_for_a_recovery_is_refused():
    with pytest.raises(ValueError, match=r"record 0: record is too short.*one recovery"):
        gym.make(ID, **kwargs([sea_record(duration=150.0)]))


def test_the_oracle_matches_what_happens(records):
    """``oracle_outcome()`` in the hover is the outcome of landing now, in the descent of going
    on, and ``oracle_abort_outcome()`` that of aborting now (on the true deck)."""
    env = gym.make(ID, **kwargs(records, predictor="none"))
    u = env.unwrapped
    checked = {"land": 0, "abort": 0}
    for seed in range(30):
        rng = np.random.default_rng(seed)
        env.reset(seed=seed)
        wait = int(rng.integers(0, 30))
        abort_at = int(rng.integers(1, 12)) if seed % 2 else None
        i, called, said, since = 0, False, None, 0
        while True:
            if u.land_allowed() and i >= wait and not called:
                said, called, a = u.oracle_outcome(), True, 1
            elif called and abort_at is not None and u.abort_allowed() and since == abort_at:
                said, a = u.oracle_abort_outcome(), 1
                checked["abort"] += 1
            else:
                a = 0
            since += called
            _, _, term, trunc, info = env.step(a)
            i += 1
            if info["outcome"] is not None and said is not None:
                assert info["outcome"] == said, (seed, info, said)
                said = None
                checked["land"] += info["outcome"] != "aborted"
                called, since = info["outcome"] != "aborted", 0
                abort_at = None
            if term or trunc:
                break
    assert checked["land"] >= 15 and checked["abort"] >= 5


def test_the_deck_state_now_is_measured_and_the_oracle_forecast_is_true(records):
    env = gym.make(ID, **kwargs(records))  # default sensor noise, the oracle's forecast
    obs, info = env.reset(seed=2)
    u = env.unwrapped
    sc = u.scenario(info["record_index"])
    rec, meas = sc.record, sc.measured
    assert meas is not rec and meas.metadata.extra["sensor_noise"]["seed"] == 0
    for d in rec.dofs:  # distinct arrays, truth untouched
        assert not np.shares_memory(meas.displacement(d), rec.displacement(d))
        assert not np.array_equal(meas.displacement(d), rec.displacement(d))
    v = u.layout.decode(obs)
    i = int(round((info["time_s"] - rec.time[0]) * rec.fs))
    x, y = u.geometry.target_x, u.geometry.target_y
    seen, true = meas.point_motion(x, y), rec.point_motion(x, y)
    assert v["deck_z"] == pytest.approx(seen.z[i], abs=1e-5)
    assert v["deck_roll_rate"] == pytest.approx(meas.velocity("roll")[i], abs=1e-4)
    assert abs(v["deck_z"] - true.z[i]) > 1e-4
    # the oracle's forecast is the true future, not the measured one
    assert v["fc_z_lead"][0] == pytest.approx(true.z[i + int(u.layout.lead_times_s[0] * FS)],
                                              abs=1e-4)
    # the truth deck is the true record's
    np.testing.assert_array_equal(sc.deck[0], true.z)
