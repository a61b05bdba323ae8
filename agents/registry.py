"""Agents by name, for the command line: ``make_agent("threshold", margin=0.2)``, a model
``.zip``, or a plug-in (``"package.module:Class"``, a ``deck_landing.agents`` entry point); the
threshold agent of a predictor, ``threshold_agent("none")`` (:mod:`agents.thresholds`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from agents.base import Agent
from agents.thresholds import threshold_agent as threshold_agent

AGENT_NAMES: tuple[str, ...] = ("threshold", "current-state", "energy-index", "always-land",
                                "random", "oracle", "risk-aware")


def make_agent(name: str, *, margin: float = 0.1, seed: int = 0, p_wave_off: float = 0.02,
               env_id: str = "DeckLanding-v0", env_kwargs: Mapping[str, Any] | None = None,
               algo: str | None = None, **threshold_params: Any) -> Agent:
    """An agent by name (:data:`AGENT_NAMES`), or an SB3 model from a ``.zip`` path (a policy of
    :func:`agents.policy.train_policy` by :func:`agents.policy.load_policy`, others by
    :func:`agents.sb3.load`).

    ``env_id``, ``env_kwargs``, ``algo``: for a model zip without the project's config beside it
    (a plain SB3 or rl-zoo3 zip), the env whose spaces replace the zip's pickled ones and the
    algorithm (default: inferred), passed to ``agents.sb3.load(name, env_id=..., env_kwargs=...,
    algo=...)``; ``env_id`` should be the env the caller runs (default ``"DeckLanding-v0"``).
    They are used only for a zip without a config: a model with its config (or a policy of
    :func:`agents.policy.train_policy`) loads from the config, which decides (the agent's
    ``bind`` still refuses an env whose observations differ), and the other agents take none.

    Raises ``ValueError`` for an unknown name or a model that :func:`agents.sb3.load` refuses
    (a malformed config, a zip it cannot load without unpickling, or a plain zip whose spaces
    do not match the env), and ``FileNotFoundError`` for a missing model file. Only load models
    you trust.
    """
    from agents.baselines import (
        AlwaysLand,
        CurrentStateThresholdAgent,
        RandomAgent,
        ThresholdAgent,
    )
    from agents.oracle import OracleAgent

    key = str(name).strip().lower()
    if key == "threshold":
        return ThresholdAgent(margin=margin, **threshold_params)
    if key == "current-state":
        return CurrentStateThresholdAgent(margin=margin, **threshold_params)
    if key == "energy-index":
        from agents.energy_index import EnergyIndexAgent

        return EnergyIndexAgent(margin=margin)
    if key == "always-land":
        return AlwaysLand()
    if key == "random":
        return RandomAgent(seed=seed, p_wave_off=p_wave_off)
    if key == "oracle":
        return OracleAgent()
    if key == "risk-aware":  # needs an env made with forecast_intervals=True
        from agents.risk_aware import DEFAULT_ALPHA, RiskAwareAgent

        kw = {k: v for k, v in threshold_params.items() if k == "decision_window_s"}
        return RiskAwareAgent(alpha=threshold_params.get("alpha", DEFAULT_ALPHA), **kw)
    if key.endswith(".zip") or Path(name).exists():
        from agents.policy import is_policy_config, load_policy
        from agents.sb3 import config_path, load
        from agents.sb3_zip import read_config

        config = read_config(config_path(name))
        if is_policy_config(config):
            return load_policy(name)  # a MaskablePPO policy of agents.policy.train_policy
        if config is None:  # a plain SB3 / rl-zoo3 zip: the env the caller runs
            return load(name, env_id=env_id, env_kwargs=env_kwargs, algo=algo)
        return load(name)
    return plugin_agent(str(name))


#: The entry-point group of installed agent plug-ins: ``name = "package.module:Class"``.
ENTRY_POINT_GROUP = "deck_landing.agents"


def plugin_agent(name: str) -> Agent:
    """An agent from a plug-in name: ``"package.module:Class"`` (or a factory there: called with
    no arguments) or an entry point of :data:`ENTRY_POINT_GROUP`. It needs ``act(obs)``
    (``reset(seed)`` and ``bind(env)`` are optional: :class:`agents.base.Agent` gives both).
    ``ValueError`` naming it otherwise. Importing the module runs its code: a name the user
    gives, never one read from a file."""
    from predictor._lib.plugins import load_plugin

    try:
        obj = load_plugin(name, ENTRY_POINT_GROUP, "agent")
    except LookupError:
        raise ValueError(f"unknown agent {name!r}; choose one of {', '.join(AGENT_NAMES)}, "
                         "a model .zip path, a plug-in 'package.module:Class' or an "
                         f"installed {ENTRY_POINT_GROUP!r} entry point") from None
    if not callable(getattr(obj, "act", None)):
        raise ValueError(f"agent {name!r} ({type(obj).__name__}) has no act(obs) method")
    if all(callable(getattr(obj, m, None)) for m in ("reset", "bind")):
        return obj
    return PluginAgent(obj)


class PluginAgent(Agent):
    """A plug-in agent that lacks ``reset(seed)`` or ``bind(env)`` (what the harness calls),
    wrapped with the :class:`agents.base.Agent` defaults for the missing ones; it pickles as
    the user's object does, so it runs on worker processes too."""

    def __init__(self, agent: Any) -> None:
        self.agent = agent
        self.name = str(getattr(agent, "name", type(agent).__name__))

    def act(self, obs: Any) -> int:
        return self.agent.act(obs)

    def reset(self, seed: int | None = None) -> None:
        own = getattr(self.agent, "reset", None)
        return own(seed) if callable(own) else None

    def bind(self, env: Any) -> None:
        own = getattr(self.agent, "bind", None)
        if callable(own):
            own(env)

    def __repr__(self) -> str:
        return repr(self.agent)

