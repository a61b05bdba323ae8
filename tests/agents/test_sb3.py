"""Short PPO and DQN runs on DeckLanding-v0: train, save, load, evaluate; hyperparameter files.

Also here:

* An SB3 model refuses an env whose observations differ from its training env's (issue 16):
  observation layout, ``lead_times_s``, ``decision_dt``, ``obs_mode``, env id; split, conditions and
  predictor may differ. Issue 25: every observation-defining setting of both envs (the deck, the
  glideslope, the wave-off, the intervals; the rotorcraft's hover, approach, descent and limits), a
  model of the other env refused naming both ids, and a space differing in its bounds named by the
  bound, index and values.
* The SB3 training setup :func:`agents.sb3.train` and :func:`agents.policy.train_policy` share, and
  the face of the split ``agents.policy`` (every name importable from it).
"""

from __future__ import annotations

import json
from importlib import resources

import gymnasium
import numpy as np
import pytest

from agents import evaluate
from agents.sb3 import (
    HYPERPARAMS,
    checked_model_path,
    config_path,
    eval_dir,
    load,
    train,
    training_config,
    training_params,
)


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
@pytest.mark.slow
def test_train_save_load_evaluate(algo, tmp_path) -> None:
    kw = {"predictor": "none", "cache_dir": str(tmp_path / "cache")}
    path = tmp_path / f"{algo}.zip"
    agent = train(algo, env_kwargs=kw, total_timesteps=2048, n_envs=2 if algo == "ppo" else 1,
                  seed=0, path=path, eval_freq=1024, n_eval_episodes=2, progress=False)
    assert path.is_file() and config_path(path).is_file()
    cfg = json.loads(config_path(path).read_text())
    assert cfg["algo"] == algo and cfg["total_timesteps"] == 2048
    assert cfg["env_kwargs"]["split"] == "train" and cfg["wall_time_s"] > 0
    assert (tmp_path / f"{algo}_eval" / "evaluations.npz").is_file()
    loaded = load(path)
    obs = np.zeros(loaded.model.observation_space.shape, dtype=np.float32)
    assert loaded.act(obs) == agent.act(obs) in (0, 1)
    res = evaluate(loaded, kw, n_episodes=3, progress=False)
    assert res.summary["safe_recovery_rate"].n == 3


def test_load_errors(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="no model file"):
        load(tmp_path / "missing.zip")
    junk = tmp_path / "junk.zip"
    junk.write_text("not a model")
    with pytest.raises(ValueError, match="not a Stable-Baselines3 model"):
        load(junk)
    with pytest.raises(ValueError, match="unknown algorithm"):
        train("a2c", total_timesteps=10)


def test_rl_zoo_files_match_the_defaults() -> None:
    import yaml  # a dev dependency
    for algo in ("ppo", "dqn"):
        text = resources.files("agents").joinpath(f"hyperparams/{algo}.yml").read_text()
        params = yaml.safe_load(text)["DeckLanding-v0"]
        params["policy_kwargs"] = eval(params["policy_kwargs"], {"dict": dict})  # zoo format
        assert params == HYPERPARAMS[algo]


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    folder = tmp_path_factory.mktemp("env-check")
    kw = {"predictor": "none", "cache_dir": str(folder / "cache")}
    path = folder / "ppo.zip"
    train("ppo", env_kwargs=kw, total_timesteps=64, n_envs=1, path=path, eval_freq=0,
          progress=False)
    return path, kw


def test_config_saves_the_resolved_observation_settings(model) -> None:
    path, _ = model
    saved = json.loads(config_path(path).read_text())["env_settings"]
    assert saved["lead_times_s"] == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0]
    assert saved["decision_dt"] == 0.5 and saved["obs_mode"] == "flat"
    assert saved["groove_time_s"] == 18.0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"lead_times_s": [1, 2, 3]}, "lead_times_s: model [1.0, 2.0, 3.0, 4.0"),
        ({"decision_dt": 0.25}, "decision_dt: model 0.5, env 0.25"),
        ({"obs_mode": "dict"}, "obs_mode: model 'flat', env 'dict'"),
        ({"groove_time_s": 15.0}, "groove_time_s (observation layout): model 18.0, env 15.0"),
        ({"decision_dt": 0.25, "approach_budget": 3}, "decision_dt: model 0.5, env 0.25; "
         "approach_budget (observation layout): model 5, env 3"),
    ],
)
def test_different_observation_settings_are_refused(model, change, message) -> None:
    path, kw = model
    agent = load(path)
    with pytest.raises(ValueError, match="trained on observations that differ") as e:
        evaluate(agent, dict(kw, **change), n_episodes=2, progress=False)
    assert message in str(e.value) and str(path) in str(e.value)


@pytest.mark.slow
def test_split_conditions_and_predictor_may_differ(model) -> None:
    path, kw = model
    res = evaluate(load(path), dict(kw, split="validation", conditions=("high",),
                                    predictor="persistence"), n_episodes=2, progress=False)
    assert res.summary["safe_recovery_rate"].n == 2


def test_another_env_id_is_refused(model) -> None:
    path, _ = model
    env = gymnasium.make("CartPole-v1")
    with pytest.raises(ValueError, match="env id: model 'DeckLanding-v0', env 'CartPole-v1'"):
        load(path).bind(env)
    env.close()


def test_a_config_saved_before_env_settings_uses_its_env_kwargs(model, tmp_path) -> None:
    path, kw = model
    old = tmp_path / "old.zip"
    old.write_bytes(path.read_bytes())
    cfg = json.loads(config_path(path).read_text())
    del cfg["env_settings"]
    cfg["env_kwargs"]["decision_dt"] = 0.25  # trained with it, say; the defaults fill the rest
    config_path(old).write_text(json.dumps(cfg))
    agent = load(old)
    with pytest.raises(ValueError, match="decision_dt: model 0.25, env 0.5"):
        evaluate(agent, kw, n_episodes=1, progress=False)
    res = evaluate(agent, dict(kw, decision_dt=0.25), n_episodes=1, progress=False)
    assert res.summary["safe_recovery_rate"].n == 1


def test_cli_play_refuses_a_model_with_other_settings(model, tmp_path, capsys) -> None:
    from agents.cli import main

    path, kw = model
    gif = tmp_path / "e.gif"
    rc = main(["play", "--agent", str(path), "--predictor", "none", "-o", str(gif),
               "--cache-dir", kw["cache_dir"], "--env-kwargs", "decision_dt=0.25"])
    assert rc == 2
    assert "decision_dt: model 0.5, env 0.25" in capsys.readouterr().err
    assert not gif.exists()


def test_training_params_take_the_budget_out_and_fit_the_rollout() -> None:
    params, total, n_envs = training_params(HYPERPARAMS["ppo"], {"n_steps": 64}, 100, 2,
                                            rollout=True)
    assert (total, n_envs) == (100, 2)
    assert "n_envs" not in params and "n_timesteps" not in params
    assert params["n_steps"] == 50 and params["batch_size"] == 100  # fitted to 100 steps
    assert HYPERPARAMS["ppo"]["n_steps"] == 512  # the defaults are not touched
    params, total, n_envs = training_params(HYPERPARAMS["dqn"], None, None, None, rollout=False)
    assert (total, n_envs) == (HYPERPARAMS["dqn"]["n_timesteps"], HYPERPARAMS["dqn"]["n_envs"])
    assert params["batch_size"] == HYPERPARAMS["dqn"]["batch_size"]
    # a budget the callers refuse is returned as given (their errors name it)
    assert training_params(HYPERPARAMS["ppo"], None, 0, 0, rollout=True)[1:] == (0, 0)


def test_training_config_keeps_its_field_order() -> None:
    cfg = training_config("ppo", "DeckLanding-v0", {"predictor": "ar", "records": object()},
                          total=10, n_envs=1, seed=3, policy="MlpPolicy", params={"gamma": 1},
                          torch_threads=1, wall=2.0, env={"env_settings": {}},
                          setup={"settings": {}}, result={"best": None})
    assert list(cfg) == ["algo", "env_id", "env_kwargs", "env_kwargs_not_saved", "env_settings",
                         "total_timesteps", "n_envs", "seed", "policy", "hyperparams", "settings",
                         "torch_threads", "wall_time_s", "timesteps_per_s", "best", "versions"]
    assert cfg["env_kwargs"] == {"predictor": "ar"} and "records" in cfg["env_kwargs_not_saved"]
    assert cfg["timesteps_per_s"] == 5.0
    json.dumps(cfg)


def test_model_paths(tmp_path) -> None:
    assert checked_model_path(None) is None
    zip_path = checked_model_path(tmp_path / "m" / "ppo")
    assert zip_path == tmp_path / "m" / "ppo.zip"
    assert config_path(zip_path) == tmp_path / "m" / "ppo.json"
    assert eval_dir(zip_path) == tmp_path / "m" / "ppo_eval"
    (tmp_path / "dir.zip").mkdir()
    with pytest.raises(ValueError, match="model path"):
        checked_model_path(tmp_path / "dir.zip")


def test_policy_face_exports_every_name() -> None:
    import agents.policy as face
    from agents import policy_agent, policy_input, policy_training

    for name in face.__all__:  # each name is its module's object, not a copy or a stand-in
        homes = [m for m in (policy_agent, policy_input, policy_training) if hasattr(m, name)]
        assert homes and all(getattr(face, name) is getattr(m, name) for m in homes), name
    assert face.PolicyObservation is policy_input.PolicyObservation
    assert face.train_policy is policy_training.train_policy
    assert face.load_policy is policy_agent.load_policy
    assert face.POLICY_SETTINGS is policy_training.POLICY_SETTINGS  # one dict (monkeypatchable)


def test_train_log_dir_writes_progress_csv(tmp_path) -> None:
    from agents.sb3 import log_formats

    logs = tmp_path / "logs"
    train("ppo", env_id="CartPole-v1", total_timesteps=128, n_envs=1,
          hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 1}, eval_freq=0,
          progress=False, log_dir=logs)
    lines = (logs / "progress.csv").read_text().splitlines()
    assert len(lines) >= 2 and "time/total_timesteps" in lines[0]
    assert log_formats()[0] == "csv"
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="log directory .*file exists and is not a directory"):
        train("ppo", env_id="CartPole-v1", total_timesteps=64, log_dir=tmp_path / "file")


def test_train_policy_log_dir_writes_progress_csv(tmp_path) -> None:
    from agents.policy import train_policy

    logs = tmp_path / "logs"
    train_policy({"predictor": "none", "cache_dir": str(tmp_path / "cache")},
                 total_timesteps=128, n_envs=1, hyperparams={"n_steps": 64, "batch_size": 64,
                                                             "n_epochs": 1},
                 settings={"eval_freq": 0, "n_eval_episodes": 1}, progress=False,
                 log_dir=logs)
    lines = (logs / "progress.csv").read_text().splitlines()
    assert len(lines) >= 2 and "time/total_timesteps" in lines[0]


def test_training_writes_nothing_under_the_temp_folder(tmp_path, monkeypatch, capsys) -> None:
    """Without a log dir SB3's default logger would make an empty ``SB3-<date>`` folder in the
    temporary folder on every ``learn``; ours writes no file (stdout with ``verbose=1``)."""
    import tempfile

    from agents.policy import train_policy

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    small = {"n_steps": 64, "batch_size": 64, "n_epochs": 1}
    train("ppo", env_id="CartPole-v1", total_timesteps=64, n_envs=1, hyperparams=small,
          eval_freq=0, progress=False, verbose=1)
    assert "total_timesteps | 64" in capsys.readouterr().out  # verbose still prints
    train_policy({"predictor": "none", "cache_dir": str(tmp_path / "cache")},
                 total_timesteps=64, n_envs=1, hyperparams=small,
                 settings={"eval_freq": 0, "n_eval_episodes": 1}, progress=False)
    # nothing of SB3's (torch may keep its own compiler cache, torchinductor_<user>, there)
    assert [p.name for p in tmp.iterdir() if not p.name.startswith("torchinductor_")] == []
    assert capsys.readouterr().out == ""  # verbose=0: nothing printed


# -- issue 25, item 6: every observation-defining setting of both envs, env ids, space bounds ---


def _bind(trained_config, env_config, *, env_id=None, model_space=None, env_space=None,
          layout=None, spec=True):
    """Bind an SB3Agent trained with ``trained_config`` (a DeckLandingConfig or RotorcraftConfig,
    saved as train() saves it) to an env made with ``env_config``; the ValueError's message, or
    None when it binds."""
    from types import SimpleNamespace

    from agents.sb3 import SB3Agent, env_settings

    cfg = {"algo": "ppo", "env_id": trained_config.ENV_ID, "env_kwargs": {},
           "env_settings": env_settings(trained_config)}
    unwrapped = SimpleNamespace(config=env_config, layout=layout, ENV_ID=env_config.ENV_ID)
    env = SimpleNamespace(spec=SimpleNamespace(id=env_id or env_config.ENV_ID) if spec else None,
                          unwrapped=unwrapped, observation_space=env_space)
    agent = SB3Agent(SimpleNamespace(observation_space=model_space), config=cfg)
    try:
        agent.bind(env)
    except ValueError as exc:
        return str(exc)
    return None


@pytest.mark.parametrize(
    ("trained", "current", "message"),
    [
        ({"decision_dt": 1.0}, {"decision_dt": 0.5}, "decision_dt: model 1.0, env 0.5"),
        ({}, {"hover_height_m": 6.0}, "hover_height_m: model None, env 6.0"),
        ({"hover_clearance_m": 1.5}, {}, "hover_clearance_m: model 1.5, env 2.0"),
        ({}, {"descent_rate": 1.0},
         "descent_rate (observation layout): model 1.2, env 1.0"),
        ({"approach_time_s": 12.0}, {},
         "approach_time_s (observation layout): model 12.0, env 10.0"),
        ({"abort_climb_rate": 3.0}, {"securing_s": 3.0},
         "securing_s (observation layout): model 2.0, env 3.0; abort_climb_rate (observation "
         "layout): model 3.0, env 2.0"),
        ({}, {"max_roll": 4.0}, "max_roll: model 5.0, env 4.0"),
        ({"lead_times_s": [1, 2, 4]}, {}, "lead_times_s: model [1.0, 2.0, 4.0], env [1.0, 2.0"),
        ({}, {"geometry": "carrier"}, "geometry: model {'target_x': "),
        ({}, {"obs_mode": "dict"}, "obs_mode: model 'flat', env 'dict'"),
    ],
)
def test_a_rotorcraft_model_refuses_other_observation_settings(trained, current, message):
    from deck_env.rotorcraft.config import RotorcraftConfig

    err = _bind(RotorcraftConfig(**trained), RotorcraftConfig(**current))
    assert err is not None and message in err, err
    assert "Evaluate it with the env settings it was trained with" in err


def test_a_rotorcraft_model_takes_other_conditions_predictor_and_rewards():
    from deck_env.rotorcraft.config import RotorcraftConfig

    trained = RotorcraftConfig(decision_dt=1.0, hover_height_m=7.0)
    assert _bind(trained, RotorcraftConfig(decision_dt=1.0, hover_height_m=7.0,
                                           conditions=("moderate",), predictor="ar",
                                           split="validation", reward_unsafe=-5.0,
                                           secure_max_roll=4.0)) is None


@pytest.mark.parametrize(
    ("trained", "current", "message"),
    [
        ({}, {"geometry": "ddg51"}, "geometry: model {'target_x': "),
        ({"glideslope_deg": 3.0}, {}, "glideslope_deg: model 3.0, env 3.5"),
        ({}, {"wave_off_accel": 3.0}, "wave_off_accel: model 2.0, env 3.0"),
        ({}, {"forecast_intervals": True},
         "forecast_intervals (observation layout): model False, env True"),
        ({"forecast_intervals": True}, {"forecast_intervals": True,
                                        "forecast_interval_coverage": 0.8},
         "forecast_interval_coverage: model 0.9, env 0.8"),
        ({"forecast_intervals": True, "max_sink_rate": 6.0}, {"forecast_intervals": True},
         "max_sink_rate: model 6.0, env 7.3"),
    ],
)
def test_a_fixed_wing_model_refuses_other_deck_glideslope_wave_off_and_intervals(
        trained, current, message):
    from deck_env.config import DeckLandingConfig

    err = _bind(DeckLandingConfig(**trained), DeckLandingConfig(**current))
    assert err is not None and message in err, err


def test_fixed_wing_limits_and_wires_may_differ_without_intervals():
    from deck_env.config import DeckLandingConfig

    assert _bind(DeckLandingConfig(max_sink_rate=6.0), DeckLandingConfig(zone_x_max=15.0,
                                                                         max_roll=8.0)) is None


@pytest.mark.parametrize("spec", [True, False])
@pytest.mark.parametrize("fixed_wing_model", [True, False])
def test_a_model_of_the_other_env_is_refused_naming_both_ids(spec, fixed_wing_model):
    from deck_env.config import DeckLandingConfig
    from deck_env.rotorcraft.config import RotorcraftConfig

    fixed, rotor = DeckLandingConfig(decision_dt=1.0), RotorcraftConfig(decision_dt=1.0)
    trained, current = (fixed, rotor) if fixed_wing_model else (rotor, fixed)
    err = _bind(trained, current, spec=spec)  # spec=False: an env built without gymnasium.make
    assert err is not None, "bound to the other env"
    assert (f"env id: model {trained.ENV_ID!r}, env {current.ENV_ID!r}" in err
            and f"Evaluate it in {trained.ENV_ID}" in err), err


def test_a_fixed_wing_model_in_the_made_rotorcraft_env_is_refused(model, tmp_path):
    path, _ = model
    env = gymnasium.make("DeckLandingRotorcraft-v0", predictor="none",
                         cache_dir=str(tmp_path / "cache"), record_duration_s=600.0)
    try:
        with pytest.raises(ValueError, match="env id: model 'DeckLanding-v0', env "
                                             "'DeckLandingRotorcraft-v0'"):
            load(path).bind(env)
    finally:
        env.close()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("high", 23, 7.0), "bound high[23] (field pred_touchdown_x): model 7, env 5.5"),
        (("low", 2, -3.5), "bound low[2] (field deck_z): model -3.5, env -20"),
        (("low", slice(12, 15), -2.0), "bound low[12] (field fc_z_lead): model -2, env -20 "
                                       "(3 elements of low differ)"),
    ],
)
def test_a_space_that_differs_only_in_bounds_names_the_bound(change, message):
    from gymnasium import spaces

    from deck_env.config import DeckLandingConfig
    from deck_env.observation import build_layout

    cfg = DeckLandingConfig()
    layout = build_layout(groove_time_s=18.0, late_s=2.0, approach_budget=5,
                          lead_times_s=cfg.lead_times_s, closure_speed=55.0)
    box = layout.box()
    bound, index, value = change
    low, high = box.low.copy(), box.high.copy()
    (low if bound == "low" else high)[index] = value
    model_space = spaces.Box(low=low, high=high, dtype=np.float32)
    err = _bind(cfg, cfg, model_space=model_space, env_space=box, layout=layout)
    assert err is not None and f"observation space: {message}" in err, err
    assert "differs from" not in err


def test_a_space_of_another_shape_or_dict_field_names_it():
    from gymnasium import spaces

    from deck_env.config import DeckLandingConfig

    cfg = DeckLandingConfig()
    err = _bind(cfg, cfg, model_space=spaces.Box(-1, 1, (70,), np.float32),
                env_space=spaces.Box(-1, 1, (74,), np.float32))
    assert "observation space: shape: model (70,), env (74,)" in err, err
    a = spaces.Dict({"x": spaces.Box(-1, 1, (2,), np.float32),
                     "y": spaces.Box(0, 2, (1,), np.float32)})
    b = spaces.Dict({"x": spaces.Box(-1, 1, (2,), np.float32),
                     "y": spaces.Box(0, 3, (1,), np.float32)})
    err = _bind(cfg, cfg, model_space=a, env_space=b)
    assert "observation space: field y: bound high[0]: model 2, env 3" in err, err
    assert _bind(cfg, cfg, model_space=a, env_space=a) is None


def test_config_saves_deck_glideslope_and_a_made_rotorcraft_settings(model):
    from agents.sb3 import env_settings
    from deck_env.rotorcraft.config import RotorcraftConfig

    path, _ = model
    saved = json.loads(config_path(path).read_text())["env_settings"]
    assert saved["glideslope_deg"] == 3.5 and set(saved["geometry"]) == {"target_x", "target_y",
                                                                          "ramp_x"}
    assert "max_sink_rate" not in saved  # no intervals: the limits may differ
    rotor = env_settings(RotorcraftConfig(decision_dt=1.0))
    assert rotor["decision_dt"] == 1.0 and rotor["hover_height_m"] is None
    assert rotor["lead_times_s"][-1] == 12.0 and "groove_time_s" not in rotor


def test_an_old_config_without_the_new_settings_takes_them_from_its_env_kwargs(model, tmp_path):
    path, kw = model
    old = tmp_path / "old.zip"
    old.write_bytes(path.read_bytes())
    cfg = json.loads(config_path(path).read_text())
    for key in ("geometry", "glideslope_deg"):
        del cfg["env_settings"][key]  # saved before these were compared
    cfg["env_kwargs"]["glideslope_deg"] = 3.0
    config_path(old).write_text(json.dumps(cfg))
    with pytest.raises(ValueError, match="glideslope_deg: model 3.0, env 3.5"):
        evaluate(load(old), kw, n_episodes=1, progress=False)
