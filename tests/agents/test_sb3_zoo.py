"""rl-zoo3 and plain Stable-Baselines3 zips load as agents (``agents.sb3.load(zip, env_id=...)``,
no project config beside them) and evaluate in the project's harness; nothing in them is
unpickled. Skipped without rl-zoo3 (the ``[zoo]`` extra)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("rl_zoo3")

from agents.evaluation import evaluate  # noqa: E402
from agents.sb3 import config_path, load  # noqa: E402

ENV_ID = "DeckLanding-v0"


def _kw(tmp_path) -> dict:
    return {"predictor": "none", "cache_dir": str(tmp_path / "cache")}


@pytest.mark.slow
def test_an_rl_zoo_model_loads_and_evaluates(tmp_path) -> None:
    """A few hundred steps of ``python -m rl_zoo3.train`` with the project's hyperparameter file
    (rollout and epochs cut down), then the zip it wrote: loaded with the env given, evaluated."""
    from importlib import resources

    conf = resources.files("agents").joinpath("hyperparams/ppo.yml")
    cache = tmp_path / "cache"
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", ENV_ID,
           "--gym-packages", "deck_env", "-n", "512", "--conf-file", str(conf),
           "--hyperparams", "n_envs:1", "n_steps:256", "batch_size:64", "n_epochs:1",
           "--env-kwargs", "predictor:'none'", f"cache_dir:'{cache}'",
           "--eval-freq", "-1", "-f", str(tmp_path / "logs"), "--seed", "0",
           "--num-threads", "1", "--verbose", "0"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    run = tmp_path / "logs" / "ppo" / f"{ENV_ID}_1"
    zip_path = run / f"{ENV_ID}.zip"
    assert zip_path.is_file() and (run / ENV_ID / "config.yml").is_file()
    assert not config_path(zip_path).exists()  # no project config: the env is given
    with pytest.raises(ValueError, match="pass env_id="):
        load(zip_path)
    agent = load(zip_path, env_id=ENV_ID, env_kwargs=_kw(tmp_path))
    assert agent.config["algo"] == "ppo"  # inferred from the zip's policy class
    res = evaluate(agent, _kw(tmp_path), n_episodes=5, progress=False)
    assert res.summary["safe_recovery_rate"].n == 5


@pytest.mark.slow
def test_a_plain_sb3_zip_loads_and_acts_as_the_model(tmp_path) -> None:
    import gymnasium
    from stable_baselines3 import PPO

    import deck_env  # noqa: F401  (registers the envs)

    kw = _kw(tmp_path)
    env = gymnasium.make(ENV_ID, **kw)
    model = PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    path = tmp_path / "plain.zip"
    model.save(path)
    obs = [env.reset(seed=s)[0] for s in range(8)]
    obs += [env.step(1)[0] for _ in range(4)]
    env.close()
    agent = load(path, env_id=ENV_ID, env_kwargs=kw)
    expected = [int(model.predict(o, deterministic=True)[0]) for o in obs]
    assert [agent.act(o) for o in obs] == expected
    noisy = np.asarray(obs) + np.random.default_rng(0).normal(scale=0.5, size=np.shape(obs))
    assert [agent.act(o) for o in noisy] == [int(model.predict(o, deterministic=True)[0])
                                             for o in noisy]
    res = evaluate(agent, kw, n_episodes=5, progress=False)
    assert res.summary["safe_recovery_rate"].n == 5
