"""DeckLanding-v0 and the Gymnasium / SB3 conventions: registration, both env checkers,
determinism, spaces, vector envs, pickling, rendering and configuration errors.

Also here:

* DeckLanding episodes on constructed records: every outcome, the wave-off manoeuvre and its window,
  the pattern, the approach budget and truncation (carrier geometry, no dispersion: hand-computed
  cases).
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import FlattenObservation

import deck_env
from deck_env.env import DeckLandingEnv
from deck_env.motion.record import MotionRecord

FS = 20.0


def sea_record(duration=300.0, seed=0, condition="moderate") -> MotionRecord:
    """A few coherent sines per DOF: cheap, irregular enough for the tests."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    w = np.array([0.55, 0.7, 0.9, 1.1])
    ph = rng.uniform(0, 2 * np.pi, w.size)
    amp_h = [0.3, 0.5, 0.3, 0.1]
    heave = sum(a * np.sin(wi * t + p) for a, wi, p in zip(amp_h, w, ph, strict=True))
    amp = [0.4, 0.8, 0.5, 0.2]
    pitch = sum(a * np.sin(wi * t + p + 1.0) for a, wi, p in zip(amp, w, ph, strict=True))
    roll = 1.0 * np.sin(0.6 * t + ph[0])
    return MotionRecord(
        t, {"heave": heave, "roll": roll, "pitch": pitch},
        metadata={"source": "test", "condition": condition, "realization": seed},
    )


@pytest.fixture(scope="module")
def records():
    return [sea_record(seed=0), sea_record(seed=1)]


def kwargs(recs, **kw):
    base = dict(records=recs, predictor="oracle", use_cache=False)
    base.update(kw)
    return base


def test_registration_and_exports(records):
    assert "DeckLanding-v0" in gym.registry
    env = gym.make("deck_env:DeckLanding-v0", **kwargs(records))
    assert isinstance(env.unwrapped, deck_env.DeckLandingEnv)
    import importlib

    importlib.reload(deck_env)  # re-import does not register twice (no error)
    assert deck_env.OUTCOMES == (
        "trap", "bolter", "hard_landing", "ramp_strike", "attitude_exceeded", "wave_off",
        "low_ramp_clearance", "touch_and_go",
    )
    assert deck_env.UNSAFE_OUTCOMES == {"hard_landing", "ramp_strike", "attitude_exceeded",
                                        "low_ramp_clearance"}
    assert deck_env.SAFE_LANDING_OUTCOMES == {"trap", "bolter"}
    assert deck_env.BOLTER_OUTCOMES == {"bolter", "touch_and_go"}
    lim = env.unwrapped.limits
    assert isinstance(lim, deck_env.LandingLimits)
    assert (lim.max_sink_rate, lim.max_roll, lim.max_pitch, lim.min_ramp_clearance) == (
        7.3, 10.0, 10.0, 3.05)
    assert isinstance(env.unwrapped.layout, deck_env.ObservationLayout)
    assert env.metadata["render_fps"] == 2.0


@pytest.mark.parametrize("obs_mode", ["flat", "dict"])
@pytest.mark.parametrize("predictor", ["oracle", "none", "persistence"])
def test_env_checkers_pass_without_warnings(records, obs_mode, predictor):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("DeckLanding-v0", **kwargs(records, obs_mode=obs_mode, predictor=predictor))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def test_layout_matches_contract_and_decodes(records):
    env = gym.make("DeckLanding-v0", **kwargs(records))
    lay = env.unwrapped.layout
    assert lay.names == (
        "time_to_go", "approaches_used", "deck_z", "deck_vz", "deck_roll", "deck_pitch",
        "glidepath_dev", "glidepath_dev_rate", "fc_td_z", "fc_td_vz", "fc_td_roll",
        "fc_td_pitch", "fc_z_lead", "pred_sink_rate", "pred_touchdown_x", "pred_ramp_clearance",
        "pred_roll", "pred_pitch", "pred_wave_off_clearance", "fit_rmse",
    )
    space = env.observation_space
    assert space.dtype == np.float32 and space.shape == (lay.size,)
    assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and space.contains(obs)
    v = lay.decode(obs)
    assert v["time_to_go"] == pytest.approx(18.0, abs=1e-5)
    assert isinstance(v["deck_z"], float) and v["fc_z_lead"].shape == lay.lead_times_s.shape
    # current deck state in physical units equals the *measured* record at the decision time
    # (the ship's sensor, default sensor noise), not the true one
    u = env.unwrapped
    rec = u.records[info["record_index"]]
    measured = u.scenario(info["record_index"]).measured
    assert measured is not rec
    i = int(round((info["time_s"] - rec.time[0]) * rec.fs))
    seen = measured.point_motion(u.geometry.target_x, u.geometry.target_y)
    assert v["deck_z"] == pytest.approx(seen.z[i], abs=1e-5)
    assert v["deck_vz"] == pytest.approx(seen.vz[i], abs=1e-5)
    assert v["deck_pitch"] == pytest.approx(measured.displacement("pitch")[i], abs=1e-5)
    pm = rec.point_motion(u.geometry.target_x, u.geometry.target_y)
    assert abs(v["deck_z"] - pm.z[i]) > 1e-4
    # the oracle's forecast at the nominal touchdown is the (true) truth then
    j = int(round((info["time_s"] + 18.0 - rec.time[0]) * rec.fs))
    assert v["fc_td_z"] == pytest.approx(pm.z[j], abs=1e-4)
    assert v["fc_z_lead"][0] == pytest.approx(pm.z[i + 20], abs=1e-4)
    # typical values are of order one
    assert np.max(np.abs(obs)) < 10
    # index() and batches
    assert lay.index("time_to_go") == 0 and isinstance(lay.index("fc_z_lead"), slice)
    batch = lay.decode(np.stack([obs, obs]))
    assert batch["time_to_go"].shape == (2,)
    with pytest.raises(ValueError, match="unknown observation field"):
        lay.index("nope")


def test_dict_observations_carry_the_same_values(records):
    flat = gym.make("DeckLanding-v0", **kwargs(records))
    dct = gym.make("DeckLanding-v0", **kwargs(records, obs_mode="dict"))
    o1, _ = flat.reset(seed=4)
    o2, _ = dct.reset(seed=4)
    assert set(o2) == set(flat.unwrapped.layout.names)
    assert all(v.dtype == np.float32 and v.ndim == 1 for v in o2.values())
    lay = flat.unwrapped.layout
    d1, d2 = lay.decode(o1), lay.decode(o2)
    for name in lay.names:
        np.testing.assert_array_equal(d1[name], d2[name])


def rollout(env, seed, n=300):
    rng = np.random.default_rng(seed)
    out = []
    obs, info = env.reset(seed=seed)
    out.append((obs.copy(), info))
    for _ in range(n):
        a = int(rng.random() < 0.08)
        obs, r, term, trunc, info = env.step(a)
        out.append((obs.copy(), r, term, trunc, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs.copy(), info))
    return out


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1:] == y[1:]


@pytest.mark.parametrize("predictor", ["oracle", "persistence"])
@pytest.mark.slow
def test_determinism_same_seed_same_trajectory(records, predictor):
    a = rollout(gym.make("DeckLanding-v0", **kwargs(records, predictor=predictor)), seed=7)
    b = rollout(gym.make("DeckLanding-v0", **kwargs(records, predictor=predictor)), seed=7)
    _same(a, b)
    c = rollout(gym.make("DeckLanding-v0", **kwargs(records, predictor=predictor)), seed=8)
    assert any(x[1:] != y[1:] for x, y in zip(a, c, strict=False))


def test_reset_uses_np_random_only(records):
    env = gym.make("DeckLanding-v0", **kwargs(records))
    np.random.seed(0)  # noqa: NPY002 - the global RNG must not matter
    o1, i1 = env.reset(seed=11)
    np.random.seed(1)  # noqa: NPY002
    o2, i2 = env.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    assert i1 == i2
    starts = {env.reset()[1]["time_s"] for _ in range(20)}
    assert len(starts) > 10


def test_pickles(records):
    env = gym.make("DeckLanding-v0", **kwargs(records, predictor="persistence"))
    env.reset(seed=2)
    env.step(0)
    clone = pickle.loads(pickle.dumps(env.unwrapped))
    a = [env.unwrapped.step(0)[0] for _ in range(3)]
    b = [clone.step(0)[0] for _ in range(3)]
    np.testing.assert_array_equal(a, b)


@pytest.mark.slow
def test_gymnasium_make_vec_sync_and_async(records):
    for mode in ("sync", "async"):
        envs = gym.make_vec("DeckLanding-v0", num_envs=2, vectorization_mode=mode,
                            **kwargs(records))
        obs, info = envs.reset(seed=0)
        assert obs.shape == (2, envs.single_observation_space.shape[0])
        outcomes = set()
        for _ in range(80):  # env 0 always lands (touchdowns), env 1 always waves off
            obs, r, term, trunc, info = envs.step(np.array([0, 1]))
            outcomes |= {o for o in info["outcome"] if o is not None}
        assert obs.dtype == np.float32 and r.shape == (2,)
        assert "wave_off" in outcomes and len(outcomes) >= 2
        envs.close()


@pytest.mark.parametrize("start_method", [None, "spawn", "forkserver"])
@pytest.mark.slow
def test_sb3_vec_envs(records, start_method):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if start_method is None:
        venv = make_vec_env("deck_env:DeckLanding-v0", n_envs=2, vec_env_cls=DummyVecEnv,
                            env_kwargs=kwargs(records))
    else:
        venv = make_vec_env("deck_env:DeckLanding-v0", n_envs=2, vec_env_cls=SubprocVecEnv,
                            vec_env_kwargs={"start_method": start_method},
                            env_kwargs=kwargs(records))
    obs = venv.reset()
    assert obs.shape == (2, 29) and obs.dtype == np.float32
    for _ in range(40):
        obs, r, done, infos = venv.step(np.array([0, 0]))
    assert len(infos) == 2 and "outcome" in infos[0]
    venv.close()


def test_render_modes(records):
    env = gym.make("DeckLanding-v0", **kwargs(records, render_mode="rgb_array"))
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0
    env.close()
    env = gym.make("DeckLanding-v0", **kwargs(records, render_mode="ansi"))
    env.reset(seed=0)
    line = env.render()
    assert isinstance(line, str) and "\n" not in line and "ttg=" in line


@pytest.mark.slow
def test_live_mode_runs_and_matches_the_truth_for_a_stateless_predictor(records):
    # persistence re-fits from the window alone, so live and cached forecasts agree exactly
    cached = gym.make("DeckLanding-v0", **kwargs(records, predictor="persistence"))
    live = gym.make("DeckLanding-v0", **kwargs(records, predictor="persistence",
                                                forecast_mode="live"))
    _same(rollout(cached, seed=5, n=120), rollout(live, seed=5, n=120))


BAD = [
    (dict(predictor="crystal-ball"), "unknown predictor"),
    (dict(predictor=object()), "lacks the predictor method"),
    (dict(records=None, conditions=("stormy",)), "unknown condition"),
    (dict(records=None, split="holdout"), "unknown split"),
    (dict(split="validation"), "does not apply to a plain list"),
    (dict(records={"test": [None]}), "must be a MotionRecord or a path"),
    (dict(decision_dt=-0.5), "decision_dt"),
    (dict(groove_time_s=-18.0), "groove_time_s"),
    (dict(predictor_window_s=-50.0), "predictor_window_s"),
    (dict(pattern_time_s=-60.0), "pattern_time_s"),
    (dict(pattern_time_s=(90.0, 60.0)), "pattern_time_s"),
    (dict(wave_off_cutoff_s=-1.0), "wave_off_cutoff_s"),
    (dict(touchdown_search_s=0.0), "touchdown_search_s"),
    (dict(touchdown_search_s=0.1), "inside the landing zone"),
    (dict(approach_budget=0), "approach_budget"),
    (dict(obs_mode="image"), "obs_mode"),
    (dict(forecast_mode="psychic"), "forecast_mode"),
    (dict(forecast_channels="all"), "forecast_channels"),
    (dict(render_mode="human"), "render_mode"),
    (dict(max_sink_rate=-1.0), "max_sink_rate"),
    (dict(zone_x_min=-80.0), "ramp"),
    (dict(glideslope_deg=0.0), "glideslope"),
    (dict(lead_times_s=(-1.0,)), "lead_times_s"),
    (dict(hull="dinghy"), "hull"),
    (dict(geometry="frigate"), "geometry"),
    (dict(wave_off_delay_s=-1.0), "delay_s"),
    (dict(wave_off_accel=0.0), "accel"),
    (dict(wave_off_max_climb=float("inf")), "max_climb"),
    (dict(glidepath_sd_m=float("nan")), "glidepath_sd_m"),
    (dict(wave_off_cutoff_s=1.0), "later than the ramp crossing"),
]


@pytest.mark.parametrize("kw,match", BAD, ids=[m for _, m in BAD])
def test_bad_configuration_raises_at_construction(records, kw, match):
    with pytest.raises(ValueError, match=match):
        # the class itself: gymnasium.make wraps "human" rendering around "rgb_array"
        deck_env.DeckLandingEnv(**kwargs(records, **kw))


def test_bad_records_raise_at_construction():
    short = sea_record(duration=60.0)
    with pytest.raises(ValueError, match="too short"):
        gym.make("DeckLanding-v0", **kwargs([short]))
    t = np.arange(6001) / FS
    for missing in ("heave", "roll", "pitch"):
        dofs = {d: np.zeros_like(t) for d in ("heave", "roll", "pitch") if d != missing}
        rec = MotionRecord(t, dofs)
        with pytest.raises(ValueError, match=missing):
            gym.make("DeckLanding-v0", **kwargs([rec]))
    with pytest.raises(ValueError, match="MotionRecord or a path"):
        gym.make("DeckLanding-v0", **kwargs([42]))
    with pytest.raises(ValueError, match="empty"):
        gym.make("DeckLanding-v0", **kwargs([]))


def test_records_from_paths_and_the_carrier_hull(tmp_path, records):
    from deck_env.motion import save_motion

    path = save_motion(records[0], tmp_path / "rec.npz")
    env = gym.make("DeckLanding-v0", **kwargs([str(path)]))
    obs, info = env.reset(seed=0)
    assert env.unwrapped.records[0].fingerprint() == records[0].fingerprint()  # loaded exactly
    assert env.observation_space.contains(obs)
    carrier = gym.make("DeckLanding-v0", **kwargs(records, geometry="carrier"))
    g = carrier.unwrapped.geometry
    assert (g.target_x, g.target_y, g.ramp_x, g.name) == (-80.0, 5.0, -150.0, "carrier")
    assert carrier.unwrapped.limits.zone_x_max == pytest.approx(g.zone_x_max)
    obs, info = carrier.reset(seed=0)
    v = carrier.unwrapped.layout.decode(obs)
    # the oracle's predicted hook-to-ramp clearance is the true one of this start on the
    # glideslope (70 m * tan(3.5 deg) = 4.3 m over a still deck; here the deck moves)
    s = carrier.unwrapped.scenario(info["record_index"])
    truth = s.truth.ramp_clearance[s.start_at(info["time_s"]) - s.grid.first_start]
    assert v["pred_ramp_clearance"] == pytest.approx(truth, abs=1e-4)
    assert abs(truth - 70.0 * TAN) > 0.1  # a moving deck: not the still deck's value
    ddg = gym.make("DeckLanding-v0", **kwargs(records, geometry="ddg51"))
    assert ddg.unwrapped.geometry.ramp_dx == pytest.approx(-10.0)


def test_a_record_just_too_short_fails_at_construction():
    # 50 s of history + 18 s groove + 2 s search, but the truth rows need one sample more
    # (70.05 s at 20 Hz): the error says what the record needs, not 70 s
    with pytest.raises(ValueError, match=r"^record 0: record is too short: 70 s, but the "
                                         r"history before the first decision \(50 s\) plus one "
                                         r"approach \(18 s groove \+ 2 s touchdown search\) "
                                         r"needs 70\.05 s$"):
        gym.make("DeckLanding-v0", **kwargs([sea_record(duration=70.0)]))
    with pytest.raises(ValueError, match=r"record is too short: 69\.5 s, .* needs 70\.05 s$"):
        gym.make("DeckLanding-v0", **kwargs([sea_record(duration=69.5)]))


@pytest.mark.parametrize("duration,n_starts", [(50.0 + 20.0 + 0.05, 1), (71.0, 2)])
def test_records_just_long_enough_run_an_episode(duration, n_starts):
    env = gym.make("DeckLanding-v0", **kwargs([sea_record(duration=duration)]))
    g = env.unwrapped.scenario(0).grid
    assert g.n_starts == n_starts and float(g.time(g.first_start)) == pytest.approx(50.0)
    # the random start reaches every valid start, the last one included
    starts = {env.reset(seed=s)[1]["time_s"] for s in range(12)}
    assert starts == {50.0 + 0.5 * i for i in range(n_starts)}
    obs, info = env.reset(seed=0)  # an episode runs to its end on the last sample
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(0)
        steps += 1
        if term or trunc:
            break
    # this seeded sea and approach end in a trap, inside the record
    assert info["outcome"] == "trap" and term and not trunc
    assert info["time_s"] <= duration and steps == int(round(info["elapsed_s"] / 0.5))


START = 60.0  # approach start; nominal touchdown at START + 18 s


T_NOM = START + 18.0


INFO_KEYS = {
    "outcome", "approach", "approaches_used", "cost", "touchdown", "wave_off_ignored",
    "wave_off_in_progress", "wave_off_touched_deck", "time_s", "elapsed_s", "time_to_go",
    "record_index", "condition",
}


TAN = math.tan(math.radians(3.5))


def make_record(duration=400.0, heave=0.0, roll=0.0, pitch=0.0) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS

    def f(v):
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(
        t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
        metadata={"source": "test", "condition": "moderate"},
    )


def make_env(record, **kw):
    kw.setdefault("predictor", "none")
    kw.setdefault("use_cache", False)
    kw.setdefault("pattern_time_s", 60.0)
    kw.setdefault("history_s", 50.0)
    kw.setdefault("glidepath_sd_m", 0.0)  # the aircraft on its glideslope exactly
    return gym.make("DeckLanding-v0", records=[record], **kw)


def fly(env, actions=()):
    """Reset at START and step (actions first, then 0) until an outcome; return the steps."""
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = []
    i = 0
    while True:
        a = actions[i] if i < len(actions) else 0
        obs, r, term, trunc, info = env.step(a)
        steps.append((obs, r, term, trunc, info))
        i += 1
        if info["outcome"] is not None or term or trunc:
            return steps


CASES = {
    "trap": dict(),
    "bolter": dict(heave=-1.5),  # deck 1.5 m low: touchdown 24.5 m long, past the 4th wire
    "ramp_strike": dict(heave=5.0),  # deck 5 m high: hook below the ramp (4.28 m nominal)
    "low_ramp_clearance": dict(heave=2.0),  # 2.28 m over the ramp: under the 10 ft minimum
    "hard_landing": dict(heave=lambda t: np.clip(5.0 * (t - T_NOM), -2.5, 2.5)),
    "attitude_exceeded": dict(roll=11.0),
}


@pytest.mark.parametrize("outcome", list(CASES))
def test_each_outcome_from_a_constructed_record(outcome):
    env = make_env(make_record(**CASES[outcome]))
    env.reset(seed=0, options={"record": 0, "start_time": START})
    assert env.unwrapped.oracle_outcome() == outcome
    steps = fly(env)
    obs, r, term, trunc, info = steps[-1]
    assert info["outcome"] == outcome
    assert set(info) == INFO_KEYS
    assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
    td = info["touchdown"]
    assert set(td) >= {"sink_rate", "touchdown_x", "ramp_clearance", "roll", "pitch", "time_s"}
    rw = env.unwrapped.rewards
    if outcome == "trap":
        assert term and r == rw.trap and info["cost"] == 0.0
        assert td["touchdown_x"] == pytest.approx(0.0, abs=1e-6)
        assert td["time_s"] == pytest.approx(T_NOM)
        assert len(steps) == 36  # 18 s / 0.5 s
    elif outcome == "bolter":
        assert not term and not trunc and r == rw.bolter and info["cost"] == 0.0
        assert td["touchdown_x"] == pytest.approx(1.5 / TAN, abs=1e-4)
        assert info["approaches_used"] == 1 and info["approach"] == 1
        assert env.unwrapped.layout.decode(obs)["time_to_go"] == pytest.approx(18.0, abs=1e-5)
    else:
        assert term and r == rw.unsafe and info["cost"] == 1.0
    if outcome == "hard_landing":
        assert td["sink_rate"] == pytest.approx(env.unwrapped.approach.sink_rate + 5.0, abs=1e-3)
    if outcome == "ramp_strike":
        assert td["ramp_clearance"] < 0
    if outcome == "low_ramp_clearance":
        assert td["ramp_clearance"] == pytest.approx(70.0 * TAN - 2.0, abs=1e-9)


def test_flying_steps_have_no_outcome_and_zero_reward():
    env = make_env(make_record())
    steps = fly(env)
    for obs, r, term, trunc, info in steps[:-1]:
        assert info["outcome"] is None and r == 0.0 and not term and not trunc
        assert info["touchdown"] == {} and info["cost"] == 0.0
        assert env.observation_space.contains(obs)
    ttg = [s[4]["time_to_go"] for s in steps]
    assert ttg[:3] == [17.5, 17.0, 16.5]
    assert steps[0][4]["elapsed_s"] == 0.5


def test_short_touchdown_with_clearance_is_a_one_wire_trap():
    # deck 1.2 m high: touchdown 19.6 m short of the target, 1.3 m short of the 1st wire, the
    # hook 3.08 m over the ramp: it engages wire 1 (facts: a low trap, not a strike)
    env = make_env(make_record(heave=1.2))
    info = fly(env)[-1][4]
    assert info["outcome"] == "trap"
    assert info["touchdown"]["touchdown_x"] == pytest.approx(-1.2 / TAN, abs=1e-4)
    assert info["touchdown"]["touchdown_x"] < env.unwrapped.geometry.zone_x_min
    assert info["touchdown"]["ramp_clearance"] == pytest.approx(70.0 * TAN - 1.2, abs=1e-9)
    # deck 1.5 m high: 2.78 m over the ramp breaks the 10 ft rule; counting strikes only
    # (min_ramp_clearance=0) it is the same 1-wire trap
    assert fly(make_env(make_record(heave=1.5)))[-1][4]["outcome"] == "low_ramp_clearance"
    env = make_env(make_record(heave=1.5), min_ramp_clearance=0.0)
    assert fly(env)[-1][4]["outcome"] == "trap"


def test_wave_off_manoeuvre_by_hand_on_a_still_deck():
    env = make_env(make_record())
    u = env.unwrapped
    w0 = u.approach.sink_rate
    # called at time-to-go 1.5 s: on the path for 1 s (hook w0 * 0.5 s above the deck), then
    # h(s) = h0 - w0 s + s^2 (a = 2 m/s^2) reaches 0 at s = (w0 - sqrt(w0^2 - 4 h0)) / 2
    steps = fly(env, actions=[0] * 33 + [1])
    first = steps[33][4]
    assert first["outcome"] is None and first["wave_off_in_progress"]
    info = steps[-1][4]
    h0 = 0.5 * w0
    s_c = (w0 - math.sqrt(w0 * w0 - 4.0 * h0)) / 2.0
    d_contact = -0.5 + s_c
    # in the wires, but a wave-off is never a trap: a touch-and-go, costed as a bolter
    assert info["outcome"] == "touch_and_go" and info["wave_off_touched_deck"]
    assert info["touchdown"]["time_s"] == pytest.approx(T_NOM + d_contact, abs=2e-3)
    assert info["touchdown"]["touchdown_x"] == pytest.approx(
        u.approach.closure_speed * d_contact, abs=0.1)
    assert info["touchdown"]["sink_rate"] == pytest.approx(w0 - 2.0 * s_c, abs=0.01)
    assert steps[-1][1] == u.rewards.bolter and not steps[-1][2] and info["approaches_used"] == 1
    # the lowest point of a wave-off: w0 tau + w0^2 / (2 a) below the path (facts: 4-10 m)
    assert u.manoeuvre.altitude_loss(w0) == pytest.approx(w0 + w0 * w0 / 4.0)
    # called at 2.0 s the hook stays w0 (2 - 1) - w0^2 / 4 = 0.58 m above the deck: inside the
    # 1 m margin over the wires, a touch-and-go without contact, reported once the hook has
    # passed the wires (the end of the search, 2 s after the nominal touchdown)
    steps = fly(env, actions=[0] * 32 + [1])
    info = steps[-1][4]
    assert info["outcome"] == "touch_and_go" and not info["wave_off_touched_deck"]
    assert len(steps) == 40 and steps[-1][1] == u.rewards.bolter  # resolved at d = +2 s
    # with a 0.5 m margin it clears, at the call
    steps = fly(make_env(make_record(), wave_off_margin_m=0.5), actions=[0] * 32 + [1])
    info = steps[-1][4]
    assert len(steps) == 33 and info["outcome"] == "wave_off"
    assert not info["wave_off_touched_deck"] and info["touchdown"] == {}
    assert steps[-1][1] == u.rewards.wave_off
    # called at 2.5 s it stays w0 1.5 - w0^2 / 4 = 2.23 m above the deck: clear by the default
    assert fly(env, actions=[0] * 31 + [1])[-1][4]["outcome"] == "wave_off"


def test_wave_off_window_ends_at_the_ramp():
    env = make_env(make_record())
    u = env.unwrapped
    assert u.ramp_time_to_go == pytest.approx(70.0 / u.approach.closure_speed)  # 1.30 s
    # at 1.5 s (before the ramp) a call is accepted, at 1.0 s (hook past the ramp) ignored
    steps = fly(env, actions=[0] * 33 + [1])
    assert not steps[33][4]["wave_off_ignored"]
    steps = fly(env, actions=[0] * 34 + [1])
    ignored = [s[4]["wave_off_ignored"] for s in steps]
    assert ignored[34] and sum(ignored) == 1
    assert steps[-1][4]["outcome"] == "trap" and not steps[-1][4]["wave_off_touched_deck"]
    with pytest.raises(ValueError, match="later than the ramp crossing"):
        make_env(make_record(), wave_off_cutoff_s=1.0)


def test_late_wave_off_in_a_rising_deck_is_unsafe_an_early_one_never():
    # the deck rises 6 m over the two seconds before the hook reaches the ramp
    heave = lambda t: np.clip(3.0 * (t - (T_NOM - 3.3)), 0.0, 6.0)  # noqa: E731
    env = make_env(make_record(heave=heave))
    assert fly(env)[-1][4]["outcome"] == "ramp_strike"  # continuing strikes the ramp
    steps = fly(env, actions=[0] * 32 + [1])  # called at 2.0 s: still on the path there
    late = steps[-1][4]
    assert late["outcome"] == "ramp_strike" and late["wave_off_touched_deck"]
    # reported when the hook reaches the ramp (1.30 s to go), not at the call (2.0 s): the
    # first decision step after it, 1.0 s to go (the call was step 33)
    assert len(steps) == 34 and late["time_to_go"] == pytest.approx(1.0)
    for j in range(0, 21):  # called 8 s out or earlier: it clears whatever the deck does
        info = fly(env, actions=[0] * j + [1])[-1][4]
        assert info["outcome"] == "wave_off", j
    # the oracle sees both futures
    env.reset(seed=0, options={"record": 0, "start_time": START})
    assert env.unwrapped.oracle_outcome() == "ramp_strike"
    assert env.unwrapped.oracle_wave_off_outcome() == "wave_off"


def test_configurable_wave_off_cutoff():
    env = make_env(make_record(), wave_off_cutoff_s=5.0)
    steps = fly(env, actions=[0] * 27 + [1])  # ttg 4.5 s
    assert steps[27][4]["wave_off_ignored"] and steps[27][4]["outcome"] is None
    assert steps[-1][4]["outcome"] == "trap"
    steps = fly(env, actions=[0] * 26 + [1])  # ttg 5.0 s
    assert steps[-1][4]["outcome"] == "wave_off"


def test_pattern_after_wave_off_and_bolter():
    env = make_env(make_record(heave=-1.5), pattern_time_s=60.0)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    obs, r, term, trunc, info = env.step(1)  # wave off at once
    assert info["outcome"] == "wave_off" and info["approach"] == 1
    assert info["approaches_used"] == 1
    # the next approach starts a pattern after the nominal touchdown (18 s after the start),
    # whenever the wave-off was called
    assert info["time_s"] == pytest.approx(START + 18.0 + 60.0)
    assert info["elapsed_s"] == pytest.approx(18.0 + 60.0)
    assert info["time_to_go"] == 18.0
    assert env.unwrapped.layout.decode(obs)["approaches_used"] == pytest.approx(1.0)
    # the second approach bolters (0.45 s after its nominal touchdown); the next starts a
    # pattern after that approach's nominal touchdown
    while True:
        obs, r, term, trunc, info = env.step(0)
        if info["outcome"]:
            break
    assert info["outcome"] == "bolter" and info["approach"] == 2
    assert info["approaches_used"] == 2
    assert info["time_s"] == pytest.approx(START + 2 * (18.0 + 60.0))
    obs, r, term, trunc, info = env.step(0)
    assert info["approach"] == 3


def test_pattern_time_drawn_from_range_on_the_grid():
    env = make_env(make_record(duration=1200.0), pattern_time_s=(60.0, 90.0), approach_budget=50)
    env.reset(seed=3, options={"record": 0, "start_time": START})
    times = []
    elapsed = 0.0
    while True:
        obs, r, term, trunc, info = env.step(1)
        if term or trunc:
            break
        times.append(info["elapsed_s"] - elapsed - 18.0)
        elapsed = info["elapsed_s"]
    assert len(times) > 5
    assert all(60.0 - 1e-9 <= p <= 90.0 + 1e-9 for p in times)
    assert all(abs(p / 0.5 - round(p / 0.5)) < 1e-9 for p in times)
    assert len(set(times)) > 1


def test_approach_n_is_the_same_whatever_was_decided_before():
    """Common random numbers: approach 2 of a seed starts at the same record time with the same
    tracking error whether approach 1 was waved off at once or late."""
    kw = dict(pattern_time_s=(60.0, 90.0), glidepath_sd_m=0.5)
    seen = []
    for late in (0, 20):
        env = make_env(make_record(duration=1200.0), **kw)
        env.reset(seed=11)
        info = {}
        for _ in range(late):
            obs, _, _, _, info = env.step(0)
            assert info["outcome"] is None
        obs, _, term, trunc, info = env.step(1)
        assert info["outcome"] == "wave_off" and not (term or trunc)
        d = env.unwrapped.layout.decode(obs)
        seen.append((info["time_s"], info["elapsed_s"], d["glidepath_dev"], d["deck_z"]))
    assert seen[0] == seen[1]
    # and another seed gives another approach 2
    env = make_env(make_record(duration=1200.0), **kw)
    env.reset(seed=12)
    obs, _, _, _, info = env.step(1)
    assert info["time_s"] != seen[0][0]  # another start and pattern
    assert env.unwrapped.layout.decode(obs)["glidepath_dev"] != seen[0][2]  # another draw


def test_budget_exhausted_terminates():
    env = make_env(make_record(), approach_budget=2)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    _, r1, term1, _, info1 = env.step(1)
    assert not term1 and r1 == env.unwrapped.rewards.wave_off
    _, r2, term2, trunc2, info2 = env.step(1)
    rw = env.unwrapped.rewards
    assert term2 and not trunc2
    assert r2 == pytest.approx(rw.wave_off + rw.budget_exhausted)
    assert info2["approaches_used"] == 2 and info2["outcome"] == "wave_off"
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(0)


def test_record_wraps_instead_of_truncating():
    """An episode never ends for lack of record: the next approach start is taken cyclically
    over the record's starts, and the elapsed time keeps counting the time flown."""
    env = make_env(make_record(duration=200.0), approach_budget=5)
    g = env.unwrapped.scenario(0).grid
    env.reset(seed=0, options={"record": 0, "start_time": START})
    elapsed, starts = [], []
    while True:
        _, _, term, trunc, info = env.step(1)
        assert not trunc
        elapsed.append(info["elapsed_s"])
        if term:
            break
        starts.append(info["time_s"])
    assert len(elapsed) == 5 and info["outcome"] == "wave_off"
    assert elapsed == pytest.approx([78.0, 156.0, 234.0, 312.0, 312.0])  # the 5th ends it
    lo, hi = float(g.time(g.first_start)), float(g.time(g.last_start))
    assert all(lo - 1e-9 <= t <= hi + 1e-9 for t in starts)
    assert any(b < a for a, b in zip([START, *starts], starts, strict=False))  # it wrapped
    span = g.n_starts * g.dt
    assert starts[0] == pytest.approx(START + 78.0 if START + 78.0 <= hi else START + 78.0 - span)


def test_next_approach_start_wraps_over_the_starts():
    from deck_env.env import next_approach_start

    assert next_approach_start(10, 36, 120, 5, 500) == (166, False)
    # due exactly at the last start: taken there, no wrap; one step later wraps to the first
    assert next_approach_start(344, 36, 120, 5, 500) == (500, False)
    assert next_approach_start(345, 36, 120, 5, 500) == (5, True)
    assert next_approach_start(400, 36, 120, 5, 500) == (5 + (556 - 5) % 496, True)
    # from the last start: 656 is 156 past it, so 155 past the first start (496 starts)
    assert next_approach_start(500, 36, 120, 5, 500) == (160, True)


def test_reset_options_are_checked():
    env = make_env(make_record())
    with pytest.raises(ValueError, match="start_time"):
        env.reset(options={"start_time": 10.0})  # before a full predictor window
    with pytest.raises(ValueError, match="record"):
        env.reset(options={"record": 5})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"bogus": 1})
    for bad in (0.7, True, "0"):  # no record index (int() would take them)
        with pytest.raises(ValueError, match=r"options\['record'\] must be an integer"):
            env.reset(options={"record": bad})
    for bad in (float("inf"), float("nan"), "60"):
        with pytest.raises(ValueError, match=r"options\['start_time'\] must be a (finite )?time"):
            env.reset(options={"record": 0, "start_time": bad})
    env.reset(options={"record": np.int64(0)})  # a numpy integer is an index
    with pytest.raises(ValueError, match=r"options\['record'\] must be an integer in \[0, 1\)"):
        env.reset(options={"record": 1})  # one past the last record
    # the first and the last valid start are accepted, half a step beyond either is not
    g = env.unwrapped.scenario(0).grid
    lo, hi = float(g.time(g.first_start)), float(g.time(g.last_start))
    for t in (lo, hi):
        _, info = env.reset(options={"record": 0, "start_time": t})
        assert info["time_s"] == t
    for t in (lo - g.dt, hi + g.dt):
        with pytest.raises(ValueError, match="outside the valid approach starts"):
            env.reset(options={"record": 0, "start_time": t})


def test_calibration_outcome_table_api():
    env = make_env(make_record(heave=-1.5))
    times, codes = env.unwrapped.approach_outcomes(0, seed=None)
    assert times[0] == pytest.approx(50.0) and np.all(codes == deck_env.OUTCOMES.index("bolter"))
    # with the aircraft's dispersion (seeded), some of these long landings reach a wire
    env = make_env(make_record(heave=-1.5), glidepath_sd_m=0.5)
    _, c1 = env.unwrapped.approach_outcomes(0, seed=1)
    _, c2 = env.unwrapped.approach_outcomes(0, seed=1)
    np.testing.assert_array_equal(c1, c2)
    assert 0 < np.mean(c1 == deck_env.OUTCOMES.index("trap")) < 1


# ------------------------------------------------------------------ truth and measurement
def spiked(record, t0, t1, heave=3.0, pitch=1.5):
    """``record`` as a faulty sensor might measure it: heave and pitch displaced by a large
    spike between ``t0`` and ``t1`` (the velocities stay the true ones)."""
    t = record.time
    on = ((t >= t0) & (t <= t1)).astype(float)
    disp = {d: record.displacement(d) for d in record.dofs}
    disp["heave"] = disp["heave"] + heave * on
    disp["pitch"] = disp["pitch"] + pitch * on
    return MotionRecord(t, disp, velocity={d: record.velocity(d) for d in record.dofs},
                        metadata=record.metadata, fs=record.fs)


def test_a_spike_in_the_measured_deck_changes_the_observation_not_the_outcome(monkeypatch):
    rec = make_record(heave=lambda t: 0.6 * np.sin(0.6 * t),
                      pitch=lambda t: 0.3 * np.sin(0.5 * t))
    planted = spiked(rec, START + 4.0, T_NOM + 2.0)  # over the approach and its touchdown
    clean = make_env(rec, predictor="persistence", sensor_noise=0)
    faulty = make_env(rec, predictor="persistence", sensor_noise=0)
    monkeypatch.setattr(faulty.unwrapped, "measured", lambda r: planted)
    a, b = clean.unwrapped.scenario(0), faulty.unwrapped.scenario(0)
    assert a.measured is a.record and b.measured is planted and b.record is a.record
    # truth: the deck, every approach's touchdown and code, the realised clearances
    assert np.array_equal(a.deck, b.deck) and np.array_equal(a.codes, b.codes)
    for f in dataclasses.fields(a.truth):
        np.testing.assert_array_equal(getattr(a.truth, f.name), getattr(b.truth, f.name),
                                      err_msg=f.name)
    ks = np.arange(a.grid.first_start, a.grid.last_start + 1)
    assert np.array_equal(a.realised_clearance(ks), b.realised_clearance(ks))
    assert np.array_equal(clean.unwrapped.approach_outcomes(0, seed=3)[1],
                          faulty.unwrapped.approach_outcomes(0, seed=3)[1])
    # measurement: the deck state now and the forecasts made from it
    assert not np.array_equal(a.observed.current, b.observed.current)
    assert not np.array_equal(a.forecasts.fc_td, b.forecasts.fc_td)
    # an always-land episode: the same outcome, touchdown and rewards, other observations
    for env in (clean, faulty):
        env.reset(seed=0, options={"record": 0, "start_time": START})
    assert clean.unwrapped.oracle_outcome() == faulty.unwrapped.oracle_outcome() == "trap"
    sa, sb = fly(clean), fly(faulty)
    assert len(sa) == len(sb)
    assert [s[1:4] for s in sa] == [s[1:4] for s in sb]
    assert [s[4] for s in sa] == [s[4] for s in sb]
    assert sa[-1][4]["outcome"] == "trap" and set(sa[-1][4]["touchdown"]) >= {
        "sink_rate", "touchdown_x", "ramp_clearance", "roll", "pitch", "time_s"}
    lay = clean.unwrapped.layout
    z_a = np.array([lay.decode(s[0])["deck_z"] for s in sa])
    z_b = np.array([lay.decode(s[0])["deck_z"] for s in sb])
    assert np.abs(z_b - z_a).max() > 2.0  # the spike is in what the agent sees


@pytest.mark.slow
def test_sensor_noise_off_reproduces_the_noise_free_observations_exactly():
    rec = make_record(heave=lambda t: 0.6 * np.sin(0.6 * t),
                      pitch=lambda t: 0.3 * np.sin(0.5 * t))
    from deck_env.scenario import build_scenario

    runs = {}
    for off in (0, 0.0, None, "none", {"angle_sd_deg": 0.0, "angle_bias_sd_deg": 0.0,
                                        "angle_rate_sd_deg_s": 0.0, "linear_sd_m": 0.0,
                                        "linear_sd_fraction": 0.0, "linear_rate_sd_m_s": 0.0}):
        env = make_env(rec, predictor="persistence", sensor_noise=off, glidepath_sd_m=0.5)
        u = env.unwrapped
        sc = u.scenario(0)
        assert sc.measured is sc.record  # the same object: nothing measured differently
        # the scenario equals one built without any measurement (the noise-free build)
        ref = build_scenario(0, rec, spec=u.forecast_spec, limits=u.limits, layout=u.layout,
                             source=u.forecast_source, grid=sc.grid)
        for name in ("current", "fc_td", "fc_lead", "pred", "wave_off", "fit_rmse"):
            assert np.array_equal(getattr(sc.observed, name), getattr(ref.observed, name)), name
        obs, _ = env.reset(seed=4)
        steps = [obs] + [s[0] for s in fly_all(env)]
        runs[repr(off)] = np.stack(steps)
    first = next(iter(runs.values()))
    for v in runs.values():
        assert np.array_equal(v, first)
    noisy = make_env(rec, predictor="persistence", glidepath_sd_m=0.5)
    obs, _ = noisy.reset(seed=4)
    other = np.stack([obs] + [s[0] for s in fly_all(noisy)])
    assert other.shape == first.shape and not np.array_equal(other, first)


def fly_all(env, n=60):
    """``n`` always-land steps (or up to the episode's end) from the current state."""
    out = []
    for _ in range(n):
        out.append(env.step(0))
        if out[-1][2] or out[-1][3]:
            break
    return out


# --- the env's shape on public objects: scenarios, dict observations, snapshots ---------


def structure_record(duration=240.0, seed=0) -> MotionRecord:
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
    return [structure_record(seed=0), structure_record(seed=1)]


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


def test_every_approach_draws_its_own_tracking_error_from_the_envs_generator():
    env = make_env(make_record(duration=600.0), glidepath_sd_m=0.5)
    lay = env.unwrapped.layout

    def first_devs(seed):
        obs, _ = env.reset(seed=seed, options={"record": 0, "start_time": START})
        devs = [float(lay.decode(obs)["glidepath_dev"])]
        while True:  # wave off at once: the next approach's first observation
            obs, _, term, trunc, info = env.step(1)
            if info["outcome"] == "wave_off":
                devs.append(float(lay.decode(obs)["glidepath_dev"]))
            if term or trunc or len(devs) == 3:
                return devs

    a, b = first_devs(0), first_devs(1)
    assert len(a) == 3 and len(set(a)) == 3  # each approach its own draw
    assert a != b  # another seed, other draws
    assert first_devs(0) == a  # and the same seed the same, bit for bit


@pytest.mark.parametrize("predictor", ["none", "persistence"])
def test_the_realised_ramp_clearance_is_observed_only_once_the_ramp_is_passed(predictor):
    # the deck steps up 2 m just before the hook reaches the ramp (1.30 s to go): a forecast
    # made before it cannot know, the realised clearance after it is 4.28 - 2 m
    heave = lambda t: np.where(t >= T_NOM - 1.6, 2.0, 0.0)  # noqa: E731
    env = make_env(make_record(heave=heave), predictor=predictor, sensor_noise=0)
    lay, ramp_ttg = env.unwrapped.layout, env.unwrapped.ramp_time_to_go
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    seen = []
    while True:
        seen.append((info.get("time_to_go", 18.0), float(lay.decode(obs)["pred_ramp_clearance"])))
        obs, _, term, trunc, info = env.step(0)
        if info["outcome"] is not None or term or trunc:
            break
    before = [c for ttg, c in seen if ttg > ramp_ttg]
    after = [c for ttg, c in seen if ttg < ramp_ttg]
    realised = 70.0 * TAN - 2.0
    assert after and all(c == pytest.approx(realised, abs=1e-5) for c in after)
    # before the ramp the field is the forecast's: 0 with no forecast, the still deck's
    # 4.28 m for persistence (the step has not happened yet at any decision time before it)
    want = 0.0 if predictor == "none" else 70.0 * TAN
    assert before and all(c == pytest.approx(want, abs=1e-3) for c in before[:-1]), before


def test_no_second_wave_off_is_offered_or_reported_while_one_flies():
    # the rising deck of the late wave-off: called at 2.0 s to go, it flies on (in progress at
    # 1.5 s to go, before the ramp) and strikes the ramp at 1.30 s, reported at 1.0 s
    heave = lambda t: np.clip(3.0 * (t - (T_NOM - 3.3)), 0.0, 6.0)  # noqa: E731
    env = make_env(make_record(heave=heave))
    u = env.unwrapped
    env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(32):
        env.step(0)
    assert u.action_masks().tolist() == [True, True] and u.wave_off_allowed()
    _, r, term, trunc, info = env.step(1)
    assert info["outcome"] is None and info["wave_off_in_progress"] and (r, term) == (0.0, False)
    assert info["time_to_go"] == pytest.approx(1.5)  # still before the ramp (1.30 s)
    # in progress: no second wave-off, whatever the time to go; a call is ignored
    assert u.action_masks().tolist() == [True, False] and not u.wave_off_allowed()
    _, r, term, trunc, info = env.step(1)
    assert info["wave_off_ignored"] and info["outcome"] == "ramp_strike" and term and not trunc
    # ended: the wave-off is no longer in progress
    assert not info["wave_off_in_progress"] and info["wave_off_touched_deck"]


def test_the_deck_state_observed_is_the_measured_one_at_the_step():
    # a deck rising 1 cm/s, no pitch or roll, no sensor noise: the observed deck height and
    # rate at each step are the record's at that step's time (not the next step's)
    env = make_env(make_record(heave=lambda t: 0.01 * t), sensor_noise=0)
    lay = env.unwrapped.layout
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    seen = [(info["time_s"], lay.decode(obs))]
    for _ in range(5):
        obs, _, _, _, info = env.step(0)
        seen.append((info["time_s"], lay.decode(obs)))
    assert [t for t, _ in seen] == pytest.approx([START + 0.5 * j for j in range(6)])
    for t, v in seen:
        assert v["deck_z"] == pytest.approx(0.01 * t, abs=1e-6)
        assert v["deck_vz"] == pytest.approx(0.01, abs=1e-6)


@pytest.mark.parametrize("stream", [0, 1, 2**32 - 1, 2**32, 2**32 + 7, 2**63 - 1,
                                    5361874512378451234])
def test_approach_rng_is_default_rng_of_the_stream_and_number(stream):
    # the generator of approach n is np.random.default_rng([stream, n]), bit for bit (its
    # seed words are built by hand for speed: one 32-bit word or two, and [0] for zero)
    from deck_env.env import approach_rng

    for number in (0, 1, 2, 5, 2**32, 2**40 + 3):
        rng, want = approach_rng(stream, number), np.random.default_rng([stream, number])
        assert rng.bit_generator.state == want.bit_generator.state
        assert rng.standard_normal(4).tobytes() == want.standard_normal(4).tobytes()
    with pytest.raises(ValueError, match="non-negative"):
        approach_rng(-1, 1)
