"""DeckLanding-v0 and the Gymnasium / SB3 conventions: registration, both env checkers,
determinism, spaces, vector envs, pickling, rendering and configuration errors."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import deck_env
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
        "trap", "bolter", "hard_landing", "ramp_strike", "attitude_exceeded", "wave_off"
    )
    assert deck_env.UNSAFE_OUTCOMES == {"hard_landing", "ramp_strike", "attitude_exceeded"}
    assert deck_env.SAFE_LANDING_OUTCOMES == {"trap", "bolter"}
    lim = env.unwrapped.limits
    assert isinstance(lim, deck_env.LandingLimits)
    assert (lim.max_sink_rate, lim.max_roll, lim.max_pitch) == (7.3, 5.0, 3.0)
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


def test_live_mode_runs_and_matches_the_truth_for_a_stateless_predictor(records):
    # persistence re-fits from the window alone, so live and cached forecasts agree exactly
    cached = gym.make("DeckLanding-v0", **kwargs(records, predictor="persistence"))
    live = gym.make("DeckLanding-v0", **kwargs(records, predictor="persistence",
                                                forecast_mode="live"))
    _same(rollout(cached, seed=5, n=120), rollout(live, seed=5, n=120))


BAD = [
    (dict(predictor="crystal-ball"), "unknown predictor"),
    (dict(predictor=object()), "predictor interface"),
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
    assert env.unwrapped.records[0].fingerprint() is not None
    assert env.observation_space.contains(obs)
    carrier = gym.make("DeckLanding-v0", **kwargs(records, geometry="carrier"))
    g = carrier.unwrapped.geometry
    assert (g.target_x, g.target_y, g.ramp_x, g.name) == (-80.0, 5.0, -150.0, "carrier")
    assert carrier.unwrapped.limits.zone_x_max == pytest.approx(g.zone_x_max)
    obs, info = carrier.reset(seed=0)
    v = carrier.unwrapped.layout.decode(obs)
    # nominal hook-to-ramp clearance for the carrier is 70 m * tan(3.5 deg) = 4.3 m
    assert -5.0 < v["pred_ramp_clearance"] < 12.0
    ddg = gym.make("DeckLanding-v0", **kwargs(records, geometry="ddg51"))
    assert ddg.unwrapped.geometry.ramp_dx == pytest.approx(-10.0)


@pytest.mark.parametrize("duration", [50.0 + 20.0, 50.0 + 20.0 + 0.05, 71.0])
def test_records_at_the_edge_of_too_short_fail_at_construction_or_work(duration):
    rec = sea_record(duration=duration)
    try:
        env = gym.make("DeckLanding-v0", **kwargs([rec]))
    except ValueError as exc:
        assert "too short" in str(exc)
        return
    obs, info = env.reset(seed=0)  # constructed: an episode must run
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(0)
        done = term or trunc
