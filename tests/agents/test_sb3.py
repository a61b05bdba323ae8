"""Short PPO and DQN runs on DeckLanding-v0: train, save, load, evaluate; hyperparameter files.

Also here:

* An SB3 model refuses an env whose observations differ from its training env's (issue 16):
  observation layout, ``lead_times_s``, ``decision_dt``, ``obs_mode``, env id; split, conditions and
  predictor may differ.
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

    for name in face.__all__:
        assert getattr(face, name) is not None, name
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
