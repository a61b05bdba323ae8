"""Agents by name, for the command line: ``make_agent("threshold", margin=0.2)``; the threshold
agent of a predictor, ``threshold_agent("none")`` (:mod:`agents.thresholds`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.base import Agent
from agents.thresholds import threshold_agent as threshold_agent

AGENT_NAMES: tuple[str, ...] = ("threshold", "current-state", "energy-index", "always-land",
                                "random", "oracle", "risk-aware")


def make_agent(name: str, *, margin: float = 0.1, seed: int = 0, p_wave_off: float = 0.02,
               **threshold_params: Any) -> Agent:
    """An agent by name (:data:`AGENT_NAMES`), or an SB3 model from a ``.zip`` path (a policy of
    :func:`agents.policy.train_policy` by :func:`agents.policy.load_policy`, others by
    :func:`agents.sb3.load`).

    Raises ``ValueError`` for an unknown name or a model that :func:`agents.sb3.load` refuses
    (no config beside it, a malformed config, or a zip it cannot load without unpickling), and
    ``FileNotFoundError`` for a missing model file. Only load models you trust.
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

        if is_policy_config(read_config(config_path(name))):
            return load_policy(name)  # a MaskablePPO policy of agents.policy.train_policy
        return load(name)
    raise ValueError(
        f"unknown agent {name!r}; choose one of {', '.join(AGENT_NAMES)} or a model .zip path"
    )

