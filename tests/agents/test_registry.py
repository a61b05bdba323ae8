"""agents.registry: the threshold agent of each predictor (in the rotorcraft env the Energy Index
is the "none" baseline, in the fixed-wing env the current-state agent)."""

from __future__ import annotations

import deck_env
from agents import CurrentStateThresholdAgent, EnergyIndexAgent, ThresholdAgent

ID = "DeckLandingRotorcraft-v0"


def test_the_energy_index_is_the_rotorcraft_sweeps_none_baseline():
    from agents.registry import threshold_agent

    assert isinstance(threshold_agent("none", ID, margin=0.2), EnergyIndexAgent)
    assert isinstance(threshold_agent("none", margin=0.2), CurrentStateThresholdAgent)
    assert type(threshold_agent("sine", ID)) is ThresholdAgent
    assert deck_env.ROTORCRAFT_ENV_ID == ID


def test_make_agent_loads_a_plain_sb3_zip_with_the_callers_env(tmp_path):
    """A zip without the project's config (as ``model.save()`` writes it): ``make_agent``
    passes the env the caller runs (``env_id``, default DeckLanding-v0) and its kwargs."""
    import gymnasium
    import numpy as np
    import pytest
    from stable_baselines3 import PPO

    from agents.registry import make_agent
    from agents.sb3 import SB3Agent, train

    model = PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=64, n_epochs=1, seed=0,
                device="cpu")
    path = tmp_path / "m.zip"
    model.save(path)
    agent = make_agent(str(path), env_id="CartPole-v1")
    assert isinstance(agent, SB3Agent) and agent.config["env_id"] == "CartPole-v1"
    obs = gymnasium.make("CartPole-v1").reset(seed=0)[0]
    assert agent.act(obs) == int(model.predict(obs, deterministic=True)[0])
    with pytest.raises(ValueError, match=r"m\.zip: its observation_space does not match .*"
                                         "DeckLanding-v0"):
        make_agent(str(path))  # the default env: not the model's
    kw = {"predictor": "none", "cache_dir": str(tmp_path / "cache")}
    deck = tmp_path / "deck.zip"
    train("ppo", env_kwargs=kw, total_timesteps=64, n_envs=1, path=deck, eval_freq=0,
          progress=False)
    # with its config the config decides: env_id/env_kwargs are for plain zips only
    assert make_agent(str(deck), env_id="CartPole-v1", env_kwargs={"x": 1}).config["env_id"] \
        == "DeckLanding-v0"
    (tmp_path / "deck.json").unlink()
    agent = make_agent(str(deck), env_kwargs=kw)  # default env_id DeckLanding-v0
    assert agent.config["env_settings"]["decision_dt"] == 0.5
    assert agent.act(np.zeros(agent.model.observation_space.shape, np.float32)) in (0, 1)


def test_a_plugin_agent_without_reset_or_bind_is_wrapped_and_pickles(tmp_path, monkeypatch):
    """The harness's defaults go around the user's object (not onto it: bound methods set on an
    instance do not pickle, and worker processes receive agents pickled)."""
    import pickle

    from agents.base import WAVE_OFF
    from agents.registry import PluginAgent, plugin_agent

    (tmp_path / "agentmod_reg.py").write_text(
        "class Bare:\n    def act(self, obs):\n        return 1\n\n"
        "class Full:\n    def act(self, obs):\n        return 1\n"
        "    def reset(self, seed=None):\n        self.seed = seed\n"
        "    def bind(self, env):\n        self.env = env\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    bare = plugin_agent("agentmod_reg:Bare")
    assert isinstance(bare, PluginAgent) and bare.name == "Bare"
    bare.reset(3)
    bare.bind(None)
    assert bare.act(None) == 1 == WAVE_OFF
    assert not hasattr(bare.agent, "reset")  # the user's object is left as it was
    again = pickle.loads(pickle.dumps(bare))
    assert again.act(None) == 1
    full = plugin_agent("agentmod_reg:Full")
    assert type(full).__name__ == "Full"  # complete agents are used as they are


def test_make_agent_passes_each_agents_settings_on():
    from agents.registry import make_agent

    assert make_agent("energy-index", margin=0.3).margin == 0.3
    risk = make_agent("risk-aware", alpha=0.2, decision_window_s=3.0)
    assert (risk.alpha, risk.decision_window_s) == (0.2, 3.0)
    assert make_agent("threshold", margin=0.25).margin == 0.25


def test_a_plugin_agent_is_checked_and_wrapped_unless_complete(tmp_path, monkeypatch):
    import pytest

    from agents.registry import PluginAgent, plugin_agent

    (tmp_path / "agentmod_half.py").write_text(
        "class NoAct:\n    def reset(self, seed=None):\n        pass\n\n"
        "class ResetOnly:\n    def act(self, obs):\n        return 0\n"
        "    def reset(self, seed=None):\n        self.seed = seed\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ValueError, match=r"agent 'agentmod_half:NoAct' \(NoAct\) has no "
                                         r"act\(obs\) method"):
        plugin_agent("agentmod_half:NoAct")
    half = plugin_agent("agentmod_half:ResetOnly")
    assert isinstance(half, PluginAgent)  # the harness's bind(env) is the default's
    half.bind(None)
    half.reset(4)
    assert half.agent.seed == 4  # the user's own reset is the one called
