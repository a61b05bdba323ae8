"""DeckLandingRotorcraft-v0 and the Gymnasium / SB3 conventions: registration, both env checkers,
the docstring's table, determinism, dict observations, vector envs, live mode, the shared cache,
pickling, rendering and configuration errors.

Also here:

* DeckLandingRotorcraft-v0 on constructed records: every phase and every outcome, the abort's
  manoeuvre, the hover budget, uncommanded contacts and the observation's forecast fields, each
  against a hand-computed case (a still or piecewise-linear deck; the DDG spot is on the centreline,
  so roll does not move the deck height there).
"""

from __future__ import annotations

import dataclasses
import math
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
                                            "not_secured", "aborted", "timeout",
                                            "hover_contact")
    assert deck_env.rotorcraft.UNSAFE_OUTCOMES == {"hard_landing", "attitude_exceeded",
                                                   "not_secured", "hover_contact"}
    lim = u.limits
    assert (lim.max_sink_rate, lim.max_roll, lim.max_pitch) == (3.0, 5.0, 3.0)
    m = u.model  # the nominal model: the calm sea's 4.5 m hover when the sea sets it
    assert (m.hover_height_m, m.descent_rate, m.reaction_latency_s, m.securing_s,
            m.hover_budget_s) == (4.5, 1.2, 0.7, 2.0, 60.0)
    assert u.rewards.per_second == -0.01
    assert u.geometry.name == "ddg51" and u.geometry.target_x == -60.0
    cfg = deck_env.RotorcraftConfig()
    assert cfg.conditions == ("high",) and cfg.hover_height_m is None
    assert cfg.hover_clearance_m == 2.0 and cfg.reward_per_second == -0.01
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


@pytest.mark.slow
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
    (dict(hover_clearance_m=-1.0), "hover_clearance_m"),
    (dict(hover_clearance_m=None), "hover_clearance_m"),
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
        gym.make(ID, **kwargs([sea_record(duration=100.0)]))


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


START = 60.0  # episode start; the hover begins 10 s later


T_HOVER = START + 10.0


H, VD, TAU, S = 4.5, 0.9, 0.7, 2.0  # hover height, descent rate, latency, securing window


T_TD = TAU + H / VD  # 5.7 s from a land-now call to touchdown on a still deck


INFO_KEYS = {"outcome", "phase", "cost", "touchdown", "action_ignored", "abort_in_progress",
             "uncommanded_contact", "aborts", "hover_time_left", "time_s", "elapsed_s",
             "record_index", "condition"}


def make_record(duration=400.0, heave=0.0, roll=0.0, pitch=0.0) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS

    def f(v):
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
                        metadata={"source": "test", "condition": "moderate"})


def make_env(record, **kw):
    """The env on one constructed record with the hand-computed cases' recovery: a fixed
    4.5 m hover, 0.9 m/s descent, 120 s budget, no cost of time (the defaults differ)."""
    for k, v in (("hover_height_m", H), ("descent_rate", VD), ("hover_budget_s", 120.0),
                 ("reward_per_second", 0.0)):
        kw.setdefault(k, v)
    kw.setdefault("predictor", "none")
    kw.setdefault("use_cache", False)
    kw.setdefault("history_s", 50.0)
    return gym.make("DeckLandingRotorcraft-v0", records=[record], **kw)


def run(env, policy):
    """Reset at START and step ``policy(step, info) -> action`` until the episode ends."""
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = [(obs, 0.0, False, False, info)]
    i = 0
    while True:
        obs, r, term, trunc, info = env.step(policy(i, steps[-1][4]))
        steps.append((obs, r, term, trunc, info))
        i += 1
        if term or trunc:
            return steps


def land_at_first_hover(i, info):
    return int(info["phase"] == "hover")


def outcomes(steps):
    return [s[4]["outcome"] for s in steps if s[4]["outcome"] is not None]


def test_phases_and_a_secured_landing_on_a_still_deck():
    env = make_env(make_record())
    steps = run(env, land_at_first_hover)
    phases = [s[4]["phase"] for s in steps]
    # 20 approach steps (10 s), the first hover decision, the descent to touchdown at 15.7 s,
    # securing to 17.7 s, the outcome at the step ending at 18.0 s
    assert phases[:20] == ["approach"] * 20 and phases[20] == "hover"
    assert phases[21:32] == ["descent"] * 11 and set(phases[32:]) == {"securing"}
    obs, r, term, trunc, info = steps[-1]
    assert set(info) == INFO_KEYS
    assert info["outcome"] == "secured" and term and not trunc and r == 1.0
    assert info["elapsed_s"] == pytest.approx(18.0)
    td = info["touchdown"]
    assert td["time_s"] == pytest.approx(T_HOVER + T_TD, abs=1e-9)
    assert td["sink_rate"] == pytest.approx(VD) and td["contact"]
    assert outcomes(steps) == ["secured"]
    assert all(s[1] == 0.0 for s in steps[:-1]) and info["cost"] == 0.0
    u = env.unwrapped
    lay = u.layout
    heights = [lay.decode(s[0])["height"] for s in steps]
    assert heights[0] == pytest.approx(H + 10.0 * 0.514444 * 10.0 * math.tan(math.radians(3.0)),
                                       abs=1e-5)
    assert heights[20] == pytest.approx(H, abs=1e-5)  # hover, call made at this step
    assert heights[22] == pytest.approx(H - VD * (1.0 - TAU), abs=1e-5)  # 1 s after the call
    assert lay.decode(steps[22][0])["descent_time"] == pytest.approx(1.0, abs=1e-5)
    one_hot = [lay.decode(s[0])["phase"] for s in (steps[0], steps[20], steps[22], steps[-1])]
    np.testing.assert_array_equal(np.array(one_hot), np.eye(4))


def test_actions_in_the_approach_are_ignored():
    env = make_env(make_record())
    env.reset(seed=0, options={"record": 0, "start_time": START})
    _, _, _, _, info = env.step(1)
    assert info["action_ignored"] and info["phase"] == "approach"


@pytest.mark.parametrize("outcome", ["hard_landing", "attitude_exceeded", "not_secured",
                                     "secured_late_roll", "hard_and_rolled", "roll_pulse"])
def test_each_landing_outcome_from_a_constructed_record(outcome):
    t_call = T_HOVER
    t0 = t_call + TAU + 3.0  # the deck ramp's mid-point: the aircraft is then 1.8 m up
    if outcome in ("hard_landing", "hard_and_rolled"):
        # deck rising at 2.5 m/s from -2 to 3 m: meets the aircraft (1.8 - 0.9 u = 2.5 u) at
        # u = 0.529 s after t0; relative sink 0.9 + 2.5 = 3.4 > 3 m/s; rolled 6 deg as well,
        # the hard landing comes first in the precedence
        roll = 6.0 if outcome == "hard_and_rolled" else 0.0
        rec = make_record(heave=lambda t: np.clip(2.5 * (t - t0), -2.0, 3.0), roll=roll)
        t_td = t0 + 1.8 / 3.4
    elif outcome == "roll_pulse":
        # within the limits at touchdown and at the window's end, but 6 deg for a moment inside
        # the 2 s securing window (a triangle from 0.5 to 1.5 s after touchdown): not secured
        t_td = t_call + T_TD
        rec = make_record(roll=lambda t: np.clip(6.0 - 12.0 * np.abs(t - t_td - 1.0), 0.0, 6.0))
    elif outcome == "attitude_exceeded":
        rec = make_record(roll=6.0)  # 6 deg > 5 at touchdown
        t_td = t_call + T_TD
    else:
        # roll 0 at touchdown, then 4 deg/s from 0.5 s after it: 5 deg at 1.75 s (inside the
        # 2 s window: not secured) or, starting 1 s later, 5 deg at 2.75 s (secured)
        lag = 0.5 if outcome == "not_secured" else 1.5
        t_td = t_call + T_TD
        rec = make_record(roll=lambda t: np.clip(4.0 * (t - t_td - lag), 0.0, 8.0))
    env = make_env(rec)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = run(env, land_at_first_hover)
    info = steps[-1][4]
    expected = {"secured_late_roll": "secured", "hard_and_rolled": "hard_landing",
                "roll_pulse": "not_secured"}.get(outcome, outcome)
    assert info["outcome"] == expected and steps[-1][2]
    td = info["touchdown"]
    assert td["time_s"] == pytest.approx(t_td, abs=1e-6)
    if outcome == "roll_pulse":
        assert abs(td["roll"]) < 5.0 and td["secure_roll"] == pytest.approx(6.0, abs=0.6)
    if outcome in ("hard_landing", "hard_and_rolled"):
        assert td["sink_rate"] == pytest.approx(3.4, abs=1e-6)
        assert info["elapsed_s"] == pytest.approx(math.ceil((t_td - START) / 0.5) * 0.5)
    if outcome == "attitude_exceeded":
        assert td["roll"] == pytest.approx(6.0)
    if outcome == "not_secured":
        assert td["roll"] == pytest.approx(0.0) and td["secure_roll"] > 5.0
        # the break (roll above 5 deg, first sample after t_td + 1.75 s) ends the episode
        assert info["time_s"] == pytest.approx(math.ceil((t_td + 1.8 - START) / 0.5) * 0.5
                                               + START)
    if outcome == "secured_late_roll":
        assert td["secure_roll"] == pytest.approx(4.0 * (S - 1.5), abs=1e-6)
    if expected == "secured":
        assert steps[-1][1] == 1.0
    else:
        assert steps[-1][1] == -10.0 and info["cost"] == 1.0


def abort_after(seconds):
    """Land at the first hover moment, abort ``seconds`` after the call, then hold."""
    state = {}

    def policy(i, info):
        if info["phase"] == "hover" and "call" not in state:
            state["call"] = i
            return 1
        if "call" in state and i == state["call"] + int(round(seconds / 0.5)):
            return 1
        return 0

    return policy


def test_an_abort_climbs_back_to_the_hover_by_hand_then_the_budget_times_out():
    # abort 2.0 s after the call: on the path 0.7 s more (down to 4.5 - 0.9 * 2.0 = 2.7 m,
    # sinking 0.9 m/s), then +1.5 m/s^2 to 2 m/s (1.933 s, +1.063 m), then 0.368 s at 2 m/s:
    # back at the hover 3.001 s after the abort
    env = make_env(make_record(), hover_budget_s=20.0)
    steps = run(env, abort_after(2.0))
    t_abort = T_HOVER + 2.0
    t_cap = (2.0 + 0.9) / 1.5
    gain = -0.9 * t_cap + 0.75 * t_cap**2
    t_back = t_abort + 0.7 + t_cap + (1.8 - gain) / 2.0
    assert env.unwrapped.model.abort_return_s > 0
    infos = [s[4] for s in steps]
    i_ab = next(i for i, f in enumerate(infos) if f["outcome"] == "aborted")
    assert infos[i_ab]["time_s"] == pytest.approx(math.ceil((t_back - START) / 0.5) * 0.5
                                                  + START)
    assert infos[i_ab - 1]["abort_in_progress"] and infos[i_ab - 1]["phase"] == "descent"
    assert steps[i_ab][1] == pytest.approx(-0.05) and not steps[i_ab][2]
    assert infos[i_ab]["aborts"] == 1 and infos[i_ab]["phase"] == "hover"
    lay = env.unwrapped.layout
    assert lay.decode(steps[i_ab - 1][0])["climbing"] == 1.0
    # the lowest point of the abort: 0.6 s after the latency, 2.7 - 0.54 + 0.27 = 2.43 m
    lowest = min(lay.decode(s[0])["height"] for s in steps[:i_ab])
    assert lowest >= 2.43 - 1e-6
    # then it holds until the 20 s budget is spent: a timeout at 30 s after the start
    assert outcomes(steps) == ["aborted", "timeout"]
    assert infos[-1]["elapsed_s"] == pytest.approx(30.0) and steps[-1][2]
    assert steps[-1][1] == -1.0 and infos[-1]["hover_time_left"] == 0.0


def test_an_abort_back_at_the_hover_after_the_budget_ends_the_episode_with_a_timeout():
    # the same abort, back at the hover 5.001 s after the first hover moment, but a 4 s
    # budget: the episode ends there, charged the abort and the timeout together
    env = make_env(make_record(), hover_budget_s=4.0)
    steps = run(env, abort_after(2.0))
    assert outcomes(steps) == ["aborted"]
    obs, r, term, trunc, info = steps[-1]
    rw = env.unwrapped.rewards
    assert term and not trunc and info["aborts"] == 1 and info["hover_time_left"] == 0.0
    assert r == pytest.approx(rw.abort + rw.timeout) and r == pytest.approx(-1.05)
    assert info["time_s"] == pytest.approx(T_HOVER + 5.5)  # the first step after t_back


def test_an_abort_too_late_still_touches_down():
    # 5.0 s after the call the aircraft is 0.63 m up; its abort latency (0.7 s) outlasts the
    # 0.7 s to touchdown: it lands (softly, 0.9 m/s) and is secured
    env = make_env(make_record())
    env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        env.step(0)
    env.step(1)  # land now
    for _ in range(9):
        env.step(0)
    u = env.unwrapped
    assert u.abort_allowed() and u.oracle_abort_outcome() == "secured"
    steps = [env.step(1)]
    while not (steps[-1][2] or steps[-1][3]):
        steps.append(env.step(0))
    info = steps[-1][4]
    assert info["outcome"] == "secured" and info["aborts"] == 0
    assert info["touchdown"]["time_s"] == pytest.approx(T_HOVER + T_TD, abs=1e-6)


def test_holding_spends_the_budget():
    env = make_env(make_record(), hover_budget_s=5.0)
    steps = run(env, lambda i, info: 0)
    assert outcomes(steps) == ["timeout"]
    info = steps[-1][4]
    assert info["elapsed_s"] == pytest.approx(15.0) and steps[-1][1] == -1.0
    assert steps[-1][2] and not steps[-1][3]


@pytest.mark.parametrize("rate", [2.0, 4.0])
def test_the_deck_rising_to_the_hovering_aircraft_is_its_own_unsafe_outcome(rate):
    # deck rising from 0 at `rate` m/s from 3 s into the hover, to 5 m: it meets the wheels
    # (4.5 m) at 3 + 4.5 / rate s; relative sink = rate (the aircraft is still). Gentle (2 m/s,
    # a landing at that sink would be secured) or hard, it is a hover contact, known at contact
    t1 = T_HOVER + 3.0
    t_td = t1 + 4.5 / rate
    env = make_env(make_record(heave=lambda t: np.clip(rate * (t - t1), 0.0, 5.0)))
    steps = run(env, lambda i, info: 0)
    obs, r, term, trunc, info = steps[-1]
    assert info["outcome"] == "hover_contact" and info["uncommanded_contact"]
    assert term and not trunc and r == -10.0 and info["cost"] == 1.0
    assert outcomes(steps) == ["hover_contact"]
    assert info["touchdown"]["time_s"] == pytest.approx(t_td, abs=1e-6)
    assert info["touchdown"]["sink_rate"] == pytest.approx(rate, abs=1e-6)
    # known at contact: the episode ends at the first step after it (no securing window)
    assert info["time_s"] == pytest.approx(START + math.ceil((t_td - START) / 0.5) * 0.5)
    assert "hover_contact" in deck_env.rotorcraft.UNSAFE_OUTCOMES


def test_a_hover_contact_is_not_a_landing_outcome():
    from deck_env.rotorcraft.physics import HOVER_CONTACT, OUTCOMES, UNSAFE_CODES

    assert OUTCOMES[HOVER_CONTACT] == "hover_contact" and HOVER_CONTACT in UNSAFE_CODES
    t1 = T_HOVER + 3.0
    env = make_env(make_record(heave=lambda t: np.clip(2.0 * (t - t1), 0.0, 5.0)))
    _, codes = env.unwrapped.land_now_outcomes(0)
    assert HOVER_CONTACT not in set(codes.tolist())  # a landing is classified as a landing
    # landing before the deck rises: secured (no hover contact)
    steps = run(env, land_at_first_hover)
    assert outcomes(steps) == ["secured"] and not steps[-1][4]["uncommanded_contact"]


# ------------------------------------------------------------------ hover height and time cost
def test_the_hover_height_is_set_by_the_measured_sea():
    from deck_env.rotorcraft.physics import sea_hover_height
    from deck_env.rotorcraft.scenario import record_hover_height

    calm = make_record(heave=lambda t: 0.3 * np.sin(0.6 * t))
    rough = make_record(heave=lambda t: 3.0 * np.sin(0.6 * t) + 1.0)
    by_sea = dict(hover_height_m=None, sensor_noise=0)
    u_calm = make_env(calm, **by_sea).unwrapped
    u_rough = make_env(rough, **by_sea).unwrapped
    assert u_calm.scenario(0).hover_height_m == 4.5  # 2 * 0.21 + 2 m < 4.5 m: the floor
    # a 3 m sine: sigma = 3 / sqrt(2) about its mean (the 1 m offset is not motion)
    sigma = float(np.std(rough.point_motion(-60.0, 0.0).z))
    assert sigma == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-3)
    h = u_rough.scenario(0).hover_height_m
    assert h == pytest.approx(2.0 * sigma + 2.0, rel=1e-9) and h == u_rough.hover_heights[0]
    assert u_rough.scenario(0).model.hover_height_m == h
    assert make_env(rough, hover_height_m=None, hover_clearance_m=3.0, sensor_noise=0
                    ).unwrapped.hover_heights[0] == pytest.approx(h + 1.0)
    # a number fixes it whatever the sea
    assert make_env(rough, hover_height_m=5.0).unwrapped.scenario(0).hover_height_m == 5.0
    assert sea_hover_height(np.zeros(10)) == 4.5
    with pytest.raises(ValueError, match="hover_clearance_m"):
        sea_hover_height(np.ones(10), clearance_m=-1.0)
    # from the measured record, not the truth: a sensor that sees twice the heave doubles sigma
    doubled = make_record(heave=lambda t: 6.0 * np.sin(0.6 * t) + 2.0)
    assert record_hover_height(doubled, u_rough.geometry) == pytest.approx(4.0 * sigma + 2.0,
                                                                           rel=1e-3)
    assert record_hover_height(doubled, u_rough.geometry, 6.5) == 6.5


def test_the_aircraft_hovers_at_its_records_height():
    # a rough record's hover: the aircraft holds it, a land-now call descends from it, and the
    # forecast touchdown time is that of its own height
    rough = make_record(heave=lambda t: np.where(t > T_HOVER + 40.0, 3.0 * np.sin(0.6 * t), 0.0))
    env = make_env(rough, hover_height_m=None, sensor_noise=0, predictor="oracle")
    u = env.unwrapped
    h = u.scenario(0).hover_height_m
    assert h > 4.5
    lay = u.layout
    obs, _ = env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        obs, *_ = env.step(0)
    v = lay.decode(obs)
    assert v["height"] == pytest.approx(h, abs=1e-5)
    assert v["pred_time_to_touchdown"] == pytest.approx(TAU + h / VD, abs=1e-5)
    steps = [env.step(1)]
    while not (steps[-1][2] or steps[-1][3]):
        steps.append(env.step(0))
    info = steps[-1][4]
    assert info["outcome"] == "secured"  # the still deck before the sea starts
    assert info["touchdown"]["time_s"] == pytest.approx(T_HOVER + TAU + h / VD, abs=1e-6)


def test_reward_per_second_charges_every_step():
    steps = run(make_env(make_record(), reward_per_second=-0.01), land_at_first_hover)
    rewards = [s[1] for s in steps[1:]]
    assert all(r == pytest.approx(-0.005) for r in rewards[:-1])  # 0.5 s steps
    assert rewards[-1] == pytest.approx(1.0 - 0.005)
    assert sum(rewards) == pytest.approx(1.0 - 0.01 * steps[-1][4]["elapsed_s"])
    # holding to the timeout: every second of the episode is charged
    default = run(make_env(make_record(), reward_per_second=-0.01), lambda i, info: 0)
    assert default[-1][4]["outcome"] == "timeout"
    assert sum(s[1] for s in default[1:]) == pytest.approx(-1.0 - 0.01 * 130.0)
    assert deck_env.RotorcraftConfig().rewards().per_second == -0.01


def test_forecast_fields_by_hand_with_the_true_future():
    env = make_env(make_record(), predictor="oracle")
    lay = env.unwrapped.layout
    obs, _ = env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        obs, *_ = env.step(0)
    v = lay.decode(obs)
    assert v["pred_time_to_touchdown"] == pytest.approx(T_TD, abs=1e-6)
    assert v["pred_sink_rate"] == pytest.approx(VD, abs=1e-6)
    assert v["pred_abort_clearance"] == 0.0  # no descent to abort in the hover
    assert v["fc_quiescent_s"] == pytest.approx(lay.high[lay.slices["fc_quiescent_s"]][0])
    assert v["fc_next_quiescent_s"] == 0.0
    obs, *_ = env.step(1)
    for _ in range(4):
        obs, *_ = env.step(0)
    v = lay.decode(obs)  # 2.5 s after the call
    assert v["pred_time_to_touchdown"] == pytest.approx(T_TD - 2.5, abs=1e-6)
    # an abort now bottoms out 0.6 s after its latency: 4.5 - 0.9 (2.5 - 0.7 + 0.7 + 0.6)
    # + 0.75 * 0.36 = 1.98 m (forecast sampled every 0.1 s)
    assert v["pred_abort_clearance"] == pytest.approx(4.5 - 0.9 * 3.1 + 0.27, abs=2e-3)


def test_quiescent_fields_on_a_rising_deck():
    # deck vz 2.5 m/s (a contact would be 3.4 > 3 m/s) from 3 s ahead of the first hover
    # decision for 2 s: within limits for 3 s now, then out
    t1 = T_HOVER + 3.0
    env = make_env(make_record(heave=lambda t: np.clip(2.5 * (t - t1), 0.0, 5.0)),
                   predictor="oracle")
    lay = env.unwrapped.layout
    env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        obs, *_ = env.step(0)
    v = lay.decode(obs)
    assert v["fc_quiescent_s"] == pytest.approx(3.1, abs=0.11)
    obs, *_ = env.step(0)
    for _ in range(6):
        obs, *_ = env.step(0)
    v = lay.decode(obs)  # 3.5 s into the hover: inside the rise, out of limits for 1.5 s more
    assert v["fc_quiescent_s"] == 0.0
    assert v["fc_next_quiescent_s"] == pytest.approx(1.5, abs=0.11)


# ------------------------------------------------------------------ truth and measurement
def test_a_spike_in_the_measured_deck_changes_the_observation_not_the_outcome(monkeypatch):
    rec = make_record(heave=lambda t: 0.8 * np.sin(0.6 * t),
                      pitch=lambda t: 0.4 * np.sin(0.5 * t))
    t = rec.time
    on = ((t >= T_HOVER - 2.0) & (t <= T_HOVER + T_TD + S + 1.0)).astype(float)
    disp = {d: rec.displacement(d) for d in rec.dofs}
    disp["heave"] = disp["heave"] + 3.0 * on  # a faulty sensor over the hover and the descent
    disp["pitch"] = disp["pitch"] + 2.0 * on
    planted = MotionRecord(t, disp, velocity={d: rec.velocity(d) for d in rec.dofs},
                           metadata=rec.metadata)
    clean = make_env(rec, predictor="persistence", sensor_noise=0)
    faulty = make_env(rec, predictor="persistence", sensor_noise=0)
    monkeypatch.setattr(faulty.unwrapped, "measured", lambda r: planted)
    a, b = clean.unwrapped.scenario(0), faulty.unwrapped.scenario(0)
    assert b.measured is planted and b.record is a.record
    # truth: the deck, every land-now contact and code, when it is known, the hover contacts
    for name in ("deck", "true_z", "land_codes", "land_resolved", "above"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for f in dataclasses.fields(a.land):
        np.testing.assert_array_equal(getattr(a.land, f.name), getattr(b.land, f.name),
                                      err_msg=f.name)
    assert not np.array_equal(a.observed.current, b.observed.current)
    assert not np.array_equal(a.forecasts.fc_lead, b.forecasts.fc_lead)
    sa, sb = run(clean, land_at_first_hover), run(faulty, land_at_first_hover)
    assert [s[1:] for s in sa] == [s[1:] for s in sb]  # rewards, ends and infos
    assert outcomes(sa) == outcomes(sb) and len(outcomes(sa)) == 1
    lay = clean.unwrapped.layout
    dz = [lay.decode(x[0])["deck_z"] - lay.decode(y[0])["deck_z"] for x, y in zip(sa, sb,
                                                                               strict=True)]
    assert max(abs(float(v)) for v in dz) > 2.0  # the spike is in what the agent sees
    # the aircraft's own height (on the deck while securing: the true deck) is unchanged
    assert [lay.decode(x[0])["height"] for x in sa] == [lay.decode(y[0])["height"] for y in sb]


def test_the_setting_types_are_read_from_the_config_annotations():
    """The recovery's settings are type-checked as their annotations say (no second list)."""
    from deck_env.config import COMMON_SETTING_TYPES
    from deck_env.rotorcraft.config import ROTORCRAFT_SETTING_TYPES, RotorcraftConfig

    assert RotorcraftConfig.SETTING_TYPES is ROTORCRAFT_SETTING_TYPES
    own = {k: v for k, v in ROTORCRAFT_SETTING_TYPES.items() if k not in COMMON_SETTING_TYPES}
    assert own == {
        **dict.fromkeys(("approach_time_s", "approach_speed_kn", "approach_glideslope_deg",
                         "hover_clearance_m", "hover_budget_s", "descent_rate",
                         "reaction_latency_s", "descent_floor_m", "securing_s", "abort_delay_s",
                         "abort_accel", "abort_climb_rate", "max_sink_rate", "max_roll",
                         "max_pitch", "reward_secured", "reward_abort", "reward_unsafe",
                         "reward_timeout", "reward_per_second"), "real"),
        **dict.fromkeys(("hover_height_m", "secure_max_roll", "secure_max_pitch"),
                        "real or None"),
    }
    assert set(COMMON_SETTING_TYPES) <= set(ROTORCRAFT_SETTING_TYPES)
